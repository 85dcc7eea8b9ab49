// Rollouts and measurements of strike policies (evaluate.h, evaluate_strike_policy).
#include <algorithm>
#include <chrono>
#include <cmath>

#include "anima/bake/policy/evaluate.h"
#include "anima/core/random.h"
#include "anima/latent/predict.h"

namespace anima::bake::policy {

Result<StrikeEvalResult> evaluate_strike_policy(const control::Policy& policy,
                                                const Skeleton& skeleton, const EvalOptions& o,
                                                bool blind) {
  if (policy.desc().task != control::TaskKind::kStrike) {
    return make_error("evaluate: policy is not a strike policy");
  }
  if (o.steps < 1 || o.seeds < 1 || !(o.change_min > 0) || o.change_max < o.change_min) {
    return make_error("evaluate: steps and seeds must be >= 1 and 0 < change_min <= change_max");
  }
  if (auto made = control::make_latent_controller(skeleton, policy, o.controller); !made) {
    return made.error();
  }
  const latent::LatentModel& model = policy.model();
  const latent::LatentModelDesc& md = model.desc();
  const int q = model.latent_dim();
  const float rate = policy.params().step_rate;
  const float v_min = policy.desc().strike_speed;
  constexpr float kHitDistance = 0.10f;  // m
  control::ControlWorkspace ws(policy);
  latent::LatentWorkspace lws(model);
  // Reach points: per example clip, the joint's horizontal position at its farthest frame.
  std::vector<glm::vec2> reach;
  for (const latent::LatentClipRange& c : md.clips) {
    float best = -1;
    glm::vec2 at(0.0f);
    for (int f = c.start; f < c.start + c.count; ++f) {
      float x[latent::kMaxLatentDim], p[3];
      for (int i = 0; i < q; ++i) x[i] = float(md.x[size_t(f * q + i)]);
      if (!control::strike_joint_position(policy, std::span<const float>(x, size_t(q)), ws, p)) {
        return make_error("evaluate: the striking joint cannot be evaluated");
      }
      const float r = std::hypot(p[0], p[2]);
      if (r > best) {
        best = r;
        at = {p[0], p[2]};
      }
    }
    reach.push_back(at);
  }
  if (reach.empty()) return make_error("evaluate: the latent model has no clips");
  StrikeEvalResult res;
  std::vector<double> rewards, closest;
  int hits = 0;
  double var_sum = 0, step_seconds = 0;
  long long steps = 0;
  for (int seed = 0; seed < o.seeds; ++seed) {
    SplitMix64 rng{uint64_t(seed) * 7919u + 1};
    control::ControllerParams cp = o.controller;
    cp.start_sample = int(rng.next() % uint64_t(policy.sample_count()));
    control::LatentController run(skeleton, policy, cp);
    float px = 0, pz = 0, yaw = 0, next_change = 0;
    glm::vec2 target(0.0f);
    float best = INFINITY;
    bool hit = false, active = false;
    double reward = 0;
    auto close_target = [&] {
      if (!active) return;
      closest.push_back(double(best));
      hits += hit ? 1 : 0;
    };
    for (int step = 0; step < o.steps; ++step) {
      const float t = float(step) / rate;
      if (t >= next_change) {
        close_target();
        // A reach point in the character's frame now, jittered, placed in the world.
        const glm::vec2 r = reach[size_t(rng.next() % uint64_t(reach.size()))] +
                            glm::vec2(float(rng.uniform()) * 0.1f - 0.05f, float(rng.uniform()) * 0.1f - 0.05f);
        const float c = std::cos(yaw), s = std::sin(yaw);
        target = {px + c * r.x + s * r.y, pz - s * r.x + c * r.y};
        next_change = t + o.change_min + float(rng.uniform()) * (o.change_max - o.change_min);
        best = INFINITY;
        hit = false;
        active = true;
      }
      float theta[2];
      control::strike_theta(target, {px, pz}, yaw, theta);
      const float c = std::cos(yaw), s = std::sin(yaw);
      const float told[2] = {policy.desc().grid_max[0], 0.0f};
      const auto t0 = std::chrono::steady_clock::now();
      if (!run.step(std::span<const float>(blind ? told : theta, 2))) return make_error("evaluate: the controller failed");
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++steps;
      const control::ControllerStatus& st = run.controller_status();
      // The chosen action's joint in the step's starting frame; its reward for the real target.
      const control::Candidate& ch = run.last_actions().actions[st.choice.action];
      reward += double(control::task_reward(policy, theta, ch));
      const glm::vec2 joint(px + c * ch.joint[0] + s * ch.joint[2], pz - s * ch.joint[0] + c * ch.joint[2]);
      const float dist = glm::length(joint - target);
      best = std::min(best, dist);
      if (dist < kHitDistance && ch.joint_speed >= v_min) hit = true;
      px += (c * st.root[0] + s * st.root[1]) / rate;
      pz += (-s * st.root[0] + c * st.root[1]) / rate;
      yaw = std::remainder(yaw + st.root[2] / rate, 6.2831853f);
      var_sum += latent::latent_pose_variance(model, std::span<const float>(st.x, size_t(q)), lws) / md.mu_sigma;
    }
    close_target();
    rewards.push_back(reward);
  }
  const double n = double(rewards.size());
  for (double r : rewards) res.reward_mean += r / n;
  for (double r : rewards) res.reward_std += (r - res.reward_mean) * (r - res.reward_mean) / n;
  res.reward_std = std::sqrt(res.reward_std);
  res.targets = int(closest.size());
  for (double d : closest) res.closest_mean += d / double(closest.size());
  std::sort(closest.begin(), closest.end());
  res.closest_median = closest.empty() ? 0.0 : closest[closest.size() / 2];
  res.hit_rate = closest.empty() ? 0.0 : double(hits) / double(closest.size());
  res.variance_mean = var_sum / double(std::max(1LL, steps));
  res.seconds_per_step = steps ? step_seconds / double(steps) : 0.0;
  return res;
}

}  // namespace anima::bake::policy
