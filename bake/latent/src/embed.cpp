// The embed pipeline, its option keys and the JSON report.
#include "anima/bake/latent/embed.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

namespace anima::bake::latent {

namespace {

bool parse_double(std::string_view s, double& out) {
  const std::string t(s);
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

bool parse_int(std::string_view s, long long& out) {
  const std::string t(s);
  char* end = nullptr;
  const long long v = std::strtoll(t.c_str(), &end, 10);
  if (t.empty() || end != t.c_str() + t.size()) return false;
  out = v;
  return true;
}

bool parse_bool(std::string_view s, bool& out) {
  if (s == "true" || s == "1" || s == "on" || s == "yes") return out = true, true;
  if (s == "false" || s == "0" || s == "off" || s == "no") return out = false, true;
  return false;
}

struct Key {
  const char* name;
  const char* help;
  std::function<std::string(const EmbedOptions&)> show;
  std::function<bool(EmbedOptions&, std::string_view)> set;
};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

template <class T>
Key number_key(const char* name, const char* help, T EmbedOptions::*group, double T::*field) {
  return {name, help, [=](const EmbedOptions& o) { return num(o.*group.*field); },
          [=](EmbedOptions& o, std::string_view v) { return parse_double(v, o.*group.*field); }};
}

const std::vector<Key>& keys() {
  static const std::vector<Key> k = {
      {"latent_dim", "latent dimension q (4 locomotion, 5 strikes)",
       [](const EmbedOptions& o) { return std::to_string(o.objective.latent_dim); },
       [](EmbedOptions& o, std::string_view v) {
         long long i = 0;
         return parse_int(v, i) && i >= 1 && i <= 16 && (o.objective.latent_dim = int(i), true);
       }},
      {"mirror", "add a mirrored copy of every clip",
       [](const EmbedOptions& o) { return std::string(o.dataset.mirror ? "true" : "false"); },
       [](EmbedOptions& o, std::string_view v) { return parse_bool(v, o.dataset.mirror); }},
      number_key("connectivity_weight", "w_c of the connectivity prior (0 disables it)",
                 &EmbedOptions::objective, &ObjectiveOptions::connectivity_weight),
      number_key("connectivity_power", "p of w = |xi - xj|^-p", &EmbedOptions::objective,
                 &ObjectiveOptions::connectivity_power),
      number_key("diffusion_rate", "beta of K_d = exp(beta H)", &EmbedOptions::objective,
                 &ObjectiveOptions::diffusion_rate),
      number_key("kd_clamp", "smallest K_d entry taken into the log", &EmbedOptions::objective,
                 &ObjectiveOptions::kd_clamp),
      number_key("distance_epsilon", "epsilon added to squared latent distances in w",
                 &EmbedOptions::objective, &ObjectiveOptions::distance_epsilon),
      number_key("neighbor_bonus", "weight factor on temporal neighbours' edges (1 = paper)",
                 &EmbedOptions::objective, &ObjectiveOptions::neighbor_bonus),
      {"scale_diffusion_with_n", "beta <- beta N / 400",
       [](const EmbedOptions& o) {
         return std::string(o.scale_diffusion_with_n ? "true" : "false");
       },
       [](EmbedOptions& o, std::string_view v) { return parse_bool(v, o.scale_diffusion_with_n); }},
      {"scale_weight_with_n", "w_c <- w_c 250000 / N^2",
       [](const EmbedOptions& o) { return std::string(o.scale_weight_with_n ? "true" : "false"); },
       [](EmbedOptions& o, std::string_view v) { return parse_bool(v, o.scale_weight_with_n); }},
      {"dynamics_gamma", "fixed dynamics kernel: variance,inverse_width,noise",
       [](const EmbedOptions& o) {
         return num(o.objective.dynamics_gamma[0]) + "," + num(o.objective.dynamics_gamma[1]) +
                "," + num(o.objective.dynamics_gamma[2]);
       },
       [](EmbedOptions& o, std::string_view v) {
         double g[3];
         for (int i = 0; i < 3; ++i) {
           const size_t c = v.find(',');
           if ((i < 2) != (c != std::string_view::npos)) return false;
           if (!parse_double(v.substr(0, c), g[i]) || !(g[i] > 0.0)) return false;
           v = i < 2 ? v.substr(c + 1) : std::string_view();
         }
         for (int i = 0; i < 3; ++i) o.objective.dynamics_gamma[i] = g[i];
         return true;
       }},
      {"dynamics_input", "previous_two ([x_t-1, x_t-2], Eq. 2) or previous_velocity",
       [](const EmbedOptions& o) {
         return std::string(o.objective.dynamics_input == DynamicsInput::kPreviousTwo
                                ? "previous_two"
                                : "previous_velocity");
       },
       [](EmbedOptions& o, std::string_view v) {
         if (v == "previous_two")
           return o.objective.dynamics_input = DynamicsInput::kPreviousTwo, true;
         if (v == "previous_velocity") {
           return o.objective.dynamics_input = DynamicsInput::kPreviousVelocity, true;
         }
         return false;
       }},
      {"velocity_term", "train the velocity GP",
       [](const EmbedOptions& o) {
         return std::string(o.objective.velocity_term ? "true" : "false");
       },
       [](EmbedOptions& o, std::string_view v) {
         return parse_bool(v, o.objective.velocity_term);
       }},
      {"dynamics_term", "train with the GPDM dynamics prior",
       [](const EmbedOptions& o) {
         return std::string(o.objective.dynamics_term ? "true" : "false");
       },
       [](EmbedOptions& o, std::string_view v) {
         return parse_bool(v, o.objective.dynamics_term);
       }},
      number_key("first_frames_variance",
                 "prior variance of each clip's first two frames (<=0: g1+g3)",
                 &EmbedOptions::objective, &ObjectiveOptions::first_frames_variance),
      {"iterations", "maximum L-BFGS iterations",
       [](const EmbedOptions& o) { return std::to_string(o.train.max_iterations); },
       [](EmbedOptions& o, std::string_view v) {
         long long i = 0;
         return parse_int(v, i) && i >= 0 && i <= 100000 && (o.train.max_iterations = int(i), true);
       }},
      number_key("gradient_tolerance", "stop at |g| <= tol max(1, |params|)", &EmbedOptions::train,
                 &TrainOptions::gradient_tolerance),
      number_key("function_tolerance", "stop at a relative change below this over 10 iterations",
                 &EmbedOptions::train, &TrainOptions::function_tolerance),
      number_key("max_seconds", "wall-time limit for training (0: none)", &EmbedOptions::train,
                 &TrainOptions::max_seconds),
      {"seed", "seed of the initial jitter",
       [](const EmbedOptions& o) { return std::to_string(o.init.seed); },
       [](EmbedOptions& o, std::string_view v) {
         long long i = 0;
         return parse_int(v, i) && i >= 0 && (o.init.seed = uint64_t(i), true);
       }},
      number_key("init_scale", "standard deviation of the first PCA latent dimension",
                 &EmbedOptions::init, &InitOptions::init_scale),
      number_key("init_jitter", "seeded initial jitter, relative to init_scale",
                 &EmbedOptions::init, &InitOptions::jitter),
      {"init_clip_centred", "PCA initialisation with each clip's mean pose removed",
       [](const EmbedOptions& o) { return std::string(o.init.clip_centred ? "true" : "false"); },
       [](EmbedOptions& o, std::string_view v) { return parse_bool(v, o.init.clip_centred); }},
      {"sample_rate", "resample clips to this rate (Hz)",
       [](const EmbedOptions& o) { return num(o.dataset.sample_rate); },
       [](EmbedOptions& o, std::string_view v) {
         double r = 0.0;
         return parse_double(v, r) && r > 0.0 && r <= 1000.0 &&
                (o.dataset.sample_rate = float(r), true);
       }},
      {"max_frames", "refuse datasets with more frames than this",
       [](const EmbedOptions& o) { return std::to_string(o.dataset.max_frames); },
       [](EmbedOptions& o, std::string_view v) {
         long long i = 0;
         return parse_int(v, i) && i >= 2 && i <= 20000 && (o.dataset.max_frames = int(i), true);
       }},
      {"sparse_points", "inducing points of the sparse pose predictor (0: none)",
       [](const EmbedOptions& o) { return std::to_string(o.sparse_points); },
       [](EmbedOptions& o, std::string_view v) {
         long long i = 0;
         return parse_int(v, i) && i >= 0 && i <= 4096 && (o.sparse_points = int(i), true);
       }},
      {"channel_epsilon", "pose (velocity) channels with a std (RMS) below this are not modelled",
       [](const EmbedOptions& o) { return num(o.channel_epsilon); },
       [](EmbedOptions& o, std::string_view v) {
         double e = 0.0;
         return parse_double(v, e) && e >= 0.0 && (o.channel_epsilon = e, true);
       }},
      {"threads", "training threads: 2 runs the connectivity term beside the GP terms, or 1",
       [](const EmbedOptions& o) { return std::to_string(o.objective.threads); },
       [](EmbedOptions& o, std::string_view v) {
         long long i = 0;
         return parse_int(v, i) && i >= 1 && i <= 2 && (o.objective.threads = int(i), true);
       }},
  };
  return k;
}

}  // namespace

std::vector<std::string> embed_option_keys() {
  std::vector<std::string> out;
  for (const Key& k : keys()) out.emplace_back(k.name);
  return out;
}

Result<void> apply_embed_preset(EmbedOptions& o, std::string_view preset) {
  if (preset == "locomotion") {
    o.objective.latent_dim = 4;
    o.dataset.mirror = true;
    o.init.clip_centred = true;  // docs/benchmarks.md, "Connectivity on a mirrored CMU walk"
  } else if (preset == "strikes") {
    o.objective.latent_dim = 5;
    o.dataset.mirror = false;
    o.init.clip_centred = false;
  } else {
    return make_error("latent options: unknown preset '" + std::string(preset) +
                      "' (expected locomotion or strikes)");
  }
  return {};
}

Result<void> set_embed_option(EmbedOptions& o, std::string_view key, std::string_view value) {
  for (const Key& k : keys()) {
    if (key != k.name) continue;
    EmbedOptions copy = o;
    if (!k.set(copy, value)) {
      return make_error("latent options: bad value '" + std::string(value) + "' for " +
                        std::string(key) + " (" + k.help + ")");
    }
    if (auto v = copy.objective.validate(); !v) return v.error();
    o = copy;
    return {};
  }
  return make_error("latent options: unknown key '" + std::string(key) + "'");
}

std::string embed_option_help() {
  const EmbedOptions defaults;
  std::string out;
  for (const Key& k : keys()) {
    out += std::string(k.name) + " (" + k.show(defaults) + "): " + k.help + "\n";
  }
  return out;
}

Result<Embedding> embed(const Skeleton& skeleton, std::string skeleton_name,
                        std::span<const Clip> clips, const EmbedOptions& options) {
  Embedding e;
  auto ds = build_dataset(skeleton, clips, options.dataset);
  if (!ds) return ds.error();
  e.dataset = std::move(*ds);
  const Dataset& d = e.dataset;
  const int n = d.frame_count;

  // Modelled channels and the centred data.
  ObjectiveData od;
  od.frame_count = n;
  for (const DatasetClip& c : d.clips) od.segments.push_back({c.start, c.count});
  std::vector<double> mean(static_cast<size_t>(d.pose_dim), 0.0);
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < d.pose_dim; ++c) mean[size_t(c)] += d.pose[size_t(i * d.pose_dim + c)] / n;
  }
  for (int c = 0; c < d.pose_dim; ++c) {
    double var = 0.0;
    for (int i = 0; i < n; ++i) {
      const double v = d.pose[size_t(i * d.pose_dim + c)] - mean[size_t(c)];
      var += v * v / n;
    }
    if (std::sqrt(var) > options.channel_epsilon) e.pose_channels.push_back(c);
  }
  if (e.pose_channels.empty()) return make_error("latent embed: every pose channel is constant");
  const int rows = od.velocity_rows();
  for (int c = 0; c < d.velocity_dim; ++c) {
    double ms = 0.0;
    for (int r = 0; r < rows; ++r) {
      const double v = d.velocity[size_t(r * d.velocity_dim + c)];
      ms += v * v / std::max(rows, 1);
    }
    if (rows > 0 && std::sqrt(ms) > options.channel_epsilon) e.velocity_channels.push_back(c);
  }
  od.pose_dim = static_cast<int>(e.pose_channels.size());
  od.velocity_dim = static_cast<int>(e.velocity_channels.size());
  for (int i = 0; i < n; ++i) {
    for (int c : e.pose_channels) {
      od.pose.push_back(d.pose[size_t(i * d.pose_dim + c)] - mean[size_t(c)]);
    }
  }
  for (int r = 0; r < rows; ++r) {
    for (int c : e.velocity_channels)
      od.velocity.push_back(d.velocity[size_t(r * d.velocity_dim + c)]);
  }

