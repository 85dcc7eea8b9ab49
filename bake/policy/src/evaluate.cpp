// Rollouts and measurements of latent controllers (evaluate.h).
#include "anima/bake/policy/evaluate.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <sstream>

#include "anima/core/pose.h"
#include "anima/core/random.h"
#include "anima/latent/pose_vector.h"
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
  std::vector<TaskChange> out;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1) continue;  // header
    if (line.empty() || line == "\r") continue;
    const size_t comma = line.find(',');
    char* end = nullptr;
    TaskChange c;
    bool ok = comma != std::string::npos;
    if (ok) {
      c.t = std::strtof(line.c_str(), &end);
      ok = end == line.c_str() + comma;
    }
    if (ok) {
      c.heading = std::strtof(line.c_str() + comma + 1, &end);
      while (end && (*end == ' ' || *end == '\r')) ++end;
      ok = end && *end == '\0';
    }
    if (!ok || !std::isfinite(c.t) || !std::isfinite(c.heading) || c.t < 0 ||
        (!out.empty() && c.t < out.back().t)) {
      return make_error(where + ":" + std::to_string(number) +
                        ": expected 't,heading' (seconds >= 0, increasing; radians)");
    }
    out.push_back(c);
  }
  if (out.empty()) return make_error(where + ": no task rows after the header line");
  return out;
}

