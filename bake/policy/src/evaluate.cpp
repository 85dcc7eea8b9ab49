// Rollouts and measurements of locomotion methods (evaluate.h).
#include "anima/bake/policy/evaluate.h"

#include <chrono>
#include <limits>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <optional>

#include "anima/bake/matching/rollout.h"
#include "anima/baselines/examples.h"
#include "anima/character/frame.h"
#include "anima/constraints/constraint_stage.h"
#include "anima/control/controller.h"
#include "anima/core/pose.h"
#include "anima/core/random.h"
#include "anima/latent/predict.h"

namespace anima::bake::policy {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// SplitMix64 with float draws.
struct Rng : SplitMix64 {
  float uniform() { return float(SplitMix64::uniform()); }
};

}  // namespace

Result<std::vector<TaskChange>> parse_task_script(const std::string& text, const std::string& where) {
  auto parsed = matching::parse_heading_script(text, where);
  if (!parsed) return parsed.error();
  std::vector<TaskChange> out;
  for (const matching::HeadingChange& c : *parsed) out.push_back({c.t, c.heading});
  return out;
}

Result<std::vector<StrikeChange>> parse_strike_script(const std::string& text, const std::string& where) {
  std::vector<StrikeChange> out;
  size_t at = 0;
  for (int number = 1; at <= text.size(); ++number) {
    size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(at, end - at);
    at = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1 || line.find_first_not_of(" \t") == std::string::npos) continue;  // header
    float v[3];
    const char* p = line.c_str();
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      char* stop = nullptr;
      v[k] = std::strtof(p, &stop);
      ok = stop != p && std::isfinite(v[k]) && *stop == (k < 2 ? ',' : '\0');
      p = stop + 1;
    }
    if (!ok) return make_error(where + ":" + std::to_string(number) + ": expected 't,target_x,target_z' (seconds, world metres)");
    if (v[0] < 0.0f || (!out.empty() && v[0] <= out.back().t)) {
      return make_error(where + ":" + std::to_string(number) + ": times must start at >= 0 and increase");
    }
    out.push_back({v[0], {v[1], v[2]}});
  }
  if (out.empty()) return make_error(where + ": no 't,target_x,target_z' rows after the header");
  return out;
}

std::vector<TaskChange> eval_task_script(const EvalOptions& o, int seed) {
  if (!o.script.empty()) return o.script;
  Rng rng{uint64_t(seed) * 7919u + 1};
  std::vector<TaskChange> out;
  const float duration = float(o.steps) / o.rate;
  for (float t = 0.0f; t < duration;) {
    out.push_back({t, (rng.uniform() * 2.0f - 1.0f) * kPi});
    t += o.change_min + rng.uniform() * (o.change_max - o.change_min);
  }
  return out;
}

