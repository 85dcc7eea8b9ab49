// Example frames, features, the heading reward and grid (anima/baselines/examples.h).
#include "anima/baselines/examples.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "anima/character/frame.h"
#include "anima/core/pose.h"

namespace anima::baselines {
namespace {
constexpr float kPi = std::numbers::pi_v<float>;
}

float HeadingGrid::at(int i) const { return -kPi + 2.0f * kPi * float(i) / float(cells); }

void HeadingGrid::weights(float theta, int cell[2], float weight[2]) const {
  const float t = std::isfinite(theta) ? theta : 0.0f;
  const float u = (t + kPi) / (2.0f * kPi) * float(cells);
  const float fl = std::floor(u);
  int i = int(std::fmod(double(fl), double(cells)));
  if (i < 0) i += cells;
  cell[0] = i;
  cell[1] = (i + 1) % cells;
  weight[1] = u - fl;
  weight[0] = 1.0f - weight[1];
}

float HeadingGrid::interpolate(const float* row, float theta) const {
  int c[2];
  float w[2];
  weights(theta, c, w);
  return w[0] * row[c[0]] + w[1] * row[c[1]];
}

float heading_error(glm::vec2 d, float theta) {
  return d.x * d.x + d.y * d.y > 1e-12f ? std::fabs(wrap_angle(std::atan2(d.x, d.y) - theta)) : kPi;
}

float heading_reward(const RootDelta& step, float theta, float kappa) {
  return std::exp(-kappa * heading_error(step.translation, theta));
}

float heading_after(const RootDelta& step, float theta) { return wrap_angle(theta - step.yaw); }

void append_step(RootDelta& total, const RootDelta& step) {
  const float c = std::cos(total.yaw), s = std::sin(total.yaw);
  const glm::vec2 v = step.translation;
  total.translation += glm::vec2(c * v.x + s * v.y, -s * v.x + c * v.y);
  total.yaw += step.yaw;
}

Result<ExampleSet> ExampleSet::create(const CharacterModel& model, const ExampleParams& params) {
  if (!(params.velocity_weight >= 0.0f) || !(params.root_weight >= 0.0f) ||
      !std::isfinite(params.velocity_weight) || !std::isfinite(params.root_weight)) {
    return make_error("baselines: feature weights must be finite and >= 0");
  }
  ExampleSet s;
  s.model_ = &model;
  const auto clips = model.clips();
  float rate = 0.0f;
  std::vector<int> first(clips.size(), -1);
  for (size_t c = 0; c < clips.size(); ++c) {
    const Clip& clip = clips[c];
    const int n = clip.frame_count();
    if (!clip.has_root_motion() || n < (clip.looping() ? 2 : 3)) continue;
    if (rate == 0.0f) rate = clip.sample_rate();
    if (std::fabs(clip.sample_rate() - rate) > 1e-3f * rate) {
      return make_error("baselines: clip '" + clip.name() + "' is sampled at " +
                        std::to_string(clip.sample_rate()) + " Hz, the others at " +
                        std::to_string(rate) + " Hz");
    }
    const int begin = clip.looping() ? 0 : 1, end = n - 1;  // frames [begin, end) have both
    first[c] = s.size();
    for (int f = begin; f < end; ++f) {
      s.clip_.push_back(int(c));
      s.frame_.push_back(f);
      const float dt = 1.0f / clip.sample_rate();
      s.step_.push_back(clip_root_delta(clip, float(f) * dt, float(f + 1) * dt));
      const int p = f > 0 ? f - 1 : n - 2;  // looping: frame n-1 repeats frame 0
      s.step_in_.push_back(clip_root_delta(clip, float(p) * dt, float(p + 1) * dt));
    }
    for (int f = begin; f < end; ++f) {
      const int i = first[c] + (f - begin);
      s.next_.push_back(f + 1 < end ? i + 1 : (clip.looping() ? first[c] : -1));
    }
  }
  if (s.size() < 2) {
    return make_error("baselines: the clips of '" + model.name() +
                      "' give fewer than 2 example frames (clips need root motion and 3 frames)");
  }
  s.rate_ = rate;
  const int joints = model.skeleton().joint_count();
  s.dims_ = 6 * joints + 3;
  s.features_.resize(size_t(s.size()) * size_t(s.dims_));
  FeatureWorkspace ws = s.workspace();
  for (int i = 0; i < s.size(); ++i) {
    s.compute_features(s.pose(i), s.previous_pose(i), s.step_in(i), ws,
                       std::span<float>(s.features_.data() + size_t(i) * s.dims_, size_t(s.dims_)));
  }
  // Block scales: weight / RMS deviation of the block's values from their per-dimension means.
  const int begin[4] = {0, 3 * joints, 6 * joints, s.dims_};
  const float weight[3] = {1.0f, params.velocity_weight, params.root_weight};
  for (int b = 0; b < 3; ++b) {
    double sum = 0.0;
    for (int d = begin[b]; d < begin[b + 1]; ++d) {
      double mean = 0.0, sq = 0.0;
      for (int i = 0; i < s.size(); ++i) mean += s.features_[size_t(i) * s.dims_ + d];
      mean /= s.size();
      for (int i = 0; i < s.size(); ++i) {
        const double v = s.features_[size_t(i) * s.dims_ + d] - mean;
        sq += v * v;
      }
      sum += sq / s.size();
    }
    const double rms = std::sqrt(sum / double(begin[b + 1] - begin[b]));
    s.scale_[b] = rms > 1e-9 ? float(weight[b] / rms) : 0.0f;
  }
  for (int i = 0; i < s.size(); ++i) {
    for (int b = 0; b < 3; ++b) {
      for (int d = begin[b]; d < begin[b + 1]; ++d) s.features_[size_t(i) * s.dims_ + d] *= s.scale_[b];
    }
  }
  for (float v : s.features_) {
    if (!std::isfinite(v)) return make_error("baselines: a feature of '" + model.name() + "' is not finite");
  }
  return s;
}

std::span<const Transform> ExampleSet::pose(int i) const {
  return model_->clips()[size_t(clip(i))].frame(frame(i));
}
std::span<const Transform> ExampleSet::previous_pose(int i) const {
  const Clip& c = model_->clips()[size_t(clip(i))];
  return c.frame(frame(i) > 0 ? frame(i) - 1 : c.frame_count() - 2);
}
std::span<const Transform> ExampleSet::next_pose(int i) const {
  return model_->clips()[size_t(clip(i))].frame(frame(i) + 1);
}

FeatureWorkspace ExampleSet::workspace() const {
  const size_t j = size_t(model_->skeleton().joint_count());
  return {std::vector<Transform>(j), std::vector<Transform>(j)};
}

void ExampleSet::compute_features(std::span<const Transform> pose, std::span<const Transform> previous,
                                  const RootDelta& step_in, FeatureWorkspace& ws,
                                  std::span<float> out) const {
  const Skeleton& sk = model_->skeleton();
  const int joints = sk.joint_count();
  fk_transforms(sk, pose, ws.model);
  fk_transforms(sk, previous, ws.model_prev);
  float* o = out.data();
  for (int j = 0; j < joints; ++j) {
    const glm::vec3 p = ws.model[size_t(j)].translation;
    const glm::vec3 v = (p - ws.model_prev[size_t(j)].translation) * rate_;
    for (int k = 0; k < 3; ++k) {
      o[3 * j + k] = p[k] * scale_[0];
      o[3 * joints + 3 * j + k] = v[k] * scale_[1];
    }
  }
  o[6 * joints + 0] = step_in.translation.x * rate_ * scale_[2];
  o[6 * joints + 1] = step_in.translation.y * rate_ * scale_[2];
  o[6 * joints + 2] = step_in.yaw * rate_ * scale_[2];
}

float ExampleSet::distance2(std::span<const float> a, std::span<const float> b) const {
  float s = 0.0f;
  for (int d = 0; d < dims_; ++d) {
    const float e = a[size_t(d)] - b[size_t(d)];
    s += e * e;
  }
  return s;
}

int ExampleSet::nearest(std::span<const float> query, int k, int* index, float* d2) const {
  k = std::min(k, size());
  int count = 0;
  for (int i = 0; i < size(); ++i) {
    const float d = distance2(query, features(i));
    if (count == k && d >= d2[k - 1]) continue;
    int at = count < k ? count++ : k - 1;
    while (at > 0 && d2[at - 1] > d) {
      d2[at] = d2[at - 1];
      index[at] = index[at - 1];
      --at;
    }
    d2[at] = d;
    index[at] = i;
  }
  return count;
}

}  // namespace anima::baselines
