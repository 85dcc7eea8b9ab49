// Strikes from an orthodox fighting stance (left foot forward, hands up): five punches toward
// target points in different directions, and a front kick with the rear (right) leg.
//
// A punch is one table row (PunchStyle) plus a shared timing table: the fist leaves the guard,
// drives along a line (a curve for hooks) to the target by the apex, holds an instant and
// returns. The hips and chest rotate into the punch, the pelvis shifts toward the target and the
// rear heel pivots up on the ball for punches thrown with the rear hand. The wrist is placed with
// IK, so it reaches the target point exactly when that is in reach (kept so by construction:
// tests check 5 cm at the apex). The idle hand stays in guard, the head looks at the target.
#include <cmath>

#include "actions.h"
#include "authoring_math.h"
#include "curve.h"
#include "foot.h"

namespace anima::content {
namespace {

constexpr float kPunchDuration_s = 1.0f;
constexpr float kPunchApex_s = 0.37f;  // middle of the hold at full extension
constexpr float kKickDuration_s = 1.3f;
constexpr float kKickApex_s = 0.63f;

// ---- the fighting stance ----
const Plant kLeadPlant{{0.10f, 0.0f, 0.10f}, deg(-10.0f)};
const Plant kRearPlant{{-0.14f, 0.0f, -0.26f}, deg(-35.0f)};
const glm::vec3 kStancePelvis(-0.01f, 0.95f, -0.07f);
constexpr float kStancePelvisYaw_deg = -25.0f;
constexpr float kStanceChestYaw_deg = -15.0f;
constexpr float kStanceChestPitch_deg = 8.0f;
// Guard: wrists in the UpperChest frame, elbows down and a little out.
const glm::vec3 kGuardWrist[2] = {{0.09f, 0.16f, 0.30f}, {-0.10f, 0.17f, 0.22f}};
constexpr float kGuardRoll_deg = 30.0f;

struct PunchStyle {
  const char* clip;
  int hand;
  glm::vec3 target;          // wrist target, world
  float chest_yaw_deg;       // chest rotation into the punch (added to the stance)
  float chest_pitch_deg;
  float pelvis_yaw_deg;
  float pelvis_drop_m;       // negative rises
  float pelvis_shift_m;      // toward the target, horizontally
  float rear_heel_deg;       // rear foot pivots up on its ball
  float hook_m;              // sideways bulge of the fist's path
  glm::vec3 elbow_direction; // at the apex, world
  float roll_deg;            // fist roll at the apex (90 = palm down)
};

// clang-format off
const PunchStyle kPunches[] = {
  // clip             hand    target                  chest yaw pitch pelvis yaw drop   shift  heel  hook   elbow              roll
  {"punch_forward", kRight, {-0.03f, 1.42f, 0.60f},   30.0f,  6.0f,  25.0f,   0.02f, 0.06f, 25.0f, 0.00f, {-0.3f, -1.0f, 0.0f}, 90.0f},
  {"punch_left",    kLeft,  { 0.46f, 1.38f, 0.44f},   25.0f,  4.0f,  15.0f,   0.01f, 0.05f,  0.0f, 0.05f, { 0.3f, -1.0f, 0.0f}, 80.0f},
  {"punch_right",   kRight, {-0.50f, 1.38f, 0.45f},   10.0f,  4.0f,  10.0f,   0.01f, 0.05f, 15.0f, 0.05f, {-0.4f, -1.0f, 0.0f}, 80.0f},
  {"punch_high",    kRight, {-0.06f, 1.70f, 0.45f},   25.0f, -6.0f,  20.0f,  -0.02f, 0.06f, 25.0f, 0.00f, {-0.4f, -1.0f, 0.2f}, 70.0f},
  {"punch_low",     kRight, {-0.03f, 0.99f, 0.52f},   20.0f, 22.0f,  15.0f,   0.10f, 0.05f, 20.0f, 0.00f, {-0.5f, -0.3f, -1.0f}, 60.0f},
};
// clang-format on

// The kick's target for the ball of the right foot (Toe joint), world.
const glm::vec3 kKickTarget(-0.07f, 1.00f, 0.80f);

// Shared punch timing: `reach` moves the fist from guard (0) to the target (1), a slight
// negative value cocks it first; `drive` turns the body and leads the fist a little.
const Curve& punch_reach() {
  static const Curve c({{0.0f, 0.0f}, {0.10f, -0.06f}, {0.32f, 1.0f}, {0.42f, 1.0f},
                        {0.78f, 0.0f}, {1.0f, 0.0f}});
  return c;
}
const Curve& punch_drive() {
  static const Curve c({{0.0f, 0.0f}, {0.10f, -0.15f}, {0.30f, 1.0f}, {0.44f, 1.0f},
                        {0.82f, 0.0f}, {1.0f, 0.0f}});
  return c;
}

glm::quat look_at(const glm::vec3& from, const glm::vec3& to) {
  const glm::vec3 d = to - from;
  const float yaw = std::atan2(d.x, d.z);
  const float pitch = std::atan2(-d.y, std::sqrt(d.x * d.x + d.z * d.z));
  return body_rotation(pitch, yaw, 0.0f);
}

// Stance goal with both arms in guard (IK wrists in the chest frame).
BodyGoal stance_goal(const Skeleton& skeleton, float pelvis_yaw, float chest_yaw, float chest_pitch,
                     const glm::vec3& pelvis, float pelvis_pitch = deg(5.0f)) {
  BodyGoal g;
  g.pelvis_position = pelvis;
  g.pelvis_rotation = body_rotation(pelvis_pitch, pelvis_yaw, 0.0f);
  g.chest_rotation = body_rotation(chest_pitch, chest_yaw, 0.0f);
  g.head_rotation = body_rotation(deg(-3.0f), 0.0f, 0.0f);
  const Transform chest = rig_chest_transform(skeleton, g);
  for (int side = 0; side < 2; ++side) {
    ArmGoal& a = g.arms[side];
    a.ik = true;
    a.wrist = transform_point(chest, kGuardWrist[side]);
    a.elbow_direction = chest.rotation * glm::vec3(side_sign(side) * 0.35f, -1.0f, -0.3f);
    a.hand_roll = deg(kGuardRoll_deg);
  }
  return g;
}

void stance_legs(BodyGoal& g, const FootState& lead, const FootState& rear) {
  g.legs[kLeft].foot = foot_pose(lead);
  g.legs[kRight].foot = foot_pose(rear);
  g.legs[kLeft].knee_direction = forward_of(lead.yaw) + glm::vec3(0.1f, 0.0f, 0.0f);
  g.legs[kRight].knee_direction = forward_of(rear.yaw) + glm::vec3(-0.1f, 0.0f, 0.0f);
}

Clip author_punch(const Skeleton& skeleton, const PunchStyle& p) {
  return clip_from_goals(skeleton, p.clip, kPunchDuration_s, false, [&skeleton, &p](float t) {
    const float r = punch_reach()(t);
    const float d = punch_drive()(t);
    const glm::vec3 to_target = glm::normalize(
        glm::vec3(p.target.x - kStancePelvis.x, 0.0f, p.target.z - kStancePelvis.z));
    const glm::vec3 pelvis = kStancePelvis + to_target * (p.pelvis_shift_m * d) -
                             glm::vec3(0.0f, p.pelvis_drop_m * std::max(d, 0.0f), 0.0f);
    BodyGoal g = stance_goal(skeleton, deg(kStancePelvisYaw_deg + p.pelvis_yaw_deg * d),
                             deg(kStanceChestYaw_deg + p.chest_yaw_deg * d),
                             deg(kStanceChestPitch_deg + p.chest_pitch_deg * d), pelvis);
    ArmGoal& arm = g.arms[p.hand];
    const glm::vec3 guard = arm.wrist;
    // Blend weight for the elbow, roll and hook: eases in from the guard (C1 where reach
    // crosses 0 after the cock).
    const float rc = smoothstep(r);
    glm::vec3 out(side_sign(p.hand), 0.0f, 0.0f);
    arm.wrist = guard + (p.target - guard) * r + out * (p.hook_m * std::sin(kPi * rc));
    arm.elbow_direction = glm::mix(arm.elbow_direction, glm::normalize(p.elbow_direction), rc);
    arm.hand_roll = deg(kGuardRoll_deg + (p.roll_deg - kGuardRoll_deg) * rc);
    const float heel = p.hand == kRight ? deg(p.rear_heel_deg) * std::max(d, 0.0f) : 0.0f;
    stance_legs(g, foot_on_ground(kLeadPlant, 0.0f), foot_on_ground(kRearPlant, heel));
    const glm::vec3 head = pelvis + glm::vec3(0.0f, 0.62f, 0.05f);
    const glm::quat guard_look = g.head_rotation;
    g.head_rotation = quat_slerp(guard_look, look_at(head, p.target), 0.6f * clamp01(d));
    return g;
  });
}

Clip author_kick(const Skeleton& skeleton) {
  // Keys (s -> value). The right foot pivots up on its ball, chambers the knee, extends the ball
  // of the foot into the target, re-chambers and sets down where it started.
  const float lift = 0.25f, down = 1.05f;
  const FootState ground_ball = foot_on_ground(kRearPlant, deg(25.0f));
  const glm::vec3 ball0 = foot_pose(ground_ball).ankle +
                          foot_pose(ground_ball).rotation *
                              glm::vec3(0.0f, kBallHeight - dims::kAnkleHeight, dims::kBallForward);
  const glm::vec3 chamber(-0.10f, 0.62f, 0.25f);
  auto axis = [&](int i) {
    return Curve({{lift, ball0[i], 0.0f}, {0.42f, chamber[i]}, {0.58f, kKickTarget[i]},
                  {0.68f, kKickTarget[i]}, {0.86f, chamber[i]}, {down, ball0[i], 0.0f}});
  };
  const Curve ball_x = axis(0), ball_y = axis(1), ball_z = axis(2);
  const Curve rear_pitch({{0.06f, 0.0f}, {lift, 25.0f}, {0.42f, 55.0f}, {0.58f, 20.0f},
                          {0.68f, 20.0f}, {0.86f, 55.0f}, {down, 25.0f}, {1.2f, 0.0f}});
  const Curve rear_toe({{lift, -25.0f}, {0.45f, 0.0f}, {0.58f, -35.0f}, {0.68f, -35.0f},
                        {0.86f, 0.0f}, {down, -25.0f}});
  const Curve rear_yaw({{lift, -35.0f}, {0.45f, -5.0f}, {0.86f, -5.0f}, {down, -35.0f}});
  const Curve pelvis_x({{0.0f, -0.01f}, {0.22f, 0.05f}, {0.95f, 0.05f}, {1.25f, -0.01f}});
  const Curve pelvis_y({{0.0f, 0.95f}, {0.3f, 0.96f}, {0.58f, 0.93f}, {0.7f, 0.93f}, {1.25f, 0.95f}});
  const Curve pelvis_z({{0.0f, -0.07f}, {0.22f, 0.0f}, {0.58f, -0.05f}, {0.7f, -0.05f},
                        {1.0f, 0.0f}, {1.25f, -0.07f}});
  const Curve pelvis_yaw({{0.0f, -25.0f}, {0.35f, 0.0f}, {0.58f, 10.0f}, {0.7f, 10.0f},
                          {1.05f, -10.0f}, {1.3f, -25.0f}});
  const Curve pelvis_pitch({{0.0f, 5.0f}, {0.58f, -12.0f}, {0.7f, -12.0f}, {1.1f, 5.0f}});
  const Curve chest_pitch({{0.0f, 8.0f}, {0.4f, 0.0f}, {0.58f, -14.0f}, {0.7f, -14.0f},
                           {1.0f, 2.0f}, {1.3f, 8.0f}});
  const Curve chest_yaw({{0.0f, -15.0f}, {0.58f, 0.0f}, {0.7f, 0.0f}, {1.3f, -15.0f}});

  return clip_from_goals(skeleton, "kick", kKickDuration_s, false, [=, &skeleton](float t) {
    const glm::vec3 pelvis(pelvis_x(t), pelvis_y(t), pelvis_z(t));
    BodyGoal g = stance_goal(skeleton, deg(pelvis_yaw(t)), deg(chest_yaw(t)), deg(chest_pitch(t)),
                             pelvis, deg(pelvis_pitch(t)));
    FootState rear;
    if (t <= lift || t >= down) {
      rear = foot_on_ground(kRearPlant, deg(rear_pitch(t)));
    } else {
      // In the air the ball of the foot is keyed; the ankle follows from the foot's orientation.
      FootPose fp;
      fp.rotation = rot_y(deg(rear_yaw(t))) * rot_x(deg(rear_pitch(t)));
      fp.ankle = glm::vec3(ball_x(t), ball_y(t), ball_z(t)) -
                 fp.rotation * glm::vec3(0.0f, kBallHeight - dims::kAnkleHeight, dims::kBallForward);
      fp.toe_bend = deg(rear_toe(t));
      rear.heel = fp.ankle + fp.rotation * humanoid_heel_point();
      rear.yaw = deg(rear_yaw(t));
      rear.pitch = deg(rear_pitch(t));
      rear.toe_bend = fp.toe_bend;
    }
    stance_legs(g, foot_on_ground(kLeadPlant, 0.0f), rear);
    // The chambered knee points up and forward.
    const float air = smoothstep((t - lift) / 0.12f) * (1.0f - smoothstep((t - (down - 0.12f)) / 0.12f));
    g.legs[kRight].knee_direction =
        glm::normalize(glm::mix(g.legs[kRight].knee_direction, glm::vec3(0.0f, 0.7f, 1.0f), air));
    return g;
  });
}

}  // namespace

std::vector<StrikeSpec> humanoid_strikes() {
  std::vector<StrikeSpec> out;
  for (const PunchStyle& p : kPunches) {
    out.push_back({p.clip, p.hand == kLeft ? kLeftHand : kRightHand, glm::vec3(0.0f), p.target,
                   kPunchApex_s});
  }
  out.push_back({"kick", kRightToe, glm::vec3(0.0f), kKickTarget, kKickApex_s});
  return out;
}

float strike_duration(std::string_view clip) {
  return clip == "kick" ? kKickDuration_s : kPunchDuration_s;
}

Result<Clip> author_strike(const Skeleton& skeleton, std::string_view name) {
  for (const PunchStyle& p : kPunches) {
    if (name == p.clip) return author_punch(skeleton, p);
  }
  if (name == "kick") return author_kick(skeleton);
  return make_error("humanoid: no action named '" + std::string(name) + "'");
}

}  // namespace anima::content
