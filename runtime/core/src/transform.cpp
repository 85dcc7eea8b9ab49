#include "anima/core/transform.h"

#include <algorithm>
#include <cmath>

namespace anima {

Transform transform_mul(const Transform& parent, const Transform& child) {
  Transform out;
  out.translation = parent.translation + parent.rotation * (parent.scale * child.translation);
  out.rotation = glm::normalize(parent.rotation * child.rotation);
  out.scale = parent.scale * child.scale;
  return out;
}

Transform transform_inverse(const Transform& t) {
  Transform out;
  out.rotation = glm::conjugate(t.rotation);
  out.scale = 1.0f / t.scale;
  out.translation = -(out.scale * (out.rotation * t.translation));
  return out;
}

glm::vec3 transform_point(const Transform& t, const glm::vec3& p) {
  return t.translation + t.rotation * (t.scale * p);
}

glm::mat4 transform_to_mat4(const Transform& t) {
  glm::mat4 m = glm::mat4_cast(t.rotation);
  m[0] *= t.scale.x;
  m[1] *= t.scale.y;
  m[2] *= t.scale.z;
  m[3] = glm::vec4(t.translation, 1.0f);
  return m;
}

glm::quat quat_align(const glm::quat& q, const glm::quat& reference) {
  return glm::dot(q, reference) < 0.0f ? -q : q;
}

glm::quat quat_nlerp(const glm::quat& a, const glm::quat& b, float t) {
  const glm::quat bb = quat_align(b, a);
  const glm::quat r = a * (1.0f - t) + bb * t;
  return glm::normalize(r);
}

glm::quat quat_slerp(const glm::quat& a, const glm::quat& b, float t) {
  const glm::quat bb = quat_align(b, a);
  // Angle between the unit 4-vectors; atan2 of the chord lengths stays accurate near 0, where
  // acos(dot) loses half the float digits.
  const float theta = 2.0f * std::atan2(glm::length(a - bb), glm::length(a + bb));
  if (theta < 1e-6f) return quat_nlerp(a, bb, t);
  const float s = std::sin(theta);
  const float wa = std::sin((1.0f - t) * theta) / s;
  const float wb = std::sin(t * theta) / s;
  return glm::normalize(a * wa + bb * wb);
}

float quat_angle_between(const glm::quat& a, const glm::quat& b) {
  // The relative rotation conj(a) * b has angle 2 * atan2(|xyz|, |w|). Unlike 2 * acos(|dot|),
  // this resolves angles down to float precision instead of about 1e-3 rad.
  const glm::quat r = glm::conjugate(glm::normalize(a)) * glm::normalize(b);
  return 2.0f * std::atan2(glm::length(glm::vec3(r.x, r.y, r.z)), std::fabs(r.w));
}

float quat_heading(const glm::quat& q) {
  const glm::vec3 f = q * glm::vec3(0.0f, 0.0f, 1.0f);
  if (f.x * f.x + f.z * f.z < 1e-12f) return 0.0f;
  return std::atan2(f.x, f.z);
}

glm::quat quat_from_yaw(float yaw) {
  return glm::quat(std::cos(0.5f * yaw), 0.0f, std::sin(0.5f * yaw), 0.0f);
}

}  // namespace anima
