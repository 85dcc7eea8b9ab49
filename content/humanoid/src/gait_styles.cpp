// The animator's tables for the two gaits. Numbers follow adult gait at these speeds: walking
// 1.3 m/s at 109 steps/min with 62 % stance, running 3.5 m/s at 171 steps/min with 27 % stance
// (0.19 s of contact and a flight phase of 0.16 s per step). Slopes in the keys are per unit of
// the keyed parameter. Checked against CMU captures of the same gaits (docs/content.md): the knee
// flexes through the push-off into the swing (about 35 degrees at toe-off, 66 at its peak), the
// swing foot stays near the ground, the walking pelvis rides low enough that the knee never
// straightens in stance (where two-bone IK turns small foot motions into fast knee motion).
#include "gait.h"

namespace anima::content {

const GaitStyle& walk_style() {
  static const GaitStyle style = [] {
    GaitStyle s;
    s.cycle_s = 1.1f;
    s.duty = 0.62f;
    s.speed_mps = 1.3f;
    s.step_width_m = 0.12f;
    s.toe_out_deg = 6.0f;
    s.heel_lead_m = 0.25f;
    // Heel strike toes-up, foot flat by 13 % of stance, heel rises late and fast from 55 %, toes
    // tip at the end, and the foot leaves still pitching up (into the swing's first key).
    s.stance_pitch_deg = {{0.00f, -16.0f, 110.0f}, {0.13f, 0.0f}, {0.48f, 0.0f},
                          {0.84f, 22.0f}, {1.00f, 50.0f, 260.0f}};
    s.stance_toe_pitch_deg = {{0.00f, 0.0f}, {0.84f, 0.0f}, {1.00f, 20.0f, 200.0f}};
    // Swing: the heel rises behind while the foot keeps pitching, swings through with the toes
    // clearing the ground and reaches forward toes-up for the next heel strike.
    s.swing.heel_height = {{0.20f, 0.22f}, {0.50f, 0.11f}, {0.78f, 0.03f}, {0.92f, 0.008f}};
    s.swing.pitch_deg = {{0.14f, 60.0f}, {0.50f, 22.0f}, {0.80f, -19.0f}};
    s.swing.toe_relax_u = 0.35f;
    s.swing.arrive_u = 1.0f;
    // Lowest just after each heel strike (double support), highest in mid-stance; 3 cm below a
    // straight-legged stance, so the knee stays flexed 25-38 degrees in stance as in capture.
    s.pelvis_height_m = {{0.06f, 0.925f}, {0.56f, 0.955f}};
    s.sway_m = 0.022f;
    s.sway_lag = 0.03f;
    s.pelvis_yaw_deg = 5.0f;
    s.pelvis_roll_deg = 4.0f;
    s.roll_lag = -0.12f;
    s.pelvis_tilt_deg = 4.0f;
    s.chest_lean_deg = 3.0f;
    s.chest_counter_yaw_deg = 7.0f;
    s.chest_roll_deg = 2.0f;
    s.head_pitch_deg = 0.0f;
    s.arm_swing_deg = 18.0f;
    s.arm_forward_deg = 4.0f;
    s.arm_lag = 0.03f;
    s.arm_abduction_deg = 9.0f;
    s.arm_twist_deg = 0.0f;
    s.elbow_deg = 16.0f;
    s.elbow_swing_deg = 16.0f;
    s.wrist_flex_deg = 5.0f;
    s.lean_factor = 0.6f;
    return s;
  }();
  return style;
}

const GaitStyle& run_style() {
  static const GaitStyle style = [] {
    GaitStyle s;
    s.cycle_s = 0.7f;
    s.duty = 0.27f;
    s.speed_mps = 3.5f;
    s.step_width_m = 0.08f;
    s.toe_out_deg = 4.0f;
    s.heel_lead_m = 0.18f;
    // Mid-foot landing (slightly toes-up), a short flat phase, then a long push-off: the heel
    // rises from 25 % of stance and the toes tip as soon as it does (their curve starts at 12 %),
    // so the ball is still for about half of the 0.19 s contact: 14-16 % of the cycle under
    // motion_stats.py's contact test, as real runs at this speed (14-19 %).
    s.stance_pitch_deg = {{0.00f, -8.0f, 60.0f}, {0.16f, 0.0f}, {0.25f, 0.0f},
                          {0.65f, 30.0f}, {1.00f, 60.0f, 160.0f}};
    s.stance_toe_pitch_deg = {{0.00f, 0.0f}, {0.12f, 0.0f}, {1.00f, 45.0f, 150.0f}};
    // Swing: heel kicks up toward the buttocks, the knee drives forward, the foot comes down
    // under the body.
    s.swing.heel_height = {{0.28f, 0.46f}, {0.55f, 0.34f}, {0.78f, 0.12f}, {0.88f, 0.04f}, {0.96f, 0.008f}};
    s.swing.pitch_deg = {{0.25f, 45.0f}, {0.55f, 15.0f}, {0.85f, -6.0f}};
    s.swing.toe_relax_u = 0.3f;
    // The foot comes in fast and stops at contact, reaching forward no earlier than a real
    // runner's (most forward 1-2 frames before landing).
    s.swing.arrive_u = 1.0f;
    s.swing.landing_decel = 60.0f;
    s.swing.late_travel = 3.0f;
    // Lowest at mid-stance, highest in flight.
    s.pelvis_height_m = {{0.26f, 0.94f}, {0.76f, 0.99f}};
    s.sway_m = 0.012f;
    s.sway_lag = -0.07f;
    s.pelvis_yaw_deg = 8.0f;
    s.pelvis_roll_deg = 4.0f;
    s.roll_lag = -0.15f;
    s.pelvis_tilt_deg = 9.0f;
    s.chest_lean_deg = 9.0f;
    s.chest_counter_yaw_deg = 12.0f;
    s.chest_roll_deg = 2.0f;
    s.head_pitch_deg = -4.0f;
    s.arm_swing_deg = 32.0f;
    s.arm_forward_deg = 10.0f;
    s.arm_lag = -0.08f;  // arms slightly ahead of the legs: hand/foot correlation 0.66-0.68 (capture 0.50-0.66)
    s.arm_abduction_deg = 12.0f;
    s.arm_twist_deg = 18.0f;
    s.elbow_deg = 70.0f;
    s.elbow_swing_deg = 30.0f;
    s.wrist_flex_deg = 10.0f;
    s.shoulder_raise_deg = 3.0f;
    s.lean_factor = 0.6f;
    return s;
  }();
  return style;
}

}  // namespace anima::content
