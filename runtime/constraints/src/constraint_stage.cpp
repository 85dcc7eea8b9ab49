// ConstraintStage: conditional mean, foot cleanup and pose solve as one PoseConstraint.
#include "anima/constraints/constraint_stage.h"

#include <algorithm>
#include <cmath>

namespace anima::constraints {

Result<ConstraintStage> ConstraintStage::create(const Skeleton& skeleton, const StageOptions& options) {
  auto solver = PoseSolver::create(skeleton, options.solver);
  if (!solver) return make_error(solver.error().message);
  ConstraintStage s;
  s.skeleton_ = &skeleton;
  s.solver_.emplace(std::move(solver).value());
  const auto w = s.solver_->joint_weights();
  s.default_weights_.assign(w.begin(), w.end());
  s.default_root_weight_ = s.solver_->root_translation_weight();
  if (auto legs = FootCleanup::find_legs(skeleton)) {
    auto cleanup = FootCleanup::create(skeleton, *legs, options.cleanup);
    if (!cleanup) return make_error(cleanup.error().message);
    s.cleanup_.emplace(std::move(cleanup).value());
    for (const FootLeg& l : *legs) {
      for (int j : {l.hip, l.knee, l.ankle, l.toe}) {
        if (j >= 0) s.leg_joints_.push_back(j);
      }
    }
  }
  s.legs_before_.resize(s.leg_joints_.size());
  s.displayed_.resize(size_t(skeleton.joint_count()));
  return s;
}

Result<void> ConstraintStage::set_controller(const control::LatentController* controller) {
  if (controller) {
    const latent::LatentModel& model = controller->policy().model();
    auto prior = LatentPrior::create(model, *skeleton_);
    if (!prior) return make_error("constraint stage: " + prior.error().message);
    prior_.emplace(std::move(prior).value());
    at_x_ = latent::PosePointTerms(model);
    at_prev_ = latent::PosePointTerms(model);
  } else {
    prior_.reset();
  }
  controller_ = controller;
  steps_ = -1;
  return {};
}

void ConstraintStage::reset() {
  if (cleanup_) cleanup_->reset();
  solver_->reset();
  if (prior_) prior_->forget();
  steps_ = -1;
  gain_ = variance_ = 0.0;
}

void ConstraintStage::follow_controller(float dt) {
  const control::ControllerStatus& st = controller_->controller_status();
  const control::Policy& policy = controller_->policy();
  const size_t q = size_t(policy.latent_dim());
  const latent::LatentModel& model = policy.model();
  const std::span<const float> x(st.x, q), x_prev(st.x_prev, q);
  // The terms of the new step's x_prev are the last step's x when the controller moved one step.
  const auto segment = [&](bool reuse) {
    if (reuse && at_x_.valid && std::equal(x_prev.begin(), x_prev.end(), at_x_.x.begin())) {
      std::swap(at_prev_, at_x_);
    } else {
      at_prev_.set(model, x_prev);
    }
    at_x_.set(model, x);
    const latent::PoseCovariance c = latent::latent_pose_covariance(model, at_x_, at_prev_);
    // The gain is clamped to [0, 1]: a deviation decays, it never grows or flips.
    return Segment{c.ok ? std::clamp(c.gain, 0.0, 1.0) : 0.0, c.ok ? c.variance : 0.0};
  };
  const double lowest = std::clamp(double(min_gain), 0.0, 1.0);
  const auto gain = [&](const Segment& seg, float steps) {
    return std::pow(std::max(seg.gain, lowest), double(steps));
  };
  const float total = dt * policy.params().step_rate;  // latent steps this frame covers
  const int taken = st.steps - steps_;
  if (steps_ < 0 || taken < 0) {
    // First frame, or the controller was reset: nothing to carry.
    current_ = before_ = segment(false);
    phase_ = 0.0f;
    prior_->forget();
    gain_ = 0.0;
    variance_ = current_.variance;
    steps_ = st.steps;
    return;
  }
  if (taken == 0) {
    phase_ = std::min(phase_ + total, 1.0f);
    gain_ = gain(current_, total);
    variance_ = current_.variance;
    return;
  }
  // `taken` steps: the shown pose left the old segment and is `after` into the new one.
  // One step: the segment before is the old one. Several: x_{t-2} is unknown, the new one stands in.
  before_ = current_;
  current_ = segment(taken == 1);
  if (taken > 1) before_ = current_;
  const float after = std::clamp(phase_ + total - float(taken), 0.0f, std::min(total, 1.0f));
  phase_ = after;
  steps_ = st.steps;
  gain_ = gain(current_, after) * gain(before_, total - after);
  // At a step boundary (after = 0) the shown pose is g_y(x_prev): the conditional of the
  // segment that ends there.
  variance_ = after > 1e-4f ? current_.variance : before_.variance;
}

FrameStatus ConstraintStage::apply(float dt, const Task& task, const RootState& root,
                                   std::span<Transform> local_pose) {
  if (static_cast<int>(local_pose.size()) != skeleton_->joint_count()) {
    return {FrameError::kSpanSize, "constraints", "the pose does not hold one transform per joint"};
  }
  dt = std::isfinite(dt) ? std::clamp(dt, 0.0f, kMaxFrameStep) : 0.0f;
  const bool conditional_mean = controller_ && conditional;
  if (conditional_mean) {
    follow_controller(dt);
    (void)prior_->carry(gain_, variance_, local_pose, *solver_);
    weights_default_ = false;
  } else {
    if (!weights_default_) {
      std::copy(default_weights_.begin(), default_weights_.end(), solver_->joint_weights().begin());
      solver_->root_translation_weight() = default_root_weight_;
      weights_default_ = true;
    }
    if (prior_) prior_->forget();
    steps_ = -1;
    gain_ = variance_ = 0.0;
  }
  const bool uncarried_legs = conditional_mean && cleanup_ && cleanup_on && !carry_cleanup;
  if (uncarried_legs) {
    for (size_t i = 0; i < leg_joints_.size(); ++i) legs_before_[i] = local_pose[size_t(leg_joints_[i])];
  }
  if (cleanup_ && cleanup_on) {
    if (FrameStatus s = cleanup_->apply(dt, task, root, local_pose); !s) return s;
  } else if (cleanup_) {
    cleanup_->reset();  // switched back on later, it starts without stale locks
  }
  if (count_ > 0) (void)solver_->solve(root, local_pose, std::span(slots_.data(), size_t(count_)));
  if (uncarried_legs) {
    std::copy(local_pose.begin(), local_pose.end(), displayed_.begin());
    for (size_t i = 0; i < leg_joints_.size(); ++i) displayed_[size_t(leg_joints_[i])] = legs_before_[i];
    prior_->displayed(displayed_);
  } else if (conditional_mean) {
    prior_->displayed(local_pose);
  }
  return {};
}

}  // namespace anima::constraints
