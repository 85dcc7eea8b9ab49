// Rotation helpers shared by the constraint solvers (private to the module).
#pragma once

#include <cmath>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

// GCC leaves glm's small quaternion functions out of line in these files; inlining them into the
// per-frame entry points halves their cost.
#if defined(__GNUC__)
#define ANIMA_FLATTEN __attribute__((flatten))
#else
#define ANIMA_FLATTEN
#endif

namespace anima::constraints {

// The shortest rotation taking unit vector `from` onto unit vector `to` (a half-turn about an
// axis perpendicular to `from` when they are opposite).
inline glm::quat rotation_between(const glm::vec3& from, const glm::vec3& to) {
  const float c = glm::dot(from, to);
  if (c < -0.999999f) {
    glm::vec3 axis = glm::cross(glm::vec3(1.0f, 0.0f, 0.0f), from);
    if (glm::dot(axis, axis) < 1e-6f) axis = glm::cross(glm::vec3(0.0f, 1.0f, 0.0f), from);
    axis = glm::normalize(axis);
    return glm::quat(0.0f, axis.x, axis.y, axis.z);
  }
  const glm::vec3 x = glm::cross(from, to);
  return glm::normalize(glm::quat(1.0f + c, x.x, x.y, x.z));
}

// The same for `from` of any non-zero length `from_len` (= |from|) onto unit `to`: the quaternion
// (|from| + from.to, from x to) normalised, without dividing `from` first.
inline glm::quat rotation_between(const glm::vec3& from, const glm::vec3& to, float from_len) {
  const float c = glm::dot(from, to);
  if (c < -0.999999f * from_len) return rotation_between(from / from_len, to);
  const glm::vec3 x = glm::cross(from, to);
  return glm::normalize(glm::quat(from_len + c, x.x, x.y, x.z));
}

// The rotation about unit `axis` taking the direction of `from` onto that of `to` (vectors
// perpendicular to it, of any non-zero lengths whose product is `lengths`).
inline glm::quat rotation_about(const glm::vec3& axis, const glm::vec3& from, const glm::vec3& to,
                                float lengths) {
  const float c = glm::dot(from, to);
  if (c < -0.999999f * lengths) return glm::quat(0.0f, axis.x, axis.y, axis.z);
  const float s = glm::dot(glm::cross(from, to), axis);
  return glm::normalize(glm::quat(lengths + c, s * axis.x, s * axis.y, s * axis.z));
}

// Unit vector or zero.
inline glm::vec3 safe_normalize(const glm::vec3& v) {
  const float l2 = glm::dot(v, v);
  return l2 > 1e-20f ? v / std::sqrt(l2) : glm::vec3(0.0f);
}

}  // namespace anima::constraints
