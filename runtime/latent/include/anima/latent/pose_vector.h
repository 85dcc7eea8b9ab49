// Pose and velocity vectors of the latent model (layout version 1, docs/latent-model.md).
//
// Pose vector y (1 + 4 J + 3 (J - 1) floats for J joints): y[0] root height (m); y[1..4] the root
// rotation with its yaw about +Y removed (tilt only), quaternion x, y, z, w; then joints 1 .. J-1,
// one quaternion (x, y, z, w) each, in local space; then the local translations of joints
// 1 .. J-1 (m), 3 floats each (constant for most skeletons; the model leaves constant channels
// out, but a pelvis below a ground-level root moves). Root horizontal position and yaw are not
// in y; they live in the velocity vector, as in Levine et al. 2012 §4.1.
//
// Velocity vector ẏ (4 + 3 J + 3 (J - 1) floats): [0] and [1] the root's horizontal velocity
// (x, z) in the heading frame of the earlier frame (m/s); [2] yaw rate (rad/s); [3] root height
// rate (m/s); then per joint j (0 = root tilt) the local angular velocity (rad/s), 3 floats; then
// the local linear velocity of joints 1 .. J-1 (m/s), 3 floats each.
//
// Quaternion signs: a pose vector is only meaningful next to others on the same hemisphere, so
// pose_to_vector flips each quaternion to the hemisphere of a reference vector (the model's mean
// pose). Everything here is allocation-free, O(J) and deterministic.
#pragma once

#include <span>

#include "anima/core/transform.h"

namespace anima::latent {

inline constexpr int kVelocityLocalX = 0;
inline constexpr int kVelocityLocalZ = 1;
inline constexpr int kVelocityYawRate = 2;
inline constexpr int kVelocityHeight = 3;
inline constexpr int kVelocityAngular = 4;
// The root channels a synthesis loop integrates: local x, local z, yaw rate.
inline constexpr int kRootVelocityChannels = 3;

constexpr int pose_vector_size(int joint_count) {
  return joint_count > 0 ? 1 + 4 * joint_count + 3 * (joint_count - 1) : 0;
}
constexpr int velocity_vector_size(int joint_count) {
  return joint_count > 0 ? 4 + 3 * joint_count + 3 * (joint_count - 1) : 0;
}
// Where joint j's (j >= 1) translation starts in a pose vector / its velocity in ẏ.
constexpr int pose_translation_offset(int joint_count, int joint) {
  return 1 + 4 * joint_count + 3 * (joint - 1);
}
constexpr int velocity_translation_offset(int joint_count, int joint) {
  return 4 + 3 * joint_count + 3 * (joint - 1);
}

// local.size() == J, y.size() == pose_vector_size(J); reference empty or pose_vector_size(J).
// The root's yaw is removed here, so a world-space root works as well as a heading-local one.
void pose_to_vector(std::span<const Transform> local, std::span<const float> reference,
                    std::span<float> y);

// Inverse of pose_to_vector: quaternions are normalised (identity when degenerate); the root
// gets translation (0, y[0], 0), the other joints their translations from y; scales come from
// the rest pose. rest.size() == local.size() == J.
void vector_to_pose(std::span<const float> y, std::span<const Transform> rest,
                    std::span<Transform> local);

// Velocity vector of the step from pose a to pose b, dt seconds apart (dt > 0). `root_step` is
// b's heading frame relative to a's (translation in a's heading frame, yaw difference), e.g.
// clip_root_delta between the two frame times. a and b are local poses as for pose_to_vector.
void velocity_between(std::span<const Transform> a, std::span<const Transform> b,
                      glm::vec2 root_translation, float root_yaw, float dt,
                      std::span<float> ydot);

}  // namespace anima::latent
