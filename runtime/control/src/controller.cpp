// LatentController: the per-frame latent-space policy as a MotionMethod (controller.h).
#include "anima/control/controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "anima/latent/pose_vector.h"

namespace anima::control {

LatentController::LatentController(const Skeleton& skeleton, const Policy& policy,
                                   const ControllerParams& params)
    : skeleton_(&skeleton), policy_(&policy), params_(params), ws_(policy) {
  const int dim = policy.model().pose_dim();
  y_prev_.assign(size_t(dim), 0.0f);
  y_cur_.assign(size_t(dim), 0.0f);
  y_mix_.assign(size_t(dim), 0.0f);
  params_.start_sample = std::clamp(params_.start_sample, 0, policy.sample_count() - 1);
  reset();
}

bool LatentController::set_state(std::span<const float> x, std::span<const float> x_prev) {
  const int q = policy_->latent_dim();
  if (int(x.size()) != q || int(x_prev.size()) != q) return false;
  for (int c = 0; c < q; ++c) {
    if (!std::isfinite(x[size_t(c)]) || !std::isfinite(x_prev[size_t(c)])) return false;
  }
  std::copy(x.begin(), x.end(), status_.x);
  std::copy(x_prev.begin(), x_prev.end(), status_.x_prev);
  float xd[latent::kMaxLatentDim];
  for (int c = 0; c < q; ++c) xd[c] = x[size_t(c)] - x_prev[size_t(c)];
  exact_root_velocity(*policy_, x, std::span<const float>(xd, size_t(q)), step_root_);
  exact_pose_mean(*policy_, x, ws_, y_cur_);
  y_prev_ = y_cur_;  // same size: no allocation
  std::copy(step_root_, step_root_ + 3, status_.root);
  phase_ = 0.0f;
  return true;
}

void LatentController::reset() {
  const int q = policy_->latent_dim();
  const float* s = policy_->sample(params_.start_sample).data();
  float xp[latent::kMaxLatentDim];
  for (int c = 0; c < q; ++c) xp[c] = s[c] - s[q + c];
  status_ = {};
  set_state(std::span<const float>(s, size_t(q)), std::span<const float>(xp, size_t(q)));
}

bool LatentController::step(std::span<const float> theta) {
  const int q = policy_->latent_dim();
  const std::span<const float> x(status_.x, size_t(q)), xp(status_.x_prev, size_t(q));
  if (!build_actions(*policy_, x, xp, params_.predictor, ws_, actions_)) return false;
  const Choice choice = choose_action(*policy_, x, actions_, theta, params_.predictor, ws_);
  const Candidate& c = actions_.actions[choice.action];
  float xd[latent::kMaxLatentDim];
  for (int i = 0; i < q; ++i) xd[i] = c.x[i] - status_.x[i];
  const std::span<const float> next(c.x, size_t(q));
  // The chosen action's root motion and pose are exact whatever ranked the candidates.
  exact_root_velocity(*policy_, next, std::span<const float>(xd, size_t(q)), step_root_);
  std::copy(y_cur_.begin(), y_cur_.end(), y_prev_.begin());
  exact_pose_mean(*policy_, next, ws_, y_cur_);
  std::copy(status_.x, status_.x + q, status_.x_prev);
  std::copy(c.x, c.x + q, status_.x);
  std::copy(step_root_, step_root_ + 3, status_.root);
  for (size_t i = 0; i < theta.size() && i < size_t(kMaxTaskDims); ++i) status_.theta[i] = theta[i];
  status_.choice = choice;
  status_.action_count = actions_.count;
  status_.pose_variance = choice.pose_variance;
  status_.exact_evaluations = params_.predictor != Predictor::kExact ? ws_.exact_evaluations_ : 0;
  status_.pose_fallbacks = params_.predictor == Predictor::kLocal && policy_->pose_expansion_active() ? ws_.pose_fallbacks_ : 0;
  ++status_.steps;
  return true;
}

void LatentController::show(std::span<Transform> local_pose, float fraction) {
  for (size_t i = 0; i < y_mix_.size(); ++i) {
    y_mix_[i] = y_prev_[i] + fraction * (y_cur_[i] - y_prev_[i]);
  }
  latent::vector_to_pose(y_mix_, skeleton_->rest_pose(), local_pose);
}

bool LatentController::advance(float dt, const Task& task, const RootState& root,
                               std::span<Transform> local_pose, RootDelta& delta) {
  const float rate = policy_->params().step_rate;
  const HeadingTask* heading = task.get<HeadingTask>();
  const StrikeTask* strike = task.get<StrikeTask>();
  const PolicyDesc& desc = policy_->desc();
  float remaining = dt * rate;  // in steps
  glm::vec2 moved(0.0f);
  float turned = 0.0f;
  while (remaining > 0.0f) {
    const float take = std::min(remaining, 1.0f - phase_);
    const float c = std::cos(turned), s = std::sin(turned);
    const glm::vec2 v(step_root_[0], step_root_[1]);
    moved += glm::vec2(c * v.x + s * v.y, -s * v.x + c * v.y) * (take / rate);
    turned += step_root_[2] * take / rate;
    phase_ += take;
    remaining -= take;
    if (phase_ >= 1.0f - 1e-6f) {
      float theta[kMaxTaskDims] = {0.0f, 0.0f};
      if (desc.task == TaskKind::kStrike) {
        // The target in the root's heading frame now (polar) while a punch or kick is asked for
        // at a target (the policy is the strike kind); otherwise the grid's far edge ahead.
        theta[0] = desc.grid_max[0];
        if (strike && strike->has_target &&
            (strike->action == Action::kPunch || strike->action == Action::kKick)) {
          const float c = std::cos(root.yaw), s = std::sin(root.yaw);
          const glm::vec2 at = root.position + glm::vec2(c * moved.x + s * moved.y, -s * moved.x + c * moved.y);
          strike_theta({strike->target.x, strike->target.z}, at, root.yaw + turned, theta);
        }
      } else if (heading) {
        theta[0] = std::remainder(heading->heading - (root.yaw + turned),
                                  2.0f * std::numbers::pi_v<float>);
      }
      if (!step(std::span<const float>(theta, size_t(policy_->desc().task_dims)))) return false;
      phase_ = 0.0f;
    }
  }
  show(local_pose, phase_);
  delta.translation = moved;
  delta.yaw = turned;
  return true;
}

MethodStatus LatentController::status() const {
  MethodStatus s;
  s.state = "latent";
  return s;
}

Result<std::unique_ptr<LatentController>> make_latent_controller(const Skeleton& skeleton,
                                                                  const Policy& policy,
                                                                  const ControllerParams& params) {
  if (skeleton.joint_count() != policy.model().joint_count()) {
    return make_error("latent controller: the skeleton has " + std::to_string(skeleton.joint_count()) +
                      " joints, the policy's latent model " +
                      std::to_string(policy.model().joint_count()));
  }
  return std::make_unique<LatentController>(skeleton, policy, params);
}

}  // namespace anima::control
