#include "anima/latent/pose_vector.h"

#include <cassert>
#include <cmath>

namespace anima::latent {

namespace {

glm::quat remove_yaw(const glm::quat& q) { return quat_from_yaw(-quat_heading(q)) * q; }

void put_quat(std::span<float> y, int at, const glm::quat& q) {
  y[at] = q.x;
  y[at + 1] = q.y;
  y[at + 2] = q.z;
  y[at + 3] = q.w;
}

glm::quat get_quat(std::span<const float> y, int at) {
  glm::quat q(y[at + 3], y[at], y[at + 1], y[at + 2]);
  const float len = glm::length(q);
  if (!(len > 1e-8f) || !std::isfinite(len)) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  return q / len;
}

// Local angular velocity of the rotation from a to b over dt: 2 log(a⁻¹ b) / dt.
glm::vec3 angular_velocity(const glm::quat& a, const glm::quat& b, float dt) {
  glm::quat d = glm::conjugate(a) * b;
  if (d.w < 0.0f) d = -d;
  const glm::vec3 v(d.x, d.y, d.z);
  const float s = glm::length(v);
  if (s < 1e-7f) return 2.0f * v / dt;
  const float angle = 2.0f * std::atan2(s, d.w);
  return v * (angle / (s * dt));
}

}  // namespace

void pose_to_vector(std::span<const Transform> local, std::span<const float> reference,
                    std::span<float> y) {
  const int joints = static_cast<int>(local.size());
  assert(static_cast<int>(y.size()) == pose_vector_size(joints));
  assert(reference.empty() || reference.size() == y.size());
  if (joints == 0) return;
  y[0] = local[0].translation.y;
  for (int j = 0; j < joints; ++j) {
    glm::quat q = j == 0 ? remove_yaw(local[0].rotation) : local[static_cast<size_t>(j)].rotation;
    const int at = 1 + 4 * j;
    if (!reference.empty()) {
      const float dot = q.x * reference[at] + q.y * reference[at + 1] + q.z * reference[at + 2] +
                        q.w * reference[at + 3];
      if (dot < 0.0f) q = -q;
    }
    put_quat(y, at, q);
  }
  for (int j = 1; j < joints; ++j) {
    const int at = pose_translation_offset(joints, j);
    const glm::vec3& t = local[static_cast<size_t>(j)].translation;
    y[at] = t.x;
    y[at + 1] = t.y;
    y[at + 2] = t.z;
  }
}

void vector_to_pose(std::span<const float> y, std::span<const Transform> rest,
                    std::span<Transform> local) {
  const int joints = static_cast<int>(local.size());
  assert(rest.size() == local.size());
  assert(static_cast<int>(y.size()) == pose_vector_size(joints));
  for (int j = 0; j < joints; ++j) {
    Transform t = rest[static_cast<size_t>(j)];
    t.rotation = get_quat(y, 1 + 4 * j);
    if (j == 0) {
      t.translation = glm::vec3(0.0f, y[0], 0.0f);
    } else {
      const int at = pose_translation_offset(joints, j);
      t.translation = glm::vec3(y[at], y[at + 1], y[at + 2]);
    }
    local[static_cast<size_t>(j)] = t;
  }
}

void velocity_between(std::span<const Transform> a, std::span<const Transform> b,
                      glm::vec2 root_translation, float root_yaw, float dt,
                      std::span<float> ydot) {
  const int joints = static_cast<int>(a.size());
  assert(b.size() == a.size());
  assert(static_cast<int>(ydot.size()) == velocity_vector_size(joints));
  assert(dt > 0.0f);
  ydot[kVelocityLocalX] = root_translation.x / dt;
  ydot[kVelocityLocalZ] = root_translation.y / dt;
  ydot[kVelocityYawRate] = root_yaw / dt;
  if (joints == 0) {
    ydot[kVelocityHeight] = 0.0f;
    return;
  }
  ydot[kVelocityHeight] = (b[0].translation.y - a[0].translation.y) / dt;
  for (int j = 0; j < joints; ++j) {
    const size_t u = static_cast<size_t>(j);
    const glm::quat qa = j == 0 ? remove_yaw(a[0].rotation) : a[u].rotation;
    const glm::quat qb = j == 0 ? remove_yaw(b[0].rotation) : b[u].rotation;
    const glm::vec3 w = angular_velocity(qa, qb, dt);
    const int at = kVelocityAngular + 3 * j;
    ydot[at] = w.x;
    ydot[at + 1] = w.y;
    ydot[at + 2] = w.z;
  }
  for (int j = 1; j < joints; ++j) {
    const size_t u = static_cast<size_t>(j);
    const glm::vec3 v = (b[u].translation - a[u].translation) / dt;
    const int at = velocity_translation_offset(joints, j);
    ydot[at] = v.x;
    ydot[at + 1] = v.y;
    ydot[at + 2] = v.z;
  }
}

}  // namespace anima::latent