Result<EvalResult> evaluate_method(const EvalSubject& subject, const Skeleton& skeleton,
                                   const EvalOptions& o) {
  if (o.steps < 1 || o.seeds < 1 || o.first_seed < 0 || !(o.change_min > 0) || o.change_max < o.change_min ||
      !(o.rate > 0) || !(o.kappa > 0) || !std::isfinite(o.speed) || o.speed < 0) {
    return make_error("evaluate: steps and seeds must be >= 1, 0 < change_min <= change_max, "
                      "rate and kappa > 0, speed >= 0");
  }
  const int joints = skeleton.joint_count();
  const float dt = 1.0f / o.rate;
  std::vector<int> toes;
  for (int j = 0; j < joints; ++j) {
    if (skeleton.names()[size_t(j)].find("Toe") != std::string::npos) toes.push_back(j);
  }
  std::vector<Transform> local(static_cast<size_t>(joints)), cleaned(static_cast<size_t>(joints));
  std::vector<glm::mat4> world(static_cast<size_t>(joints));
  std::optional<constraints::FootCleanup> cleanup;
  if (o.cleanup) {
    auto legs = constraints::FootCleanup::find_legs(skeleton);
    if (!legs) return make_error("evaluate: cleanup: " + legs.error().message);
    auto made = constraints::FootCleanup::create(skeleton, *legs, o.cleanup_params);
    if (!made) return make_error("evaluate: cleanup: " + made.error().message);
    cleanup.emplace(std::move(*made));
  }
  std::optional<constraints::ConstraintStage> stage;
  if (o.cleanup && o.stage) {
    constraints::StageOptions so;
    so.cleanup = o.cleanup_params;
    auto made = constraints::ConstraintStage::create(skeleton, so);
    if (!made) return make_error("evaluate: stage: " + made.error().message);
    stage.emplace(std::move(*made));
  }
  std::vector<Transform> record_frames;
  std::vector<RootSample> record_track;
  // Toe slide (m, summed over contact frames) of one pose stream placed at `root`.
  struct Slide {
    std::vector<glm::vec2> prev;
    std::vector<char> down;
    double sum = 0;
    long long n = 0;
  };
  auto slide = [&](Slide& sl, std::span<const Transform> pose, const RootState& root) {
    fk_matrices(skeleton, pose, world);
    const float c = std::cos(root.yaw), s = std::sin(root.yaw);
    for (size_t k = 0; k < toes.size(); ++k) {
      const glm::vec4 p = world[size_t(toes[k])][3];
      const glm::vec2 w(root.position.x + c * p.x + s * p.z, root.position.y - s * p.x + c * p.z);
      const bool down = p.y < o.contact_height;
      if (down && sl.down[k]) {
        sl.sum += double(glm::length(w - sl.prev[k]));
        ++sl.n;
      }
      sl.down[k] = down;
      sl.prev[k] = w;
    }
  };
  Slide all_raw, all_cleaned;
  const int curve_len = std::max(1, int(o.curve_seconds * o.rate));
  std::vector<double> curve(size_t(curve_len), 0.0);
  std::vector<int> curve_n(size_t(curve_len), 0);
  const double reach = double(o.reach_degrees) * std::numbers::pi / 180.0;
  EvalResult res;
  res.name = subject.name();
  double step_seconds = 0;
  long long step_count = 0;
  for (int seed = o.first_seed; seed < o.first_seed + o.seeds; ++seed) {
    const std::vector<TaskChange> script = eval_task_script(o, seed);
    auto method = subject.make(seed);
    if (!method) return make_error("evaluate: " + res.name + ": " + method.error().message);
    EvalRollout r;
    size_t script_at = 0;
    int since = 0;
    bool reached = true;
    double var_sum = 0;
    Slide raw{std::vector<glm::vec2>(toes.size()), std::vector<char>(toes.size(), 0)};
    Slide fixed = raw;
    if (cleanup) cleanup->reset();
    if (stage) {
      // The stage's conditional mean needs the latent controller (other methods: cleanup only).
      if (!stage->set_controller(dynamic_cast<const control::LatentController*>(method->get()))) {
        return make_error("evaluate: stage: the controller's model does not fit the skeleton");
      }
      stage->reset();
    }
    RootState root;
    float yaw_unwrapped = 0;
    HeadingTask heading{0.0f, o.speed};
    const Task task(heading);
    for (int step = 0; step < o.steps; ++step) {
      const float t = float(step) / o.rate;
      while (script_at < script.size() && script[script_at].t <= t) {
        heading.heading = script[script_at++].heading;
        since = 0;
        reached = false;
        ++r.changes;
      }
      RootDelta delta;
      const auto t0 = std::chrono::steady_clock::now();
      const FrameStatus st = stage_advance(**method, dt, task, root, local, delta);
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++step_count;
      if (st.error != FrameError::kNone) {
        return make_error("evaluate: " + res.name + ": step " + std::to_string(step) + ": " + st.what);
      }
      r.own_reward += subject.own_reward(**method);
      r.own_quality += subject.own_quality(**method);
      var_sum += subject.pose_variance(**method);
      const RootState before = root;
      float speed = 0.0f;
      (void)stage_integrate_root(delta, dt, root, speed);
      yaw_unwrapped += wrap_angle(root.yaw - before.yaw);
      const float err = anima::baselines::heading_error(root.position - before.position, heading.heading);
      r.reward += std::exp(-o.kappa * err);
      if (since < curve_len) {
        curve[size_t(since)] += err;
        ++curve_n[size_t(since)];
      }
      if (!reached && err <= reach) {
        reached = true;
        ++r.reached;
        r.reach_seconds += double(since + 1) / o.rate;
      }
      ++since;
      slide(raw, local, root);
      std::span<const Transform> out = local;
      if (cleanup) {
        cleaned = local;
        PoseConstraint& fix = stage ? static_cast<PoseConstraint&>(*stage) : *cleanup;
        if (fix.apply(dt, Task{}, root, cleaned).error != FrameError::kNone) {
          return make_error("evaluate: cleanup failed at step " + std::to_string(step));
        }
        slide(fixed, cleaned, root);
        out = cleaned;
      }
      if (o.record && seed == o.record_seed) {
        record_frames.insert(record_frames.end(), out.begin(), out.end());
        record_track.push_back(RootSample{root.position, yaw_unwrapped});
      }
    }
    r.skate_cm = raw.n ? 100.0 * raw.sum / double(raw.n) : 0.0;
    r.contact_frames = raw.n;
    r.skate_cm_cleaned = fixed.n ? 100.0 * fixed.sum / double(fixed.n) : 0.0;
    r.contact_frames_cleaned = fixed.n;
    all_raw.sum += raw.sum;
    all_raw.n += raw.n;
    all_cleaned.sum += fixed.sum;
    all_cleaned.n += fixed.n;
    r.mean_variance = var_sum / o.steps;
    res.rollouts.push_back(std::move(r));
  }
  const double n = double(res.rollouts.size());
  int changes = 0, reached = 0;
  double reach_sum = 0;
  for (const EvalRollout& r : res.rollouts) {
    res.reward_mean += r.reward / n;
    res.own_reward_mean += r.own_reward / n;
    res.own_quality_mean += r.own_quality / n;
    res.variance_mean += r.mean_variance / n;
    changes += r.changes;
    reached += r.reached;
    reach_sum += r.reach_seconds;
  }
  for (const EvalRollout& r : res.rollouts) res.reward_std += (r.reward - res.reward_mean) * (r.reward - res.reward_mean) / n;
  res.reward_std = std::sqrt(res.reward_std);
  res.reached_fraction = changes ? double(reached) / changes : 0.0;
  res.reach_seconds_mean = reached ? reach_sum / reached : std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < curve_len; ++k) res.curve.push_back(curve_n[size_t(k)] ? curve[size_t(k)] / curve_n[size_t(k)] : 0.0);
  res.skate_cm_mean = all_raw.n ? 100.0 * all_raw.sum / double(all_raw.n) : 0.0;
  res.skate_cm_cleaned_mean = all_cleaned.n ? 100.0 * all_cleaned.sum / double(all_cleaned.n) : 0.0;
  if (o.record && !record_track.empty()) {
    auto clip = Clip::create(res.name, o.rate, joints, std::move(record_frames), std::move(record_track));
    if (!clip) return make_error("evaluate: rollout clip: " + clip.error().message);
    res.rollout = std::move(*clip);
  }
  res.seconds_per_step = step_count ? step_seconds / double(step_count) : 0.0;
  return res;
}