  e.objective = options.objective;
  if (options.scale_diffusion_with_n) e.objective.diffusion_rate *= n / 400.0;
  if (options.scale_weight_with_n) {
    e.objective.connectivity_weight *= 250000.0 / (static_cast<double>(n) * n);
  }
  if (od.velocity_dim == 0) e.objective.velocity_term = false;
  auto objective = Objective::create(std::move(od), e.objective);
  if (!objective) return objective.error();
  auto trained = train(*objective, initial_parameters(*objective, options.init), options.train);
  if (!trained) return trained.error();
  e.train = std::move(*trained);
  e.connectivity = objective->connectivity_stats(e.train.params);

  const auto t0 = std::chrono::steady_clock::now();
  auto desc = build_model_desc(d, e.pose_channels, e.velocity_channels, e.objective, e.train.params,
                               options.sparse_points, std::move(skeleton_name));
  if (!desc) return desc.error();
  e.model = std::move(*desc);
  e.precompute_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      out += b;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string jnum(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

std::string terms_json(const TermValues& t) {
  return "{\"pose\": " + jnum(t.pose) + ", \"velocity\": " + jnum(t.velocity) +
         ", \"dynamics\": " + jnum(t.dynamics) + ", \"connectivity\": " + jnum(t.connectivity) +
         ", \"hyper_prior\": " + jnum(t.hyper_prior) + ", \"total\": " + jnum(t.total()) + "}";
}

}  // namespace

std::string embedding_report_json(const Embedding& e) {
  const auto& m = e.model;
  const auto& o = e.objective;
  const auto& c = e.connectivity;
  std::ostringstream s;
  s << "{\n  \"frames\": " << e.dataset.frame_count << ",\n  \"clips\": [";
  for (size_t i = 0; i < e.dataset.clips.size(); ++i) {
    const DatasetClip& dc = e.dataset.clips[i];
    s << (i ? ", " : "") << "{\"name\": " << json_string(dc.name) << ", \"start\": " << dc.start
      << ", \"frames\": " << dc.count << ", \"mirrored\": " << (dc.mirrored ? "true" : "false")
      << "}";
  }
  s << "],\n  \"latent_dim\": " << o.latent_dim
    << ",\n  \"pose_channels\": " << e.pose_channels.size()
    << ",\n  \"velocity_channels\": " << e.velocity_channels.size()
    << ",\n  \"options\": {\"connectivity_weight\": " << jnum(o.connectivity_weight)
    << ", \"connectivity_power\": " << jnum(o.connectivity_power)
    << ", \"diffusion_rate\": " << jnum(o.diffusion_rate) << ", \"kd_clamp\": " << jnum(o.kd_clamp)
    << ", \"neighbor_bonus\": " << jnum(o.neighbor_bonus) << ", \"dynamics_gamma\": ["
    << jnum(o.dynamics_gamma[0]) << ", " << jnum(o.dynamics_gamma[1]) << ", "
    << jnum(o.dynamics_gamma[2]) << "], \"velocity_term\": " << (o.velocity_term ? "true" : "false")
    << ", \"dynamics_term\": " << (o.dynamics_term ? "true" : "false") << "}"
    << ",\n  \"objective_initial\": " << terms_json(e.train.initial_terms)
    << ",\n  \"objective_final\": " << terms_json(e.train.final_terms)
    << ",\n  \"iterations\": " << e.train.iterations
    << ",\n  \"evaluations\": " << e.train.evaluations
    << ",\n  \"train_seconds\": " << jnum(e.train.seconds)
    << ",\n  \"precompute_seconds\": " << jnum(e.precompute_seconds)
    << ",\n  \"stop_reason\": " << json_string(e.train.stop_reason)
    << ",\n  \"hyperparameters\": {\"alpha\": [" << jnum(m.alpha[0]) << ", " << jnum(m.alpha[1])
    << ", " << jnum(m.alpha[2]) << "], \"beta\": [" << jnum(m.beta[0]) << ", " << jnum(m.beta[1])
    << ", " << jnum(m.beta[2]) << ", " << jnum(m.beta[3]) << "], \"mu_sigma\": " << jnum(m.mu_sigma)
    << "}"
    << ",\n  \"connectivity\": {\"kd_min\": " << jnum(c.min)
    << ", \"kd_softmin\": " << jnum(c.softmin) << ", \"kd_mean\": " << jnum(c.mean)
    << ", \"kd_mean_temporal_neighbors\": " << jnum(c.mean_temporal_neighbors)
    << ", \"kd_mean_between_clips\": " << jnum(c.mean_between_segments)
    << ", \"cross_nearest_fraction\": " << jnum(c.cross_nearest_fraction)
    << ", \"cross_gap_min_steps\": " << jnum(c.cross_gap_min)
    << ", \"cross_gap_mean_steps\": " << jnum(c.cross_gap_mean)
    << ", \"pose_cross_nearest_fraction\": " << jnum(c.pose_cross_nearest_fraction)
    << ", \"pose_cross_gap_min_steps\": " << jnum(c.pose_cross_gap_min)
    << ", \"significant_eigenvalues\": " << c.significant_eigenvalues
    << ", \"eigendecomposition_seconds\": " << jnum(c.eigendecomposition_seconds) << "}"
    << ",\n  \"history\": [";
  for (size_t i = 0; i < e.train.history.size(); ++i) {
    s << (i ? ", " : "") << jnum(e.train.history[i]);
  }
  s << "]\n}\n";
  return s.str();
}

}  // namespace anima::bake::latent
