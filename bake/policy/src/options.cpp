// Option keys of the policy bake, the PLCY encoder and the JSON report.
#include <charconv>
#include <cmath>
#include <cstdio>

#include "anima/bake/payload_writer.h"
#include "anima/bake/policy/policy_bake.h"

namespace anima::bake::policy {
namespace {

bool parse(std::string_view s, double& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}
bool parse_int(std::string_view s, long long& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

struct Key {
  const char* name;
  const char* help;
  bool (*set)(PolicyBakeOptions&, std::string_view);
  std::string (*show)(const PolicyBakeOptions&);
};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

#define REAL(field, lo, hi, help)                                                         \
  Key {                                                                                   \
    #field, help,                                                                         \
        [](PolicyBakeOptions& o, std::string_view v) {                                    \
          double d;                                                                       \
          if (!parse(v, d) || !(d >= (lo) && d <= (hi))) return false;                    \
          o.field = static_cast<decltype(o.field)>(d);                                    \
          return true;                                                                    \
        },                                                                                \
        [](const PolicyBakeOptions& o) { return num(double(o.field)); }                   \
  }
#define INT(field, lo, hi, help)                                                          \
  Key {                                                                                   \
    #field, help,                                                                         \
        [](PolicyBakeOptions& o, std::string_view v) {                                    \
          long long d;                                                                    \
          if (!parse_int(v, d) || d < (lo) || d > (hi)) return false;                     \
          o.field = static_cast<decltype(o.field)>(d);                                    \
          return true;                                                                    \
        },                                                                                \
        [](const PolicyBakeOptions& o) { return std::to_string(o.field); }                \
  }

const std::vector<Key>& keys() {
  static const std::vector<Key> k = {
      REAL(params.discount, 0.0, 0.999, "discount γ per 1/30 s step, in [0, 0.999]"),
      REAL(params.rho, 1e-6, 0.999999, "ring radius: exp(-r²/f_σx) = rho, in (0, 1)"),
      REAL(params.c_x, 0.0, 1e6, "R_Q weight of the dynamics deviation (paper 0.04)"),
      REAL(params.c_y, 0.0, 1e6, "R_Q pose-variance weight times μσ (paper 0.04)"),
      REAL(params.kappa, 0.0, 1e3, "heading reward sharpness κ: R = exp(-κ |error|)"),
      INT(params.neighbours, 1, 32, "k of the k-nearest-neighbour value estimator"),
      REAL(step_floor, 0.0, 100.0, "dynamics floor = (this · mean example latent step)², 0 = the paper"),
      INT(grid, 2, 4096, "θ grid points (heading: periodic over [-π, π))"),
      REAL(velocity_weight, 1e-6, 1e6, "ẋ scale in the estimator = this · rms(x - mean) / rms(ẋ)"),
      REAL(velocity_scale, 0.0, 1e9, "explicit ẋ scale (0: from velocity_weight)"),
      INT(max_sweeps, 1, 1000000, "value-iteration sweeps at most per refinement step"),
      REAL(tolerance, 0.0, 1e6, "stop sweeping when max |V_{k+1} - V_k| is below"),
      INT(refine_steps, 0, 100, "Bellman-error refinement steps (paper 4)"),
      INT(rollouts, 1, 100000, "rollouts per refinement step (paper 50)"),
      INT(rollout_steps, 1, 100000, "steps per rollout (paper 200)"),
      INT(task_change_steps, 1, 100000, "a rollout draws a new random θ this often"),
      REAL(new_samples, 0.0, 100.0, "new samples per step as a fraction of the examples (paper 0.5)"),
      INT(em_iterations, 1, 1000, "EM iterations of the refinement clustering"),
      REAL(em_width, 1e-9, 1e6, "cluster variance = this · mean |ẋ|² of its members (paper 1/16)"),
      REAL(refine_max_variance, 0, 1e12, "refinement: drop new samples whose s²/μσ exceeds this (0: keep all, the paper)"),
      INT(pose_degree, -1, 16, "pose-variance expansion degree (0: none, the runtime's branch and bound on the exact s²; -1: 8 for heading, 0 for strike)"),
      REAL(pose_radius, 0.0, 1e6, "pose expansion radius in latent units (0: pose_radius_margin x the quantile below)"),
      REAL(pose_radius_quantile, 0.5, 1.0, "pose expansion radius: this quantile of candidate-to-anchor distances over the samples' actions"),
      REAL(pose_radius_margin, 0.1, 100.0, "pose expansion radius: this times that quantile"),
      INT(pose_anchors, 0, 4096, "pose expansion anchors: 0 every training frame, else this many by farthest-point sampling"),
      REAL(pose_oversample, 1.05, 100.0, "pose expansion fit points per basis function (uniform in the unit ball)"),
      INT(threads, 0, 256, "worker threads (0: every core)"),
      INT(seed, 0, 9007199254740991LL, "seed of the rollouts and the clustering"),
      Key{"joint", "strike: the striking joint's name (a hand for punches, a foot for kicks)",
          [](PolicyBakeOptions& o, std::string_view v) {
            if (v.empty()) return false;
            o.joint = std::string(v);
            return true;
          },
          [](const PolicyBakeOptions& o) { return o.joint.empty() ? std::string("none") : o.joint; }},
      REAL(strike_kappa, 0.0, 1e3, "strike reward sharpness (1/m): R = exp(-strike_kappa d) H(v)"),
      REAL(strike_speed, 0.0, 1e3, "strike speed threshold v_min (m/s); 0: strike_speed_fraction x the joint's peak speed in the examples"),
      REAL(strike_speed_fraction, 0.0, 10.0, "v_min as a fraction of the joint's peak speed in the examples"),
      INT(distance_grid, 2, 64, "strike θ grid points over the target distance"),
      REAL(distance_min, 0.0, 100.0, "strike θ grid: nearest target distance (m)"),
      REAL(distance_max, 0.001, 100.0, "strike θ grid: farthest target distance (m)"),
      INT(angle_grid, 2, 64, "strike θ grid points over the target angle"),
      REAL(angle_range, 0.01, 3.1415927, "strike θ grid: angles in [-this, this] rad (>= π: periodic)"),
      Key{"quality_reference", "μσ of c_y: midpoints (s² halfway between example frames) or examples (the paper)",
          [](PolicyBakeOptions& o, std::string_view v) {
            if (v == "midpoints") o.quality_midpoints = true;
            else if (v == "examples") o.quality_midpoints = false;
            else return false;
            return true;
          },
          [](const PolicyBakeOptions& o) { return std::string(o.quality_midpoints ? "midpoints" : "examples"); }},
      Key{"rollout_predictor", "predictor of the refinement rollouts: local or exact",
          [](PolicyBakeOptions& o, std::string_view v) {
            if (v == "local") o.rollout_predictor = control::Predictor::kLocal;
            else if (v == "exact") o.rollout_predictor = control::Predictor::kExact;
            else return false;
            return true;
          },
          [](const PolicyBakeOptions& o) { return std::string(control::predictor_name(o.rollout_predictor)); }},
  };
  return k;
}

// The short key: "params.discount" is set as "discount".
std::string_view short_name(const char* name) {
  std::string_view n(name);
  if (n.starts_with("params.")) n.remove_prefix(7);
  return n;
}

}  // namespace

Result<void> set_policy_option(PolicyBakeOptions& o, std::string_view key, std::string_view value) {
  for (const Key& k : keys()) {
    if (key != short_name(k.name)) continue;
    if (!k.set(o, value)) {
      return make_error("policy options: bad value '" + std::string(value) + "' for " +
                        std::string(key) + " (" + k.help + ")");
    }
    return {};
  }
  return make_error("policy options: unknown key '" + std::string(key) +
                    "' (anima-bake policy --options lists them)");
}

std::vector<std::string> policy_option_keys() {
  std::vector<std::string> out;
  for (const Key& k : keys()) out.emplace_back(short_name(k.name));
  return out;
}

std::string policy_option_help() {
  const PolicyBakeOptions defaults;
  std::string out;
  for (const Key& k : keys()) {
    out += std::string(short_name(k.name)) + " (" + k.show(defaults) + "): " + k.help + "\n";
  }
  return out;
}

Result<void> resolve_strike_joint(PolicyBakeOptions& o, const Skeleton& skeleton) {
  o.strike_chain.clear();
  if (o.task != control::TaskKind::kStrike) return {};
  if (o.joint.empty()) {
    return make_error("policy options: the strike task needs a striking joint (--set joint=NAME)");
  }
  const int j = skeleton.find(o.joint);
  if (j < 0) return make_error("policy options: the skeleton has no joint '" + o.joint + "'");
  for (int at = j; at >= 0; at = skeleton.parents()[size_t(at)]) o.strike_chain.insert(o.strike_chain.begin(), at);
  if (o.strike_chain.size() > size_t(control::kMaxStrikeChain)) {
    return make_error("policy options: joint '" + o.joint + "' is more than 16 joints from the root");
  }
  return {};
}

std::vector<std::byte> encode_policy(const control::PolicyDesc& d) {
  PayloadWriter w;
  const uint32_t head[8] = {uint32_t(d.task), uint32_t(d.task_dims), uint32_t(d.latent_dim),
                            uint32_t(d.sample_count()), uint32_t(d.grid[0]), uint32_t(d.grid[1]),
                            uint32_t(d.periodic[0]), uint32_t(d.periodic[1])};
  for (uint32_t h : head) w.u32(h);
  w.u64(d.model_fingerprint);
  const control::PolicyParams& p = d.params;
  for (float f : {p.discount, p.rho, p.c_x, p.c_y, p.kappa, p.velocity_scale, p.step_rate, p.dynamics_floor}) w.f32(f);
  w.i32(p.neighbours);
  for (float f : {d.grid_min[0], d.grid_min[1], d.grid_max[0], d.grid_max[1]}) w.f32(f);
  w.f32(d.strike_speed);
  w.u32(uint32_t(d.strike_chain.size()));
  for (int32_t j : d.strike_chain) w.i32(j);
  w.string(d.model);
  w.align();
  for (float f : d.samples) w.f32(f);
  w.align();
  for (float f : d.values) w.f32(f);
  w.align();
  const control::PoseExpansion& pe = d.pose_expansion;
  w.u32(uint32_t(pe.degree));
  w.u32(uint32_t(pe.anchors.size()));
  w.f32(pe.radius);
  for (int32_t a : pe.anchors) w.i32(a);
  w.align();
  for (double c : pe.coefficients) w.f64(c);
  w.align();
  return w.take();
}

Result<void> add_policy(PackWriter& writer, std::string name, const control::PolicyDesc& desc) {
  const std::string who = "pack writer: policy '" + name + "'";
  if (auto ok = check_payload_string(desc.model, who + ": model name"); !ok) return ok;
  std::vector<std::byte> bytes = encode_policy(desc);
  // Decode what was encoded: nothing is written that the runtime would refuse.
  PackSection probe;
  probe.tag = control::kSectionPolicy;
  probe.version = control::kPolicySectionVersion;
  probe.name = name;
  probe.data = bytes;
  if (auto back = control::decode_policy(probe); !back) return make_error(who + ": " + back.error().message);
  return writer.add_section(control::kSectionPolicy, control::kPolicySectionVersion, std::move(name),
                            std::move(bytes));
}

std::string policy_report_json(const PolicyBakeResult& r, const PolicyBakeOptions& o) {
  std::string out = "{\n  \"options\": {";
  bool first = true;
  for (const Key& k : keys()) {
    out += std::string(first ? "" : ",") + "\n    \"" + std::string(short_name(k.name)) + "\": \"" +
           k.show(o) + "\"";
    first = false;
  }
  char b[512];
  out += "\n  },";
  if (o.task == control::TaskKind::kStrike) {
    std::snprintf(b, sizeof b, "\n  \"task\": \"strike\",\n  \"strike_chain_joints\": %d,\n  \"strike_peak_speed\": %.6g,\n  \"strike_speed\": %.6g,",
                  int(r.desc.strike_chain.size()), r.strike_peak_speed, double(r.desc.strike_speed));
    out += b;
  }
  const ExpansionStat& e = r.expansion;
  std::snprintf(b, sizeof b,
                "\n  \"pose_expansion\": {\"degree\": %d, \"terms\": %d, \"anchors\": %d, \"fit_points\": %d, "
                "\"distance_quantile\": %.6g, \"distance_max\": %.6g, \"radius\": %.6g, \"seconds\": %.3f, "
                "\"heldout_mean_cy_error\": %.6g, \"heldout_max_cy_error\": %.6g},",
                e.degree, e.terms, e.anchors, e.fit_points, e.distance_quantile, e.distance_max, e.radius,
                e.seconds, e.heldout_mean_error, e.heldout_max_error);
  out += b;
  std::snprintf(b, sizeof b, "\n  \"velocity_scale\": %.9g,\n  \"c_y\": %.9g,\n  \"mu_sigma\": %.9g,\n  \"mu_sigma_examples\": %.9g,\n  \"seconds\": %.3f,\n  \"steps\": [",
                double(r.desc.params.velocity_scale), double(r.desc.params.c_y), r.mu_sigma, r.mu_sigma_examples, r.seconds);
  out += b;
  for (size_t i = 0; i < r.steps.size(); ++i) {
    const RefineStat& s = r.steps[i];
    std::snprintf(b, sizeof b,
                  "%s\n    {\"samples\": %d, \"sweeps\": %d, \"residual\": %.6g, "
                  "\"mean_bellman_error\": %.6g, \"added\": %d, \"seconds\": %.3f, \"example_value\": %.6g, "
                  "\"previous_added_value\": %.6g, \"added_estimate\": %.6g, \"added_variance\": %.6g, "
                  "\"added_speed\": %.6g, \"pose_fallback_fraction\": %.6g}",
                  i ? "," : "", s.samples, s.sweeps, s.residual, s.mean_bellman_error, s.added, s.seconds,
                  s.example_value, s.previous_added_value, s.added_estimate, s.added_variance, s.added_speed,
                  s.pose_fallback_fraction);
    out += b;
  }
  out += "\n  ]\n}\n";
  return out;
}

}  // namespace anima::bake::policy
