// ControllerSwitcher: latent inversion plus conditional-mean blending between latent controllers
// (switcher.h).
#include "anima/control/switcher.h"

#include <algorithm>
#include <cmath>

#include "anima/latent/pose_vector.h"
#include "anima/latent/predict.h"

namespace anima::control {
namespace {

// x = example frame f's latent point, xp = frame f - 1's.
void example_step(const latent::LatentModelDesc& d, int f, float* x, float* xp) {
  const int q = d.latent_dim;
  for (int c = 0; c < q; ++c) {
    x[c] = float(d.x[size_t(f * q + c)]);
    xp[c] = float(d.x[size_t((f - 1) * q + c)]);
  }
}

}  // namespace

ControllerSwitcher::ControllerSwitcher(const Skeleton& skeleton,
                                       std::span<const Policy* const> policies,
                                       const SwitcherParams& params)
    : skeleton_(&skeleton), params_(params) {
  const size_t dim = size_t(latent::pose_vector_size(skeleton.joint_count()));
  for (const Policy* p : policies) {
    ControllerParams cp = params.controller;
    cp.start_sample = std::clamp(cp.start_sample, 0, p->sample_count() - 1);
    controllers_.push_back(std::make_unique<LatentController>(skeleton, *p, cp));
    workspaces_.emplace_back(p->model());
    const std::vector<double>& mean = p->model().desc().pose_mean;
    references_.emplace_back(mean.begin(), mean.end());
  }
  for (std::vector<float>* v : {&offset_, &y_, &mean_t_, &mean_p_, &probe_, &mu_}) v->assign(dim, 0.0f);
  scratch_.assign(size_t(skeleton.joint_count()), Transform{});
  reset();
}

void ControllerSwitcher::reset() {
  for (auto& c : controllers_) c->reset();
  active_ = 0;
  pending_ = -1;
  info_ = {};
  blending_ = false;
  std::fill(offset_.begin(), offset_.end(), 0.0f);
}

bool ControllerSwitcher::request(int index) {
  if (index < 0 || index >= count()) return false;
  pending_ = index == active_ ? -1 : index;
  return true;
}

bool ControllerSwitcher::activate(int index) {
  if (index < 0 || index >= count()) return false;
  active_ = index;
  pending_ = -1;
  blending_ = false;
  info_.weight = 0.0f;
  return true;
}

bool ControllerSwitcher::activate(int index, const Task& task, const RootState& root) {
  if (!activate(index)) return false;
  const int f = strike_entry(index, task, root);
  if (f < 0) return true;
  const latent::LatentModelDesc& d = controllers_[size_t(index)]->policy().model().desc();
  const int q = d.latent_dim;
  float x[latent::kMaxLatentDim], xp[latent::kMaxLatentDim];
  example_step(d, f, x, xp);
  return controllers_[size_t(index)]->set_state(std::span<const float>(x, size_t(q)),
                                                std::span<const float>(xp, size_t(q)));
}

MethodStatus ControllerSwitcher::status() const {
  MethodStatus s;
  s.state = "latent";
  s.clip = active_;
  s.previous_clip = blending_ ? info_.from : -1;
  s.blend = blending_ ? 1.0f - info_.weight : 1.0f;
  return s;
}

int ControllerSwitcher::strike_entry(int index, const Task& task, const RootState& root) {
  const Policy& policy = controllers_[size_t(index)]->policy();
  const StrikeTask* strike = task.get<StrikeTask>();
  if (!params_.strike_entry || policy.desc().task != TaskKind::kStrike || !strike || !strike->has_target ||
      (strike->action != Action::kPunch && strike->action != Action::kKick)) {
    return -1;
  }
  // θ as the controller's first step will see it: the target in the root frame, polar.
  float theta[kMaxTaskDims];
  strike_theta({strike->target.x, strike->target.z}, root.position, root.yaw, theta);
  const std::span<const float> th(theta, size_t(policy.desc().task_dims));
  const latent::LatentModelDesc& d = policy.model().desc();
  const int q = d.latent_dim;
  int best = -1;
  float best_value = 0.0f;
  for (const latent::LatentClipRange& c : d.clips) {
    for (int f = c.start + 1; f < c.start + c.count; ++f) {  // f - 1 -> f is an example step
      float x[latent::kMaxLatentDim], xd[latent::kMaxLatentDim];
      for (int k = 0; k < q; ++k) {
        x[k] = float(d.x[size_t(f * q + k)]);
        xd[k] = x[k] - float(d.x[size_t((f - 1) * q + k)]);
      }
      // kExact: over every sample; it leaves the workspace alone.
      const float v = estimate_value(policy, std::span<const float>(x, size_t(q)),
                                     std::span<const float>(xd, size_t(q)), th, Predictor::kExact,
                                     value_ws_);
      if (best < 0 || v > best_value) best = f, best_value = v;
    }
  }
  return best;
}

bool ControllerSwitcher::do_switch(float dt, const Task& task, const RootState& root,
                                   std::span<Transform> local_pose, RootDelta& delta) {
  const int to = pending_;
  pending_ = -1;
  // 1. What the old controller shows now (the pose and root motion of this frame).
  if (!controllers_[size_t(active_)]->advance(dt, task, root, local_pose, delta)) return false;
  LatentController& next = *controllers_[size_t(to)];
  const latent::LatentModel& model = next.policy().model();
  latent::LatentWorkspace& ws = workspaces_[size_t(to)];
  const int q = model.latent_dim();
  latent::pose_to_vector(local_pose, references_[size_t(to)], y_);
  // Where the root stands after this frame's motion (the new controller's first step starts here).
  const float cy = std::cos(root.yaw), sy = std::sin(root.yaw);
  const RootState after{root.position + glm::vec2(cy * delta.translation.x + sy * delta.translation.y,
                                                  -sy * delta.translation.x + cy * delta.translation.y),
                        root.yaw + delta.yaw};
  const latent::LatentModelDesc& d = model.desc();
  float x[latent::kMaxLatentDim], xp[latent::kMaxLatentDim];
  const int entry = strike_entry(to, task, after);
  latent::InversionResult inv;
  if (entry >= 0) {
    // 2'. Strike entry: the example frame that serves the target best; y - g_y(x) is blended out.
    inv.ok = true;
    inv.start_frame = entry;
    example_step(d, entry, x, xp);
  } else {
    // 2. Latent inversion; x_prev from the start frame's example step.
    latent::InversionOptions io;
    io.max_iterations = params_.inversion_iterations;
    inv = latent::latent_invert(model, y_, ws, std::span<float>(x, size_t(q)), io);
    if (!inv.ok || inv.start_frame < 0) return false;
    int f = inv.start_frame, g = f - 1;  // the step g -> f of the start frame's clip
    for (const latent::LatentClipRange& c : d.clips) {
      if (f >= c.start && f < c.start + c.count) {
        if (f == c.start) {
          g = f;
          f = std::min(f + 1, c.start + c.count - 1);
        }
        break;
      }
    }
    for (int c = 0; c < q; ++c) xp[c] = x[c] - float(d.x[size_t(f * q + c)] - d.x[size_t(g * q + c)]);
  }
  // 3. The new controller's state; the switch frame shows y.
  if (!next.set_state(std::span<const float>(x, size_t(q)), std::span<const float>(xp, size_t(q)))) {
    return false;
  }
  latent::latent_pose_mean(model, std::span<const float>(x, size_t(q)), ws, mean_t_);
  for (size_t i = 0; i < offset_.size(); ++i) offset_[i] = y_[i] - mean_t_[i];
  // The controller shows its poses one step late; one step now makes the next frame show the
  // step after x instead of x again (no frozen frame). Its pose and root motion are not shown.
  RootDelta unused;
  if (!next.advance(1.0f / next.policy().params().step_rate, task, after, scratch_, unused)) return false;
  info_.switches++;
  info_.from = active_;
  info_.to = to;
  info_.start_frame = inv.start_frame;
  info_.iterations = inv.iterations;
  info_.objective = inv.objective;
  info_.strike_entry = entry >= 0;
  info_.elapsed = 0.0f;
  info_.weight = params_.blend_time > 0.0f ? 1.0f : 0.0f;
  blending_ = params_.blend_time > 0.0f;
  blend_steps_ = next.controller_status().steps;
  active_ = to;
  if (!blending_) std::copy(scratch_.begin(), scratch_.end(), local_pose.begin());
  return true;
}

// offset *= the conditional mean's gain Σ12/Σ22 between the controller's last two latent points:
// latent_pose_conditional of (g_y(x_prev) + offset) gives g_y(x) + gain · offset on the modelled
// channels; the gain is their least-squares ratio, applied to every channel.
void ControllerSwitcher::update_gain(int index) {
  const LatentController& c = *controllers_[size_t(index)];
  const latent::LatentModel& model = c.policy().model();
  latent::LatentWorkspace& ws = workspaces_[size_t(index)];
  const int q = model.latent_dim();
  const ControllerStatus& st = c.controller_status();
  const std::span<const float> x(st.x, size_t(q)), xp(st.x_prev, size_t(q));
  latent::latent_pose_mean(model, xp, ws, mean_p_);
  latent::latent_pose_mean(model, x, ws, mean_t_);
  for (size_t i = 0; i < offset_.size(); ++i) probe_[i] = mean_p_[i] + offset_[i];
  if (latent::latent_pose_conditional(model, x, xp, probe_, ws, mu_) < 0) return;
  double num = 0, den = 0;
  for (const int32_t ch : model.desc().pose_channels) {
    num += double(mu_[size_t(ch)] - mean_t_[size_t(ch)]) * offset_[size_t(ch)];
    den += double(offset_[size_t(ch)]) * offset_[size_t(ch)];
  }
  const float gain = den > 0 ? float(std::clamp(num / den, 0.0, 1.0)) : 0.0f;
  for (float& o : offset_) o *= gain;
}

bool ControllerSwitcher::advance(float dt, const Task& task, const RootState& root,
                                 std::span<Transform> local_pose, RootDelta& delta) {
  if (pending_ >= 0) return do_switch(dt, task, root, local_pose, delta);
  LatentController& c = *controllers_[size_t(active_)];
  if (!c.advance(dt, task, root, local_pose, delta)) return false;
  if (!blending_) return true;
  info_.elapsed += dt;
  const float u = std::min(1.0f, info_.elapsed / params_.blend_time);
  info_.weight = 1.0f - u * u * (3.0f - 2.0f * u);
  if (info_.weight <= 0.0f) {
    blending_ = false;
    info_.weight = 0.0f;
    return true;
  }
  if (params_.conditional_gain && c.controller_status().steps != blend_steps_) {
    blend_steps_ = c.controller_status().steps;
    update_gain(active_);
  }
  latent::pose_to_vector(local_pose, references_[size_t(active_)], y_);
  for (size_t i = 0; i < y_.size(); ++i) y_[i] += info_.weight * offset_[i];
  latent::vector_to_pose(y_, skeleton_->rest_pose(), local_pose);
  return true;
}

Result<std::unique_ptr<ControllerSwitcher>> make_controller_switcher(
    const Skeleton& skeleton, std::span<const Policy* const> policies,
    const SwitcherParams& params) {
  if (policies.empty()) return make_error("controller switcher: no policies");
  for (const Policy* p : policies) {
    if (!p) return make_error("controller switcher: a null policy");
    if (p->model().joint_count() != skeleton.joint_count()) {
      return make_error("controller switcher: the skeleton has " + std::to_string(skeleton.joint_count()) +
                        " joints, policy '" + p->desc().model + "''s latent model " +
                        std::to_string(p->model().joint_count()));
    }
  }
  if (!(params.blend_time >= 0.0f) || !std::isfinite(params.blend_time) || params.inversion_iterations < 0) {
    return make_error("controller switcher: blend_time must be >= 0 and inversion_iterations >= 0");
  }
  return std::make_unique<ControllerSwitcher>(skeleton, policies, params);
}

}  // namespace anima::control
