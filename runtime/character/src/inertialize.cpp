// Inertialization with half-life springs (inertialize.h).
#include "anima/character/inertialize.h"

#include <algorithm>
#include <cmath>

namespace anima {

float half_life_to_y(float half_life) { return 2.0f * 0.69314718056f / std::max(half_life, 1e-5f); }

void spring_decay(float& x, float& v, float half_life, float dt) {
  if (half_life <= 0.0f) {
    x = 0.0f;
    v = 0.0f;
    return;
  }
  const float y = half_life_to_y(half_life);
  const float j1 = v + x * y;
  const float e = std::exp(-y * dt);
  x = e * (x + j1 * dt);
  v = e * (v - j1 * y * dt);
}

void spring_decay(glm::vec3& x, glm::vec3& v, float half_life, float dt) {
  if (half_life <= 0.0f) {
    x = glm::vec3(0.0f);
    v = glm::vec3(0.0f);
    return;
  }
  const float y = half_life_to_y(half_life);
  const glm::vec3 j1 = v + x * y;
  const float e = std::exp(-y * dt);
  x = e * (x + j1 * dt);
  v = e * (v - j1 * (y * dt));
}

glm::vec3 quat_to_scaled_angle_axis(const glm::quat& q_in) {
  glm::quat q = q_in.w < 0.0f ? -q_in : q_in;
  const glm::vec3 v(q.x, q.y, q.z);
  const float s = glm::length(v);
  if (s < 1e-8f) return 2.0f * v;  // small angle: 2 * sin(a/2) * axis ~ a * axis
  const float angle = 2.0f * std::atan2(s, q.w);
  return v * (angle / s);
}

glm::quat quat_from_scaled_angle_axis(const glm::vec3& v) {
  const float angle = glm::length(v);
  if (angle < 1e-8f) return glm::normalize(glm::quat(1.0f, 0.5f * v.x, 0.5f * v.y, 0.5f * v.z));
  const float h = 0.5f * angle;
  const glm::vec3 axis = v * (std::sin(h) / angle);
  return glm::quat(std::cos(h), axis.x, axis.y, axis.z);
}

namespace {
// Rotation taking b to a (a * b⁻¹) as a scaled angle-axis, the shortest way round.
glm::vec3 rotation_difference(const glm::quat& a, const glm::quat& b) {
  return quat_to_scaled_angle_axis(a * glm::conjugate(b));
}
}  // namespace

void Inertializer::resize(int joint_count) {
  const size_t n = static_cast<size_t>(std::max(joint_count, 0));
  offset_t_.assign(n, glm::vec3(0.0f));
  offset_v_.assign(n, glm::vec3(0.0f));
  offset_r_.assign(n, glm::vec3(0.0f));
  offset_w_.assign(n, glm::vec3(0.0f));
  last_.assign(n, Transform{});
  previous_.assign(n, Transform{});
  reset();
}

void Inertializer::reset() {
  std::fill(offset_t_.begin(), offset_t_.end(), glm::vec3(0.0f));
  std::fill(offset_v_.begin(), offset_v_.end(), glm::vec3(0.0f));
  std::fill(offset_r_.begin(), offset_r_.end(), glm::vec3(0.0f));
  std::fill(offset_w_.begin(), offset_w_.end(), glm::vec3(0.0f));
  outputs_ = 0;
  last_dt_ = 0.0f;
}

void Inertializer::transition(std::span<const Transform> target,
                              std::span<const Transform> target_previous, float target_dt) {
  const size_t n = offset_t_.size();
  if (outputs_ == 0 || target.size() != n || target_previous.size() != n) return;
  const bool source_moving = outputs_ >= 2 && last_dt_ > 0.0f;
  const bool target_moving = target_dt > 0.0f;
  const float inv_source = source_moving ? 1.0f / last_dt_ : 0.0f;
  const float inv_target = target_moving ? 1.0f / target_dt : 0.0f;
  for (size_t j = 0; j < n; ++j) {
    const Transform& s = last_[j];
    const Transform& t = target[j];
    offset_t_[j] = s.translation - t.translation;
    offset_r_[j] = rotation_difference(s.rotation, t.rotation);
    glm::vec3 vt(0.0f), wt(0.0f), vs(0.0f), ws(0.0f);
    if (target_moving) {
      vt = (t.translation - target_previous[j].translation) * inv_target;
      wt = rotation_difference(t.rotation, target_previous[j].rotation) * inv_target;
    }
    if (source_moving) {
      vs = (s.translation - previous_[j].translation) * inv_source;
      ws = rotation_difference(s.rotation, previous_[j].rotation) * inv_source;
    } else {
      vs = vt;
      ws = wt;
    }
    offset_v_[j] = vs - vt;
    offset_w_[j] = ws - wt;
  }
}

void Inertializer::apply(float dt, std::span<Transform> pose) {
  const size_t n = offset_t_.size();
  if (pose.size() != n) return;
  for (size_t j = 0; j < n; ++j) {
    spring_decay(offset_t_[j], offset_v_[j], half_life, dt);
    spring_decay(offset_r_[j], offset_w_[j], half_life, dt);
    Transform& p = pose[j];
    p.translation += offset_t_[j];
    if (offset_r_[j] != glm::vec3(0.0f)) {
      p.rotation = glm::normalize(quat_from_scaled_angle_axis(offset_r_[j]) * p.rotation);
    }
  }
  if (outputs_ > 0) std::copy(last_.begin(), last_.end(), previous_.begin());
  std::copy(pose.begin(), pose.end(), last_.begin());
  outputs_ = std::min(outputs_ + 1, 2);
  last_dt_ = dt;
}

float Inertializer::max_translation_offset() const {
  float m = 0.0f;
  for (const glm::vec3& o : offset_t_) m = std::max(m, glm::length(o));
  return m;
}

float Inertializer::max_rotation_offset() const {
  float m = 0.0f;
  for (const glm::vec3& o : offset_r_) m = std::max(m, glm::length(o));
  return m;
}

}  // namespace anima
