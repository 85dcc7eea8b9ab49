// Transform: translation, unit rotation quaternion and optional per-axis scale (TRS), plus the
// quaternion helpers every module shares.
//
// Units and conventions (docs/architecture.md): metres, seconds, radians; right-handed, +Y up;
// characters face +Z in their own frame. glm::quat is stored x,y,z,w and constructed as
// glm::quat(w, x, y, z). Everything here is allocation-free and deterministic.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace anima {

struct Transform {
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  glm::vec3 scale{1.0f};

  static Transform identity() { return {}; }
};

// parent * child: the child expressed in the parent's space. Exact for uniform scale; with
// non-uniform parent scale the result is the usual TRS approximation (no shear), as in glTF
// runtimes. Use fk_matrices() where exact matrices are needed.
Transform transform_mul(const Transform& parent, const Transform& child);
// inverse such that transform_mul(transform_inverse(a), a) == identity (for uniform scale).
Transform transform_inverse(const Transform& t);
glm::vec3 transform_point(const Transform& t, const glm::vec3& p);
glm::mat4 transform_to_mat4(const Transform& t);

// Shortest-arc interpolation: b is negated when dot(a, b) < 0. quat_slerp falls back to
// normalized lerp when the quaternions are within 1e-6 rad. Results are unit length.
glm::quat quat_slerp(const glm::quat& a, const glm::quat& b, float t);
glm::quat quat_nlerp(const glm::quat& a, const glm::quat& b, float t);
// Returns q or -q, whichever lies on the same hemisphere as reference (dot >= 0).
glm::quat quat_align(const glm::quat& q, const glm::quat& reference);
// Angle of the rotation from a to b in radians, in [0, pi].
float quat_angle_between(const glm::quat& a, const glm::quat& b);

// Heading (yaw about +Y) of a rotation: the angle of its rotated +Z axis projected on the ground,
// atan2(f.x, f.z). Returns 0 when the forward axis is vertical.
float quat_heading(const glm::quat& q);
glm::quat quat_from_yaw(float yaw);

}  // namespace anima
