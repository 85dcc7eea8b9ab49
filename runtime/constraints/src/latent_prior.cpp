#include "anima/constraints/latent_prior.h"

#include <algorithm>
#include <cmath>

#include "anima/latent/pose_vector.h"

namespace anima::constraints {

Result<LatentPrior> LatentPrior::create(const latent::LatentModel& model, const Skeleton& skeleton) {
  const int n = skeleton.joint_count();
  if (model.joint_count() != n || model.pose_dim() != latent::pose_vector_size(n)) {
    return make_error("latent prior: the model is for " + std::to_string(model.joint_count()) +
                      " joints, the skeleton has " + std::to_string(n));
  }
  LatentPrior p;
  p.model_ = &model;
  p.skeleton_ = &skeleton;
  p.ws_ = latent::LatentWorkspace(model);
  p.reference_.assign(model.desc().pose_mean.begin(), model.desc().pose_mean.end());
  p.y_prev_.resize(size_t(model.pose_dim()));
  p.y_.resize(size_t(model.pose_dim()));
  p.stream_prev_.resize(size_t(model.pose_dim()));
  p.shown_prev_.resize(size_t(model.pose_dim()));
  p.w2_.assign(size_t(n), 0.0f);
  const auto scale = model.pose_variance_scale();  // 1/W² per channel, 0 for constant ones
  for (int j = 0; j < n; ++j) {
    double sum = 0.0;
    int count = 0;
    for (int c = 1 + 4 * j; c < 5 + 4 * j; ++c) {
      if (scale[size_t(c)] > 0.0) sum += 1.0 / scale[size_t(c)], ++count;
    }
    p.w2_[size_t(j)] = count > 0 ? static_cast<float>(sum / count) : 0.0f;
  }
  p.root_w2_ = scale[0] > 0.0 ? static_cast<float>(1.0 / scale[0]) : 0.0f;
  return p;
}

double LatentPrior::conditional(std::span<const float> x_t, std::span<const float> x_prev,
                                std::span<const Transform> previous, std::span<Transform> pose,
                                PoseSolver& solver) {
  const int n = skeleton_->joint_count();
  if (static_cast<int>(previous.size()) != n || static_cast<int>(pose.size()) != n ||
      static_cast<int>(x_t.size()) != model_->latent_dim() ||
      static_cast<int>(x_prev.size()) != model_->latent_dim()) {
    return -1.0;
  }
  latent::pose_to_vector(previous, reference_, y_prev_);
  const double sigma = latent::latent_pose_conditional(*model_, x_t, x_prev, y_prev_, ws_, y_);
  if (!(sigma > 0.0)) return sigma;
  write_pose(pose);
  set_weights(sigma, solver);
  return sigma;
}

void LatentPrior::write_pose(std::span<Transform> pose) const {
  const Transform root = pose[0];
  latent::vector_to_pose(y_, skeleton_->rest_pose(), pose);
  // The root's horizontal place and yaw are not in the pose vector: keep the input's.
  pose[0].translation.x = root.translation.x;
  pose[0].translation.z = root.translation.z;
  pose[0].rotation = glm::normalize(quat_from_yaw(quat_heading(root.rotation)) * pose[0].rotation);
}

void LatentPrior::set_weights(double variance, PoseSolver& solver) const {
  const int n = skeleton_->joint_count();
  auto weights = solver.joint_weights();
  const float inv = static_cast<float>(1.0 / std::max(variance, 1e-12));
  for (int j = 0; j < n; ++j) {
    weights[size_t(j)] = w2_[size_t(j)] > 0.0f ? 0.25f * w2_[size_t(j)] * inv : kConstantWeight;
  }
  solver.root_translation_weight() = root_w2_ > 0.0f ? root_w2_ * inv : kConstantWeight;
}

bool LatentPrior::carry(double gain, double variance, std::span<Transform> pose, PoseSolver& solver) {
  const int n = skeleton_->joint_count();
  if (static_cast<int>(pose.size()) != n || !std::isfinite(gain) || !(variance >= 0.0)) return false;
  latent::pose_to_vector(pose, reference_, y_prev_);  // this frame's stream pose
  const glm::vec3 stream_root = pose[0].translation;
  const float stream_yaw = quat_heading(pose[0].rotation);
  if (carrying_) {
    const float g = static_cast<float>(gain);
    for (size_t c = 0; c < y_.size(); ++c) y_[c] = y_prev_[c] + g * (shown_prev_[c] - stream_prev_[c]);
    write_pose(pose);
    // The root's horizontal place and yaw are not in the pose vector: their deviation decays by
    // the same gain (uncarried, a constraint that moved the root would snap back on release).
    pose[0].translation.x += g * shown_root_shift_.x;
    pose[0].translation.z += g * shown_root_shift_.y;
    pose[0].rotation = glm::normalize(quat_from_yaw(g * shown_yaw_shift_) * pose[0].rotation);
  }
  std::copy(y_prev_.begin(), y_prev_.end(), stream_prev_.begin());
  stream_root_ = glm::vec2(stream_root.x, stream_root.z);
  stream_yaw_ = stream_yaw;
  set_weights(variance, solver);
  return true;
}

void LatentPrior::displayed(std::span<const Transform> pose) {
  if (static_cast<int>(pose.size()) != skeleton_->joint_count()) return;
  latent::pose_to_vector(pose, reference_, shown_prev_);
  shown_root_shift_ = glm::vec2(pose[0].translation.x, pose[0].translation.z) - stream_root_;
  shown_yaw_shift_ = std::remainder(quat_heading(pose[0].rotation) - stream_yaw_, 6.28318531f);
  carrying_ = true;
}

}  // namespace anima::constraints
