#include "builtin_rig.h"

#include <cmath>
#include <string>
#include <vector>

namespace game {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kRate = 30.0f;

enum J : int {
  kHips,
  kSpine,
  kChest,
  kNeck,
  kHead,
  kHeadEnd,
  kLShoulder,
  kLArm,
  kLForearm,
  kLHand,
  kRShoulder,
  kRArm,
  kRForearm,
  kRHand,
  kLUpLeg,
  kLLeg,
  kLFoot,
  kLToe,
  kRUpLeg,
  kRLeg,
  kRFoot,
  kRToe,
  kCount
};

struct Motion {
  // Joint angles (radians about local X unless stated) as functions of time.
  float hip_bob = 0, hips_twist = 0, spine_bend = 0, chest_twist = 0;
  float l_thigh = 0, r_thigh = 0, l_knee = 0, r_knee = 0, l_ankle = 0, r_ankle = 0;
  float l_arm = 0, r_arm = 0, l_elbow = 0, r_elbow = 0, l_arm_raise = 0, r_arm_raise = 0;
  float hip_height = 0;
};

glm::quat rx(float a) { return glm::angleAxis(a, glm::vec3(1, 0, 0)); }
glm::quat ry(float a) { return glm::angleAxis(a, glm::vec3(0, 1, 0)); }
glm::quat rz(float a) { return glm::angleAxis(a, glm::vec3(0, 0, 1)); }

std::vector<anima::Transform> rest_pose() {
  std::vector<anima::Transform> r(kCount);
  auto at = [&](int j, float x, float y, float z) { r[j].translation = {x, y, z}; };
  at(kHips, 0, 0.95f, 0);
  at(kSpine, 0, 0.1f, 0);
  at(kChest, 0, 0.2f, 0);
  at(kNeck, 0, 0.22f, 0);
  at(kHead, 0, 0.08f, 0);
  at(kHeadEnd, 0, 0.16f, 0);
  at(kLShoulder, 0.05f, 0.17f, 0);
  at(kLArm, 0.13f, 0, 0);
  at(kLForearm, 0, -0.28f, 0);
  at(kLHand, 0, -0.25f, 0);
  at(kRShoulder, -0.05f, 0.17f, 0);
  at(kRArm, -0.13f, 0, 0);
  at(kRForearm, 0, -0.28f, 0);
  at(kRHand, 0, -0.25f, 0);
  at(kLUpLeg, 0.1f, -0.04f, 0);
  at(kLLeg, 0, -0.43f, 0);
  at(kLFoot, 0, -0.42f, 0);
  at(kLToe, 0, -0.06f, 0.15f);
  at(kRUpLeg, -0.1f, -0.04f, 0);
  at(kRLeg, 0, -0.43f, 0);
  at(kRFoot, 0, -0.42f, 0);
  at(kRToe, 0, -0.06f, 0.15f);
  return r;
}

std::vector<anima::Transform> pose(const Motion& m) {
  std::vector<anima::Transform> p = rest_pose();
  p[kHips].translation.y += m.hip_bob + m.hip_height;
  p[kHips].rotation = ry(m.hips_twist);
  p[kSpine].rotation = rx(m.spine_bend);
  p[kChest].rotation = ry(m.chest_twist);
  // Arms hang along -Y; a negative X rotation swings them forward.
  p[kLArm].rotation = rz(0.08f + m.l_arm_raise) * rx(m.l_arm);
  p[kRArm].rotation = rz(-0.08f - m.r_arm_raise) * rx(m.r_arm);
  p[kLForearm].rotation = rx(m.l_elbow);
  p[kRForearm].rotation = rx(m.r_elbow);
  p[kLUpLeg].rotation = rx(m.l_thigh);
  p[kRUpLeg].rotation = rx(m.r_thigh);
  p[kLLeg].rotation = rx(m.l_knee);
  p[kRLeg].rotation = rx(m.r_knee);
  p[kLFoot].rotation = rx(m.l_ankle);
  p[kRFoot].rotation = rx(m.r_ankle);
  return p;
}

using MotionFn = Motion (*)(float t, float duration);

anima::Result<anima::Clip> make(const char* name, float duration, bool looping, float speed,
                                float turn, MotionFn fn) {
  const int frames = static_cast<int>(std::lround(duration * kRate)) + 1;
  std::vector<anima::Transform> data;
  std::vector<anima::RootSample> root;
  glm::vec2 p(0.0f);
  float yaw = 0.0f;
  for (int f = 0; f < frames; ++f) {
    const float t = f / kRate;
    const auto pz = pose(fn(t, duration));
    data.insert(data.end(), pz.begin(), pz.end());
    root.push_back({p, yaw});
    const float mid = yaw + 0.5f * turn / kRate;
    p += glm::vec2(std::sin(mid), std::cos(mid)) * (speed / kRate);
    yaw += turn / kRate;
  }
  return anima::Clip::create(name, kRate, kCount, std::move(data), std::move(root), looping);
}

Motion gait(float t, float d, float amp, float bend) {
  const float ph = 2.0f * kPi * t / d;
  Motion m;
  m.l_thigh = -amp * std::sin(ph);
  m.r_thigh = amp * std::sin(ph);
  m.l_knee = bend * std::max(0.0f, std::sin(ph + 1.6f)) + 0.05f;
  m.r_knee = bend * std::max(0.0f, -std::sin(ph + 1.6f)) + 0.05f;
  m.l_ankle = -0.3f * amp * std::sin(ph + 0.5f);
  m.r_ankle = 0.3f * amp * std::sin(ph + 0.5f);
  m.l_arm = 0.8f * amp * std::sin(ph);
  m.r_arm = -0.8f * amp * std::sin(ph);
  m.l_elbow = m.r_elbow = -0.3f - 0.6f * bend;
  m.hip_bob = -0.03f * amp * std::cos(2.0f * ph) - 0.02f * bend;
  m.hips_twist = 0.12f * amp * std::sin(ph);
  m.chest_twist = -0.2f * amp * std::sin(ph);
  m.spine_bend = 0.05f + 0.12f * bend;
  return m;
}

Motion walk(float t, float d) { return gait(t, d, 0.45f, 0.6f); }
Motion run(float t, float d) { return gait(t, d, 0.75f, 1.2f); }
Motion idle(float t, float d) {
  Motion m;
  const float b = std::sin(2.0f * kPi * t / d);
  m.spine_bend = 0.03f * b;
  m.l_elbow = m.r_elbow = -0.15f;
  m.l_arm = m.r_arm = 0.02f * b;
  m.hip_bob = 0.005f * b;
  return m;
}

// A strike: wind up, hit at 40% of the clip, recover. `side` turns the torso (+ left).
Motion strike(float t, float d, float side, float height) {
  const float x = t / d;
  const float hit = std::exp(-std::pow((x - 0.4f) / 0.16f, 2.0f));
  Motion m = idle(t, d);
  m.chest_twist = side * 0.5f * hit - 0.35f * hit * (side == 0.0f);
  m.r_arm = -(1.45f + height) * hit;
  m.r_elbow = -1.4f * (1.0f - hit) * std::min(1.0f, x * 5.0f);
  m.l_arm = -0.6f * std::min(1.0f, x * 4.0f) * (1.0f - 0.5f * hit);
  m.l_elbow = -1.8f * std::min(1.0f, x * 4.0f) * (x < 0.85f ? 1.0f : (1.0f - x) / 0.15f);
  m.r_knee = m.l_knee = 0.2f * hit - 0.05f * (height < 0);
  m.hip_bob = -0.03f * hit + 0.1f * std::min(0.0f, height) * hit;
  m.spine_bend = -0.25f * std::min(0.0f, height) * hit + 0.05f * hit;
  return m;
}
Motion punch_forward(float t, float d) { return strike(t, d, 0.0f, 0.0f); }
Motion punch_left(float t, float d) { return strike(t, d, 0.9f, 0.0f); }
Motion punch_right(float t, float d) { return strike(t, d, -0.9f, 0.0f); }
Motion punch_high(float t, float d) { return strike(t, d, 0.0f, 0.6f); }
Motion punch_low(float t, float d) { return strike(t, d, 0.0f, -0.7f); }
Motion kick(float t, float d) {
  const float x = t / d;
  const float hit = std::exp(-std::pow((x - 0.45f) / 0.18f, 2.0f));
  Motion m = idle(t, d);
  m.r_thigh = -1.5f * hit;
  m.r_knee = 1.3f * (1.0f - hit) * std::min(1.0f, x * 4.0f) * std::min(1.0f, (1.0f - x) * 4.0f);
  m.l_knee = 0.15f * hit;
  m.spine_bend = -0.3f * hit;
  m.l_arm = -0.4f * hit;
  m.r_arm = 0.5f * hit;
  return m;
}
Motion jump(float t, float d) {
  const float x = t / d;
  Motion m = idle(t, d);
  const float crouch =
      std::exp(-std::pow((x - 0.18f) / 0.1f, 2.0f)) + std::exp(-std::pow((x - 0.9f) / 0.08f, 2.0f));
  const float air = x > 0.28f && x < 0.82f ? std::sin(kPi * (x - 0.28f) / 0.54f) : 0.0f;
  m.hip_height = 0.45f * air - 0.2f * crouch;
  m.l_thigh = m.r_thigh = -0.9f * crouch - 0.4f * air;
  m.l_knee = m.r_knee = 1.6f * crouch + 0.7f * air;
  m.l_ankle = m.r_ankle = -0.6f * crouch;
  m.l_arm = m.r_arm = -2.2f * air + 0.5f * crouch;
  m.spine_bend = 0.3f * crouch;
  return m;
}

}  // namespace

