// The motion-field baseline (anima/baselines/motion_field.h).
#include "anima/baselines/motion_field.h"

#include <algorithm>
#include <cmath>

#include "anima/character/frame.h"
#include "anima/character/inertialize.h"

namespace anima::baselines {
namespace {
// Inverse-square weights need a floor: an example state's nearest example is itself (d² = 0).
constexpr float kDistanceFloor = 1e-4f;

}  // namespace

Result<MotionField> MotionField::create(const ExampleSet& examples, const FieldParams& p) {
  if (p.neighbours < 1 || p.neighbours > kMaxFieldNeighbours) {
    return make_error("motion field: neighbours must be in [1, " + std::to_string(kMaxFieldNeighbours) + "]");
  }
  if (!(p.pull >= 0.0f && p.pull <= 1.0f) || !(p.discount > 0.0f && p.discount < 1.0f) ||
      !(p.kappa > 0.0f) || !std::isfinite(p.kappa) || p.grid < 2 || p.grid > 4096) {
    return make_error("motion field: pull in [0, 1], discount in (0, 1), kappa > 0, grid in [2, 4096]");
  }
  if (examples.size() < 2) return make_error("motion field: fewer than 2 examples");
  MotionField f;
  f.examples_ = &examples;
  f.params_ = p;
  return f;
}

FieldState MotionField::make_state() const {
  const size_t j = size_t(examples_->skeleton().joint_count());
  return {std::vector<Transform>(j), std::vector<Transform>(j), {},
          std::vector<float>(size_t(examples_->dims()))};
}

void MotionField::example_state(int i, FieldState& s) const {
  const auto p = examples_->pose(i), q = examples_->previous_pose(i);
  std::copy(p.begin(), p.end(), s.pose.begin());
  std::copy(q.begin(), q.end(), s.previous.begin());
  s.step_in = examples_->step_in(i);
  const auto f = examples_->features(i);
  std::copy(f.begin(), f.end(), s.features.begin());
}

void MotionField::neighbours(std::span<const float> features, FieldNeighbours& nb) const {
  float d2[kMaxFieldNeighbours];
  nb.count = examples_->nearest(features, params_.neighbours, nb.index, d2);
  float sum = 0.0f;
  for (int j = 0; j < nb.count; ++j) {
    nb.weight[j] = 1.0f / (d2[j] + kDistanceFloor);
    sum += nb.weight[j];
  }
  for (int j = 0; j < nb.count; ++j) nb.weight[j] /= sum;
}

void MotionField::step(const FieldState& s, const FieldNeighbours& nb, int action, FieldState& out,
                       RootDelta& root, FeatureWorkspace& ws) const {
  float a[kMaxFieldNeighbours];
  for (int j = 0; j < nb.count; ++j) {
    a[j] = action >= 1 ? 0.5f * (nb.weight[j] + (j == action - 1 ? 1.0f : 0.0f)) : nb.weight[j];
  }
  const int joints = int(s.pose.size());
  root = {};
  for (int n = 0; n < nb.count; ++n) {
    const RootDelta& d = examples_->step(nb.index[n]);
    root.translation += a[n] * d.translation;
    root.yaw += a[n] * d.yaw;
  }
  const float pull = params_.pull;
  for (int j = 0; j < joints; ++j) {
    glm::vec3 omega(0.0f), dt(0.0f), target_t(0.0f);
    glm::quat target_q(0.0f, 0.0f, 0.0f, 0.0f);
    const glm::quat cur = s.pose[size_t(j)].rotation;
    for (int n = 0; n < nb.count; ++n) {
      const Transform& x0 = examples_->pose(nb.index[n])[size_t(j)];
      const Transform& x1 = examples_->next_pose(nb.index[n])[size_t(j)];
      omega += a[n] * quat_to_scaled_angle_axis(x1.rotation * glm::inverse(x0.rotation));
      dt += a[n] * (x1.translation - x0.translation);
      target_t += a[n] * x1.translation;
      glm::quat q = x1.rotation;
      if (glm::dot(q, cur) < 0.0f) q = -q;
      target_q = target_q + a[n] * q;
    }
    Transform& o = out.pose[size_t(j)];
    o = s.pose[size_t(j)];
    glm::quat moved = glm::normalize(quat_from_scaled_angle_axis(omega) * cur);
    const float len = glm::length(target_q);
    if (pull > 0.0f && len > 1e-6f) {
      target_q = target_q / len;
      if (glm::dot(moved, target_q) < 0.0f) target_q = -target_q;
      moved = glm::normalize(glm::slerp(moved, target_q, pull));
    }
    o.rotation = moved;
    o.translation = glm::mix(s.pose[size_t(j)].translation + dt, target_t, pull);
  }
  std::copy(s.pose.begin(), s.pose.end(), out.previous.begin());
  out.step_in = root;
  examples_->compute_features(out.pose, out.previous, root, ws, out.features);
}

float MotionField::value(const FieldNeighbours& nb, float theta, std::span<const float> values) const {
  const HeadingGrid g = grid();
  float v = 0.0f;
  for (int j = 0; j < nb.count; ++j) {
    v += nb.weight[j] * g.interpolate(values.data() + size_t(nb.index[j]) * size_t(g.cells), theta);
  }
  return v;
}

MotionFieldMethod::MotionFieldMethod(const MotionField& field, std::span<const float> values, int start)
    : field_(&field),
      values_(values),
      start_(start),
      cur_(field.make_state()),
      best_(field.make_state()),
      trial_(field.make_state()),
      ws_(field.examples().workspace()) {
  reset();
}

void MotionFieldMethod::reset() {
  field_->example_state(start_, cur_);
  phase_ = 0.0f;
  action_ = 0;
}

bool MotionFieldMethod::step(float theta, RootDelta& root) {
  field_->neighbours(cur_.features, nb_);
  const FieldParams& p = field_->params();
  float best = -1e30f;
  RootDelta r;
  for (int a = 0; a < field_->action_count(); ++a) {
    if (a > nb_.count) break;
    field_->step(cur_, nb_, a, trial_, r, ws_);
    field_->neighbours(trial_.features, trial_nb_);
    const float score = heading_reward(r, theta, p.kappa) +
                        p.discount * field_->value(trial_nb_, heading_after(r, theta), values_);
    if (score > best) {
      best = score;
      action_ = a;
      root = r;
      std::swap(best_, trial_);
    }
  }
  if (!std::isfinite(best)) return false;
  std::swap(cur_, best_);
  return true;
}

bool MotionFieldMethod::advance(float dt, const Task& task, const RootState& root,
                                std::span<Transform> local_pose, RootDelta& delta) {
  const HeadingTask* heading = task.get<HeadingTask>();
  delta = {};
  phase_ += dt * field_->examples().rate();
  while (phase_ >= 1.0f - 1e-5f) {
    phase_ -= 1.0f;
    const float theta = heading ? wrap_angle(heading->heading - (root.yaw + delta.yaw)) : 0.0f;
    RootDelta r;
    if (!step(theta, r)) return false;
    append_step(delta, r);
  }
  std::copy(cur_.pose.begin(), cur_.pose.end(), local_pose.begin());
  return true;
}

MethodStatus MotionFieldMethod::status() const {
  MethodStatus s;
  s.state = "motion field";
  return s;
}

Result<std::unique_ptr<MotionFieldMethod>> make_motion_field_method(const MotionField& field,
                                                                    std::span<const float> values,
                                                                    int start) {
  const size_t want = size_t(field.examples().size()) * size_t(field.params().grid);
  if (values.size() != want) {
    return make_error("motion field: " + std::to_string(values.size()) + " values, expected " +
                      std::to_string(want) + " (examples x grid)");
  }
  if (start < 0 || start >= field.examples().size()) return make_error("motion field: start example out of range");
  return std::make_unique<MotionFieldMethod>(field, values, start);
}

}  // namespace anima::baselines