Result<EvalResult> evaluate_policy(const control::Policy& policy, const Skeleton& skeleton,
                                   const EvalOptions& o) {
  if (auto made = control::make_latent_controller(skeleton, policy, o.controller); !made) {
    return made.error();
  }
  if (o.steps < 1 || o.seeds < 1 || !(o.change_min > 0) || o.change_max < o.change_min) {
    return make_error("evaluate: steps and seeds must be >= 1 and 0 < change_min <= change_max");
  }
  const latent::LatentModel& model = policy.model();
  latent::LatentWorkspace lws(model);
  const int q = model.latent_dim(), joints = skeleton.joint_count();
  const float rate = policy.params().step_rate;
  const float kappa = policy.params().kappa;
  std::vector<int> toes;
  for (int j = 0; j < joints; ++j) {
    if (skeleton.names()[size_t(j)].find("Toe") != std::string::npos) toes.push_back(j);
  }
  std::vector<float> y(size_t(model.pose_dim()));
  std::vector<Transform> local(static_cast<size_t>(joints));
  std::vector<glm::mat4> world(static_cast<size_t>(joints));
  std::optional<constraints::FootCleanup> cleanup;
  if (o.cleanup) {
    auto legs = constraints::FootCleanup::find_legs(skeleton);
    if (!legs) return make_error("evaluate: cleanup: " + legs.error().message);
    auto made = constraints::FootCleanup::create(skeleton, *legs, o.cleanup_params);
    if (!made) return make_error("evaluate: cleanup: " + made.error().message);
    cleanup.emplace(std::move(*made));
  }
  std::vector<Transform> cleaned(static_cast<size_t>(joints));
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
  const int curve_len = std::max(1, int(o.curve_seconds * rate));
  std::vector<double> curve(size_t(curve_len), 0.0);
  std::vector<int> curve_n(size_t(curve_len), 0);
  EvalResult res;
  double step_seconds = 0;
  long long step_count = 0;
  for (int seed = 0; seed < o.seeds; ++seed) {
    Rng rng{uint64_t(seed) * 7919u + 1};
    control::ControllerParams cp = o.controller;
    cp.start_sample = int(rng.next() % uint64_t(policy.sample_count()));
    control::LatentController run(skeleton, policy, cp);
    EvalRollout r;
    float px = 0, pz = 0, yaw = 0, target = 0;
    float next_change = 0;
    size_t script_at = 0;
    int since = 0;
    double var_sum = 0;
    Slide raw{std::vector<glm::vec2>(toes.size()), std::vector<char>(toes.size(), 0)};
    Slide fixed = raw, speed = raw;
    if (cleanup) cleanup->reset();
    float yaw_unwrapped = 0;
    for (int step = 0; step < o.steps; ++step) {
      const float t = float(step) / rate;
      if (!o.script.empty()) {
        while (script_at < o.script.size() && o.script[script_at].t <= t) {
          target = o.script[script_at++].heading;
          since = 0;
        }
      } else if (t >= next_change) {
        target = (rng.uniform() * 2.0f - 1.0f) * kPi;
        next_change = t + o.change_min + rng.uniform() * (o.change_max - o.change_min);
        since = 0;
      }
      const float theta = std::remainder(target - yaw, 2.0f * kPi);
      const auto t0 = std::chrono::steady_clock::now();
      if (!run.step(std::span<const float>(&theta, 1))) return make_error("evaluate: the controller failed");
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++step_count;
      const control::ControllerStatus& st = run.controller_status();
      const float vx = st.root[0], vz = st.root[1];
      const float speed2 = vx * vx + vz * vz;
      const float err = speed2 > 1e-8f ? std::fabs(std::remainder(std::atan2(vx, vz) - theta, 2.0f * kPi)) : kPi;
      r.reward += std::exp(-kappa * err);
      if (since < curve_len) {
        curve[size_t(since)] += err;
        ++curve_n[size_t(since)];
      }
      ++since;
      // Integrate the root (the heading frame at the step's start).
      const float c = std::cos(yaw), s = std::sin(yaw);
      px += (c * vx + s * vz) / rate;
      pz += (-s * vx + c * vz) / rate;
      yaw = std::remainder(yaw + st.root[2] / rate, 2.0f * kPi);
      yaw_unwrapped += st.root[2] / rate;
      const std::span<const float> xs(st.x, size_t(q));
      var_sum += latent::latent_pose_variance(model, xs, lws) / model.desc().mu_sigma;
      latent::latent_pose_mean(model, xs, lws, y);
      latent::vector_to_pose(y, skeleton.rest_pose(), local);
      // `skate` (m/s) places the pose at the new position but the step's starting yaw, as it was
      // first measured (docs/controllers.md quotes it); the cm-per-frame measures use the root
      // the pose is shown at.
      slide(speed, local, RootState{{px, pz}, std::atan2(s, c)});
      const RootState shown{{px, pz}, yaw};
      slide(raw, local, shown);
      std::span<const Transform> out = local;
      if (cleanup) {
        cleaned = local;
        if (cleanup->apply(1.0f / rate, Task{}, shown, cleaned).error != FrameError::kNone) {
          return make_error("evaluate: cleanup failed at step " + std::to_string(step));
        }
        slide(fixed, cleaned, shown);
        out = cleaned;
      }
      if (o.record && seed == 0) {
        record_frames.insert(record_frames.end(), out.begin(), out.end());
        record_track.push_back(RootSample{{px, pz}, yaw_unwrapped});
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
    r.mean_variance = var_sum / std::max(1, o.steps);
    r.skate = speed.n ? speed.sum * rate / double(speed.n) : 0.0;
    res.rollouts.push_back(std::move(r));
  }
  const double n = double(res.rollouts.size());
  for (const EvalRollout& r : res.rollouts) {
    res.reward_mean += r.reward / n;
    res.variance_mean += r.mean_variance / n;
    res.skate_mean += r.skate / n;
  }
  for (const EvalRollout& r : res.rollouts) res.reward_std += (r.reward - res.reward_mean) * (r.reward - res.reward_mean) / n;
  res.reward_std = std::sqrt(res.reward_std);
  for (int k = 0; k < curve_len; ++k) res.curve.push_back(curve_n[size_t(k)] ? curve[size_t(k)] / curve_n[size_t(k)] : 0.0);
  res.skate_cm_mean = all_raw.n ? 100.0 * all_raw.sum / double(all_raw.n) : 0.0;
  res.skate_cm_cleaned_mean = all_cleaned.n ? 100.0 * all_cleaned.sum / double(all_cleaned.n) : 0.0;
  if (o.record) {
    auto clip = Clip::create("rollout", rate, joints, std::move(record_frames), std::move(record_track));
    if (!clip) return make_error("evaluate: rollout clip: " + clip.error().message);
    res.rollout = std::move(*clip);
  }
  res.seconds_per_step = step_count ? step_seconds / double(step_count) : 0.0;
  return res;
}

}  // namespace anima::bake::policy
