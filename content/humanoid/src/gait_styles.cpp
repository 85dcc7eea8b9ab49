// The animator's tables for the two gaits. Numbers follow adult gait at these speeds: walking
// 1.3 m/s at 109 steps/min with 62 % stance, running 3.5 m/s at 171 steps/min with 32 % stance
// (0.22 s of contact and a flight phase of 0.13 s per step). Slopes in the keys are per unit of the keyed parameter.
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
    // Heel strike toes-up, foot flat by 13 % of stance, heel rises from 50 %, toes tip at the end.
    s.stance_pitch_deg = {{0.00f, -16.0f, 70.0f}, {0.13f, 0.0f}, {0.50f, 0.0f},
                          {0.86f, 24.0f}, {1.00f, 40.0f, 130.0f}};
    s.stance_toe_pitch_deg = {{0.00f, 0.0f}, {0.86f, 0.0f}, {1.00f, 14.0f, 120.0f}};
    // Swing: the heel rises behind, the foot swings through with the toes clearing the ground and
    // reaches forward toes-up for the next heel strike.
    s.swing.heel_height = {{0.22f, 0.24f}, {0.55f, 0.075f}, {0.8f, 0.03f}, {0.92f, 0.008f}};
    s.swing.pitch_deg = {{0.25f, 18.0f}, {0.55f, -4.0f}, {0.85f, -15.0f}};
    s.swing.toe_relax_u = 0.35f;
    s.swing.arrive_u = 0.9f;
    // Lowest just after each heel strike (double support), highest in mid-stance.
    s.pelvis_height_m = {{0.06f, 0.952f}, {0.56f, 0.985f}};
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
    s.duty = 0.32f;
    s.speed_mps = 3.5f;
    s.step_width_m = 0.08f;
    s.toe_out_deg = 4.0f;
    s.heel_lead_m = 0.18f;
    // Mid-foot landing (slightly toes-up), short flat phase, long powerful push-off.
    s.stance_pitch_deg = {{0.00f, -6.0f, 60.0f}, {0.16f, 0.0f}, {0.40f, 0.0f},
                          {0.82f, 34.0f}, {1.00f, 52.0f, 140.0f}};
    s.stance_toe_pitch_deg = {{0.00f, 0.0f}, {0.80f, 0.0f}, {1.00f, 18.0f, 160.0f}};
    // Swing: heel kicks up toward the buttocks, the knee drives forward, the foot comes down
    // under the body.
    s.swing.heel_height = {{0.28f, 0.46f}, {0.55f, 0.34f}, {0.78f, 0.12f}, {0.88f, 0.04f}, {0.96f, 0.008f}};
    s.swing.pitch_deg = {{0.25f, 45.0f}, {0.55f, 15.0f}, {0.85f, -6.0f}};
    s.swing.toe_relax_u = 0.3f;
    s.swing.arrive_u = 0.92f;
    // Lowest at mid-stance, highest in flight.
    s.pelvis_height_m = {{0.32f, 0.925f}, {0.82f, 0.98f}};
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
    s.arm_lag = 0.02f;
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
