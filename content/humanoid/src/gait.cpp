#include "gait.h"

#include <cmath>
#include <utility>

#include "anima/content/humanoid.h"
#include "authoring_math.h"
#include "rig.h"

namespace anima::content {
namespace {

// Reach the pelvis keeps every leg within (fraction of the leg length, about 7 degrees of knee
// flexion), just below the rig's soft zone.
constexpr float kPelvisReach = 0.998f;
// Step (stance fraction) for the rolling foot's first and second time derivatives at toe-off and
// heel strike (one-sided differences; second differences need the larger step in floats).
constexpr float kDerivativeStep = 1e-3f;
constexpr float kSecondDerivativeStep = 2e-2f;
// Height of the body's lean pivot above the ground, for moving the pelvis into a turn.
constexpr float kLeanPivotHeight_m = 0.9f;

std::vector<Key> to_radians(std::vector<Key> keys) {
  for (Key& k : keys) {
    k.v = deg(k.v);
    if (k.slope != kAutoSlope) k.slope = deg(k.slope);
    if (k.accel != kAutoSlope) k.accel = deg(k.accel);
  }
  return keys;
}

class GaitAuthor {
 public:
  GaitAuthor(const Skeleton& skeleton, const GaitRequest& request)
      : skeleton_(skeleton),
        req_(request),
        style_(*request.style),
        stance_pitch_(to_radians(style_.stance_pitch_deg)),
        stance_toe_(to_radians(style_.stance_toe_pitch_deg)),
        pelvis_height_(style_.pelvis_height_m, 1.0f) {}

  Clip build() const {
    const int joints = skeleton_.joint_count();
    const int frames = static_cast<int>(std::lround(req_.cycles * style_.cycle_s * kFrameRate)) + 1;
    const std::vector<float> lowering = pelvis_lowering(frames);
    std::vector<Transform> data(static_cast<size_t>(frames) * joints);
    for (int f = 0; f < frames; ++f) {
      const float t = static_cast<float>(f) / kFrameRate;
      BodyGoal g = goal_at(t);
      g.pelvis_position.y -= lowering[f];
      rig_solve(skeleton_, g,
                std::span<Transform>(data).subspan(static_cast<size_t>(f) * joints, joints));
    }
    return std::move(Clip::create(req_.name, kFrameRate, joints, std::move(data), {}, true)).value();
  }

 private:
  float heading(float t) const { return req_.turn_rate * t; }

  // Travel frame position on the ground: a circle of radius speed / turn_rate, or a line.
  glm::vec3 path(float t) const {
    const float v = style_.speed_mps, w = req_.turn_rate;
    if (std::fabs(w) < 1e-6f) return {0.5f * v * w * t * t, 0.0f, v * t};
    return {v / w * (1.0f - std::cos(w * t)), 0.0f, v / w * std::sin(w * t)};
  }

  // Cycle phase of a foot (0 at its heel strike), unwrapped.
  float foot_phase(int side, float t) const {
    return t / style_.cycle_s + req_.start_phase - (side == kRight ? 0.5f : 0.0f);
  }

  // The plant of a foot's k-th step: the heel lands heel_lead ahead of the pelvis along the path,
  // half a step width to its side, the foot turned like the path at mid-stance plus its toe-out.
  Plant plant(int side, int k) const {
    const float t_strike =
        (static_cast<float>(k) - req_.start_phase + (side == kRight ? 0.5f : 0.0f)) *
        style_.cycle_s;
    const float t_lead = t_strike + style_.heel_lead_m / style_.speed_mps;
    Plant p;
    p.heel = path(t_lead) + left_of(heading(t_lead)) * (side_sign(side) * 0.5f * style_.step_width_m);
    p.yaw = heading(t_strike + 0.5f * style_.duty * style_.cycle_s) +
            side_sign(side) * deg(style_.toe_out_deg);
    return p;
  }

  FootState stance(const Plant& p, float sigma) const {
    return foot_on_ground(p, stance_pitch_(sigma), stance_toe_(sigma));
  }

  FootState foot(int side, float t) const {
    const float phase = foot_phase(side, t);
    const int k = static_cast<int>(std::floor(phase));
    const float f = phase - static_cast<float>(k);
    if (f < style_.duty) return stance(plant(side, k), f / style_.duty);
    // Swing from this plant's toe-off to the next plant's heel strike, matching velocities.
    const float stance_s = style_.duty * style_.cycle_s;
    const float e = kDerivativeStep;
    const Plant from = plant(side, k), to = plant(side, k + 1);
    const float e2 = kSecondDerivativeStep;
    const float k2 = 1.0f / (e2 * e2 * stance_s * stance_s);
    const FootState a = stance(from, 1.0f);
    const FootState da = (1.0f / (e * stance_s)) * (a - stance(from, 1.0f - e));
    const FootState dda =
        k2 * (a - 2.0f * stance(from, 1.0f - e2) + stance(from, 1.0f - 2.0f * e2));
    const FootState b = stance(to, 0.0f);
    const FootState db = (1.0f / (e * stance_s)) * (stance(to, e) - b);
    const FootState ddb = k2 * (b - 2.0f * stance(to, e2) + stance(to, 2.0f * e2));
    const float u = (f - style_.duty) / (1.0f - style_.duty);
    return foot_swing({a, da, dda}, {b, db, ddb}, (1.0f - style_.duty) * style_.cycle_s,
                      style_.swing, u);
  }

