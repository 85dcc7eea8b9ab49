// Small math helpers and the humanoid's body dimensions, shared by the authoring sources.
//
// Angle conventions used by every table: pitch is about the body's lateral axis (+X), positive
// leans forward / tips the toes down; yaw is about +Y, positive turns left; roll is about the
// forward axis (+Z), positive tips the top to the character's right. body_rotation() composes
// them as yaw * pitch * roll.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "anima/content/humanoid.h"
#include "anima/core/transform.h"

namespace anima::content {

inline constexpr float kPi = std::numbers::pi_v<float>;
inline constexpr float kGravity = 9.81f;  // m/s^2
inline constexpr float kFrameRate = 30.0f;

constexpr float deg(float degrees) { return degrees * (kPi / 180.0f); }

// ---- body dimensions (metres), the single source for skeleton, mesh and rig ----
namespace dims {
inline constexpr float kHipsHeight = 1.00f;       // Hips joint above the ground in the rest pose
inline constexpr float kHipWidth = 0.09f;         // hip joint lateral offset from the Hips joint
inline constexpr float kHipDrop = 0.05f;          // hip joints below the Hips joint
inline constexpr float kThigh = 0.44f;            // hip to knee
inline constexpr float kShin = 0.43f;             // knee to ankle
inline constexpr float kAnkleHeight = 0.08f;      // ankle above the sole
inline constexpr float kHeelBack = 0.055f;        // heel contact behind the ankle
inline constexpr float kBallForward = 0.135f;     // ball (Toe joint) ahead of the ankle
inline constexpr float kToeLength = 0.07f;        // ball to toe tip
inline constexpr float kSpineLen = 0.10f;            // Hips to Spine
inline constexpr float kChestLen = 0.13f;            // Spine to Chest
inline constexpr float kUpperChestLen = 0.13f;       // Chest to UpperChest
inline constexpr float kNeckLen = 0.13f;             // UpperChest to Neck
inline constexpr float kHeadLen = 0.10f;             // Neck to Head (skull base)
inline constexpr float kClavicleUp = 0.07f;       // UpperChest to Shoulder, up
inline constexpr float kClavicleOut = 0.02f;      // UpperChest to Shoulder, sideways
inline constexpr float kClavicleLen = 0.16f;         // Shoulder to UpperArm (shoulder joint)
inline constexpr float kUpperArmLen = 0.29f;         // shoulder to elbow
inline constexpr float kForearmLen = 0.25f;          // elbow to wrist
inline constexpr float kHandLen = 0.17f;             // wrist to finger tips
inline constexpr float kLegLength = kThigh + kShin;
inline constexpr float kArmLength = kUpperArmLen + kForearmLen;
}  // namespace dims

// Side of a limb: 0 = left (+X), 1 = right (-X).
inline constexpr int kLeft = 0;
inline constexpr int kRight = 1;
constexpr float side_sign(int side) { return side == kLeft ? 1.0f : -1.0f; }

inline glm::quat axis_angle(const glm::vec3& axis, float angle) {
  return glm::angleAxis(angle, glm::normalize(axis));
}
inline glm::quat rot_x(float a) { return axis_angle(glm::vec3(1, 0, 0), a); }
inline glm::quat rot_y(float a) { return axis_angle(glm::vec3(0, 1, 0), a); }
inline glm::quat rot_z(float a) { return axis_angle(glm::vec3(0, 0, 1), a); }
inline glm::quat body_rotation(float pitch, float yaw, float roll) {
  return rot_y(yaw) * rot_x(pitch) * rot_z(roll);
}

// q^w along the shortest arc (w in [0, 1] spreads a rotation over several joints).
inline glm::quat quat_fraction(const glm::quat& q, float w) {
  return quat_slerp(glm::quat(1.0f, 0.0f, 0.0f, 0.0f), q, w);
}

// The rotation that maps local_axis to world_axis and turns local_side as close to world_side as
// the first constraint allows. Axes need not be unit or exactly orthogonal.
glm::quat rotation_from_axes(const glm::vec3& local_axis, const glm::vec3& local_side,
                             const glm::vec3& world_axis, const glm::vec3& world_side);

// Horizontal (x, z) direction of a yaw: yaw 0 faces +Z.
inline glm::vec3 forward_of(float yaw) { return glm::vec3(std::sin(yaw), 0.0f, std::cos(yaw)); }
inline glm::vec3 left_of(float yaw) { return glm::vec3(std::cos(yaw), 0.0f, -std::sin(yaw)); }

inline float clamp01(float x) { return std::clamp(x, 0.0f, 1.0f); }
inline float smoothstep(float x) {
  x = clamp01(x);
  return x * x * (3.0f - 2.0f * x);
}
inline float smootherstep(float x) {
  x = clamp01(x);
  return x * x * x * (x * (6.0f * x - 15.0f) + 10.0f);
}
// C1 max(x, 0): exact outside (-eps, eps), a quadratic blend inside.
inline float soft_positive(float x, float eps) {
  if (x <= -eps) return 0.0f;
  if (x >= eps) return x;
  return (x + eps) * (x + eps) / (4.0f * eps);
}
// C1 max(a, b).
inline float soft_max(float a, float b, float eps) { return b + soft_positive(a - b, eps); }

// Quintic Hermite on s in [0, 1] through values p, tangents m and second derivatives a (all per
// unit s) at both ends: continuous up to the acceleration where two pieces meet.
template <class T>
T quintic_hermite(const T& p0, const T& m0, const T& a0, const T& p1, const T& m1, const T& a1,
                  float s) {
  const float s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
  const float h0 = 1.0f - 10.0f * s3 + 15.0f * s4 - 6.0f * s5;
  return h0 * p0 + (s - 6.0f * s3 + 8.0f * s4 - 3.0f * s5) * m0 +
         (0.5f * s2 - 1.5f * s3 + 1.5f * s4 - 0.5f * s5) * a0 + (0.5f * s3 - s4 + 0.5f * s5) * a1 +
         (-4.0f * s3 + 7.0f * s4 - 3.0f * s5) * m1 + (1.0f - h0) * p1;
}
// d/ds of quintic_hermite.
template <class T>
T quintic_hermite_slope(const T& p0, const T& m0, const T& a0, const T& p1, const T& m1,
                        const T& a1, float s) {
  const float s2 = s * s, s3 = s2 * s, s4 = s3 * s;
  return (-30.0f * s2 + 60.0f * s3 - 30.0f * s4) * (p0 - p1) +
         (1.0f - 18.0f * s2 + 32.0f * s3 - 15.0f * s4) * m0 +
         (s - 4.5f * s2 + 6.0f * s3 - 2.5f * s4) * a0 + (1.5f * s2 - 4.0f * s3 + 2.5f * s4) * a1 +
         (-12.0f * s2 + 28.0f * s3 - 15.0f * s4) * m1;
}

}  // namespace anima::content
