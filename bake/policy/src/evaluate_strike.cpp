// Rollouts and measurements of strike policies (evaluate.h, evaluate_strike_policy).
#include <algorithm>
#include <chrono>
#include <cmath>

#include "anima/bake/policy/evaluate.h"
#include "anima/character/frame.h"
#include "anima/core/pose.h"
#include "anima/core/random.h"
#include "anima/latent/predict.h"

namespace anima::bake::policy {

Result<StrikeEvalResult> evaluate_strike_policy(const control::Policy& policy,
                                                const Skeleton& skeleton, const EvalOptions& o,
                                                bool blind) {
  if (policy.desc().task != control::TaskKind::kStrike) {
    return make_error("evaluate: policy is not a strike policy");
  }
  if (o.steps < 1 || o.seeds < 1 || o.first_seed < 0 || !(o.change_min > 0) || o.change_max < o.change_min) {
    return make_error("evaluate: steps and seeds must be >= 1, first_seed >= 0 and 0 < change_min <= change_max");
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
  const int joints = skeleton.joint_count();
  std::vector<Transform> local(static_cast<size_t>(joints));
  std::vector<Transform> record_frames;
  std::vector<RootSample> record_track;
  for (int seed = o.first_seed; seed < o.first_seed + o.seeds; ++seed) {
    SplitMix64 rng{uint64_t(seed) * 7919u + 1};
    control::ControllerParams cp = o.controller;
    cp.start_sample = int(rng.next() % uint64_t(policy.sample_count()));
    auto made = control::make_latent_controller(skeleton, policy, cp);
    if (!made) return made.error();
    control::LatentController& run = **made;
    // Told: a strike request at the target; blind: the same request without one.
    StrikeTask strike{Action::kPunch, glm::vec3(0.0f), !blind};
    const Task task(strike);
    RootState root;
    float yaw_unwrapped = 0, next_change = 0;
    size_t script_at = 0;
    glm::vec2 target(0.0f);
    float best = INFINITY;
    bool hit = false, active = false;
    double reward = 0;
    auto close_target = [&] {
      if (!active) return;
      closest.push_back(double(best));
      hits += hit ? 1 : 0;
    };
    auto new_target = [&](glm::vec2 at) {
      close_target();
      target = at;
      strike.target = {at.x, 0.0f, at.y};
      best = INFINITY;
      hit = false;
      active = true;
    };
    for (int step = 0; step < o.steps; ++step) {
      const float t = float(step) / rate;
      if (!o.strike_script.empty()) {
        while (script_at < o.strike_script.size() && o.strike_script[script_at].t <= t) {
          new_target(o.strike_script[script_at++].target);
        }
      } else if (t >= next_change) {
        // A reach point in the character's frame now, jittered, placed in the world.
        const glm::vec2 r = reach[size_t(rng.next() % uint64_t(reach.size()))] +
                            glm::vec2(float(rng.uniform()) * 0.1f - 0.05f, float(rng.uniform()) * 0.1f - 0.05f);
        const float c = std::cos(root.yaw), s = std::sin(root.yaw);
        new_target({root.position.x + c * r.x + s * r.y, root.position.y - s * r.x + c * r.y});
        next_change = t + o.change_min + float(rng.uniform()) * (o.change_max - o.change_min);
      }
      RootDelta delta;
      const auto t0 = std::chrono::steady_clock::now();
      const FrameStatus fs = stage_advance(run, 1.0f / rate, task, root, local, delta);
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++steps;
      if (fs.error != FrameError::kNone) {
        return make_error("evaluate: step " + std::to_string(step) + ": " + fs.what);
      }
      // The advance applied the previous step's root motion, then stepped from there: the new
      // step's starting frame is the root integrated now.
      const RootState before = root;
      float speed = 0.0f;
      (void)stage_integrate_root(delta, 1.0f / rate, root, speed);
      yaw_unwrapped += wrap_angle(root.yaw - before.yaw);
      const control::ControllerStatus& st = run.controller_status();
      // The chosen action's joint in the step's starting frame; its reward for the real target.
      float theta[2];
      control::strike_theta(target, root.position, root.yaw, theta);
      const control::Candidate& ch = run.last_actions().actions[st.choice.action];
      if (active) reward += double(control::task_reward(policy, theta, ch));
      const float c = std::cos(root.yaw), s = std::sin(root.yaw);
      const glm::vec2 joint(root.position.x + c * ch.joint[0] + s * ch.joint[2],
                            root.position.y - s * ch.joint[0] + c * ch.joint[2]);
      const float dist = glm::length(joint - target);
      if (active) {
        best = std::min(best, dist);
        if (dist < kHitDistance && ch.joint_speed >= v_min) hit = true;
      }
      var_sum += latent::latent_pose_variance(model, std::span<const float>(st.x, size_t(q)), lws) / md.mu_sigma;
      if (o.record && seed == o.record_seed) {
        record_frames.insert(record_frames.end(), local.begin(), local.end());
        record_track.push_back(RootSample{root.position, yaw_unwrapped});
      }
    }
    close_target();
    rewards.push_back(reward);
  }
  if (o.record && !record_track.empty()) {
    auto clip = Clip::create(blind ? "latent-strike-blind" : "latent-strike", rate, joints,
                             std::move(record_frames), std::move(record_track));
    if (!clip) return make_error("evaluate: rollout clip: " + clip.error().message);
    res.rollout = std::move(*clip);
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