  BodyGoal goal_at(float t) const {
    const GaitStyle& s = style_;
    const float phase = t / s.cycle_s + req_.start_phase;  // left foot's cycle phase
    const float wave = 2.0f * kPi * phase;
    const float yaw = heading(t);
    const glm::vec3 left = left_of(yaw);
    const float lean = -s.lean_factor * std::atan(s.speed_mps * req_.turn_rate / kGravity);

    BodyGoal g;
    g.root_position = path(t);
    g.root_yaw = yaw;

    FootState feet[2];
    for (int side = 0; side < 2; ++side) feet[side] = foot(side, t);

    // Pelvis: bob over each step, shift toward the stance foot, rotate with the swinging leg.
    const float step_phase = 2.0f * phase - std::floor(2.0f * phase);
    const float height = pelvis_height_(step_phase);
    const float sway = s.sway_m * std::sin(wave - 2.0f * kPi * s.sway_lag);
    const float pelvis_yaw = -deg(s.pelvis_yaw_deg) * std::cos(wave);
    const float pelvis_roll = deg(s.pelvis_roll_deg) * std::sin(wave - 2.0f * kPi * s.roll_lag);
    g.pelvis_rotation =
        rot_y(yaw + pelvis_yaw) * rot_x(deg(s.pelvis_tilt_deg)) * rot_z(pelvis_roll + lean);
    g.pelvis_position = path(t) + left * (sway - kLeanPivotHeight_m * std::sin(lean)) +
                        glm::vec3(0.0f, height, 0.0f);


    // Chest counter-rotates against the pelvis; the head looks where the path is going.
    const float chest_yaw = deg(s.chest_counter_yaw_deg) * std::cos(wave);
    const float chest_roll = -deg(s.chest_roll_deg) * std::sin(wave - 2.0f * kPi * s.roll_lag);
    g.chest_rotation =
        rot_y(yaw + chest_yaw) * rot_x(deg(s.chest_lean_deg)) * rot_z(chest_roll + lean);
    g.head_rotation = rot_y(yaw + req_.turn_rate * s.head_look_ahead_s) *
                      rot_x(deg(s.head_pitch_deg)) * rot_z(0.3f * lean);

    // Arms swing against the legs: the right arm leads when the left foot strikes.
    const float arm_wave = std::cos(wave - 2.0f * kPi * s.arm_lag);
    for (int side = 0; side < 2; ++side) {
      const float w = side == kRight ? arm_wave : -arm_wave;
      ArmGoal& arm = g.arms[side];
      arm.angles.swing = deg(s.arm_forward_deg + s.arm_swing_deg * w);
      arm.angles.abduction = deg(s.arm_abduction_deg);
      arm.angles.twist = deg(s.arm_twist_deg);
      arm.angles.elbow = deg(s.elbow_deg + s.elbow_swing_deg * (0.5f + 0.5f * w));
      arm.wrist_flex = deg(s.wrist_flex_deg);
      arm.raise = deg(s.shoulder_raise_deg);
    }

    for (int side = 0; side < 2; ++side) {
      g.legs[side].foot = foot_pose(feet[side]);
      // Knees point between the foot and the pelvis heading.
      g.legs[side].knee_direction =
          glm::normalize(forward_of(feet[side].yaw) + forward_of(yaw + pelvis_yaw));
    }
    return g;
  }

  // How far the pelvis must come down at time t so that no leg stretches past kPelvisReach.
  float required_lowering(float t) const {
    const BodyGoal g = goal_at(t);
    float lower = 0.0f;
    for (int side = 0; side < 2; ++side) {
      const glm::vec3 hip = rig_hip_position(g.pelvis_position, g.pelvis_rotation, side);
      const glm::vec3 d = hip - g.legs[side].foot.ankle;
      const float reach = kPelvisReach * dims::kLegLength;
      const float allowed = std::sqrt(std::max(reach * reach - d.x * d.x - d.z * d.z, 0.0f));
      lower = std::max(lower, d.y - allowed);
    }
    return lower;
  }

  // The lowering actually applied at each frame: the requirement's running maximum over
  // +-kLowerWindow_s, smoothed with a bump kernel of the same half-width. The maximum makes the
  // smoothed curve stay at or above the requirement, the kernel makes it C1, so the pelvis eases
  // down ahead of a long step and back up after it instead of following the leg's reach exactly.
  std::vector<float> pelvis_lowering(int frames) const {
    constexpr float kLowerWindow_s = 0.1f;
    constexpr int kSub = 8;  // grid samples per frame
    const float dt = 1.0f / (kFrameRate * kSub);
    const int h = static_cast<int>(std::lround(kLowerWindow_s / dt));
    const int n = (frames - 1) * kSub + 1 + 4 * h;
    std::vector<float> need(n), envelope(n, 0.0f);
    for (int i = 0; i < n; ++i) need[i] = required_lowering((i - 2 * h) * dt);
    for (int i = h; i + h < n; ++i) {
      for (int k = -h; k <= h; ++k) envelope[i] = std::max(envelope[i], need[i + k]);
    }
    std::vector<float> kernel(2 * h + 1);
    float sum = 0.0f;
    for (int k = -h; k <= h; ++k) {
      const float x = static_cast<float>(k) / (h + 1);
      sum += kernel[k + h] = (1.0f - x * x) * (1.0f - x * x);
    }
    std::vector<float> out(frames);
    for (int f = 0; f < frames; ++f) {
      const int c = f * kSub + 2 * h;
      float v = 0.0f;
      for (int k = -h; k <= h; ++k) v += kernel[k + h] * envelope[c + k];
      out[f] = v / sum;
    }
    return out;
  }

  const Skeleton& skeleton_;
  GaitRequest req_;
  const GaitStyle& style_;
  Curve stance_pitch_, stance_toe_, pelvis_height_;
};

}  // namespace

Clip author_gait(const Skeleton& skeleton, const GaitRequest& request) {
  return GaitAuthor(skeleton, request).build();
}

}  // namespace anima::content