LatentSubject::LatentSubject(const control::Policy& policy, const Skeleton& skeleton,
                             control::ControllerParams params)
    : policy_(&policy), skeleton_(&skeleton), params_(params), lws_(policy.model()) {}

std::string LatentSubject::name() const {
  return std::string("latent-") + control::predictor_name(params_.predictor);
}

Result<std::unique_ptr<MotionMethod>> LatentSubject::make(int seed) const {
  Rng rng{uint64_t(seed) * 7919u + 1};
  control::ControllerParams cp = params_;
  cp.start_sample = int(rng.next() % uint64_t(policy_->sample_count()));
  auto made = control::make_latent_controller(*skeleton_, *policy_, cp);
  if (!made) return made.error();
  last_steps_ = last_quality_steps_ = 0;
  return std::unique_ptr<MotionMethod>(std::move(*made));
}

double LatentSubject::pose_variance(const MotionMethod& method) const {
  // At 30 Hz the controller shows the pose of its previous latent point (x_prev).
  const auto& st = static_cast<const control::LatentController&>(method).controller_status();
  const latent::LatentModel& m = policy_->model();
  return latent::latent_pose_variance(m, std::span<const float>(st.x_prev, size_t(m.latent_dim())), lws_) /
         m.desc().mu_sigma;
}

double LatentSubject::own_reward(const MotionMethod& method) const {
  const auto& st = static_cast<const control::LatentController&>(method).controller_status();
  if (st.steps == last_steps_) return 0.0;
  last_steps_ = st.steps;
  const float err = anima::baselines::heading_error({st.root[0], st.root[1]}, st.theta[0]);
  return std::exp(-policy_->params().kappa * err);
}

double LatentSubject::own_quality(const MotionMethod& method) const {
  const auto& st = static_cast<const control::LatentController&>(method).controller_status();
  if (st.steps == last_quality_steps_) return 0.0;
  last_quality_steps_ = st.steps;
  // score = R + R_Q + γ V̂(successor)
  return double(st.choice.score) - double(st.choice.reward) - double(policy_->params().discount) * st.choice.value;
}

Result<EvalResult> evaluate_policy(const control::Policy& policy, const Skeleton& skeleton,
                                   const EvalOptions& options) {
  if (auto made = control::make_latent_controller(skeleton, policy, options.controller); !made) {
    return made.error();
  }
  EvalOptions o = options;
  o.kappa = policy.params().kappa;
  o.rate = policy.params().step_rate;
  return evaluate_method(LatentSubject(policy, skeleton, options.controller), skeleton, o);
}

}  // namespace anima::bake::policy