anima::Result<anima::CharacterModel> make_builtin_model() {
  const std::vector<std::string> names = {
      "Hips",         "Spine",     "Chest",       "Neck",     "Head",          "HeadEnd",
      "LeftShoulder", "LeftArm",   "LeftForeArm", "LeftHand", "RightShoulder", "RightArm",
      "RightForeArm", "RightHand", "LeftUpLeg",   "LeftLeg",  "LeftFoot",      "LeftToe",
      "RightUpLeg",   "RightLeg",  "RightFoot",   "RightToe"};
  const std::vector<int16_t> parents = {-1, 0,  1,  2, 3,  4,  2,  6, 7,  8,  2,
                                        10, 11, 12, 0, 14, 15, 16, 0, 18, 19, 20};
  auto skeleton = anima::Skeleton::create(names, parents, rest_pose());
  if (!skeleton) return skeleton.error();
  struct Spec {
    const char* name;
    float duration;
    bool looping;
    float speed, turn;
    MotionFn fn;
  };
  const Spec specs[] = {
      {"idle", 3.0f, true, 0.0f, 0.0f, idle},
      {"walk", 1.1f, true, 1.4f, 0.0f, walk},
      {"walk_turn_left_gentle", 1.1f, true, 1.3f, 0.5f, walk},
      {"walk_turn_right_gentle", 1.1f, true, 1.3f, -0.5f, walk},
      {"walk_turn_left_sharp", 1.1f, true, 1.1f, 1.4f, walk},
      {"walk_turn_right_sharp", 1.1f, true, 1.1f, -1.4f, walk},
      {"run", 0.7f, true, 3.8f, 0.0f, run},
      {"run_turn_left", 0.7f, true, 3.6f, 0.9f, run},
      {"run_turn_right", 0.7f, true, 3.6f, -0.9f, run},
      {"punch_forward", 0.8f, false, 0.0f, 0.0f, punch_forward},
      {"punch_left", 0.8f, false, 0.0f, 0.0f, punch_left},
      {"punch_right", 0.8f, false, 0.0f, 0.0f, punch_right},
      {"punch_high", 0.8f, false, 0.0f, 0.0f, punch_high},
      {"punch_low", 0.8f, false, 0.0f, 0.0f, punch_low},
      {"kick", 1.0f, false, 0.0f, 0.0f, kick},
      {"jump", 1.2f, false, 1.5f, 0.0f, jump},
  };
  std::vector<anima::Clip> clips;
  for (const Spec& s : specs) {
    auto c = make(s.name, s.duration, s.looping, s.speed, s.turn, s.fn);
    if (!c) return c.error();
    clips.push_back(std::move(c).value());
  }
  // The built-in rig's clips are authored under their role names.
  const std::vector<anima::ClipRoleEntry> roles = anima::roles_named_like_clips(clips);
  return anima::CharacterModel::create("builtin", std::move(skeleton).value(), std::move(clips), roles);
}

}  // namespace game
