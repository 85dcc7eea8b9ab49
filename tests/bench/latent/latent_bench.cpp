// anima-latent-bench: the latent model's measurements (docs/benchmarks.md, "Latent model").
//
//   anima-latent-bench train PACK --clips a,b,... [--preset P] [--set key=value]... [--out M.anpk]
//   anima-latent-bench cmu DIR --set-name 10s|30s|60s|fig7 [--wc W] [--iterations N]
//                          [--max-seconds S] [--out M.anpk]
//   anima-latent-bench predict [--sizes 100,200,...] [--calls N]
//   anima-latent-bench sparse MODEL.anpk [--points 16,32,64,128]
//
// train / cmu print one line per run: frames, iterations, evaluations, wall and CPU seconds
// (CPU counts both threads), seconds per evaluation, the eigendecomposition's share, the stop
// reason and the K_d statistics. predict times every per-call function on models of N frames
// (PCA-initialised, untrained: the per-call cost depends only on the sizes). sparse compares the
// sparse predictor with the exact one on a trained model at points between training frames.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <utility>
#include <vector>

#include "anima/bake/import.h"
#include "anima/bake/latent/embed.h"
#include "anima/bake/latent/train.h"
#include "anima/bake/pack_writer.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "anima/latent/model.h"
#include "anima/latent/pose_vector.h"
#include "anima/latent/predict.h"

using namespace anima;
namespace bl = anima::bake::latent;
namespace al = anima::latent;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at <= s.size()) {
    const size_t c = s.find(',', at);
    const std::string item = s.substr(at, c == std::string::npos ? std::string::npos : c - at);
    if (!item.empty()) out.push_back(item);
    if (c == std::string::npos) break;
    at = c + 1;
  }
  return out;
}

struct Args {
  std::vector<std::string> positional;
  std::vector<std::pair<std::string, std::string>> flags;
  std::string get(const std::string& k, const std::string& def = "") const {
    for (const auto& f : flags) {
      if (f.first == k) return f.second;
    }
    return def;
  }
  std::vector<std::string> all(const std::string& k) const {
    std::vector<std::string> out;
    for (const auto& f : flags) {
      if (f.first == k) out.push_back(f.second);
    }
    return out;
  }
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 2; i < argc; ++i) {
    std::string s = argv[i];
    if (s.rfind("--", 0) == 0 && i + 1 < argc) {
      a.flags.emplace_back(s.substr(2), argv[++i]);
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

[[noreturn]] void die(const std::string& m) {
  std::fprintf(stderr, "anima-latent-bench: %s\n", m.c_str());
  std::exit(1);
}

// Reconstruction of the training data by the trained model, in units of each modelled
// channel's standard deviation (RMS over channels and frames): at the training points, and at
// the latent midpoint of every consecutive frame pair against the average of the two poses,
// beside the RMS half-step between those poses (what a nearest-frame lookup would miss). A
// jagged or folded embedding shows as a midpoint error near or above the half-step.
struct Reconstruction {
  double at_points = 0.0;
  double at_midpoints = 0.0;
  double half_step = 0.0;
};

Reconstruction reconstruction(const bl::Embedding& e) {
  auto m = al::LatentModel::create(e.model);
  if (!m) die(m.error().message);
  al::LatentWorkspace ws(*m);
  const bl::Dataset& d = e.dataset;
  const int q = m->latent_dim(), dim = d.pose_dim, n = d.frame_count;
  std::vector<double> sd(size_t(dim), 0.0), mean(size_t(dim), 0.0);
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < dim; ++c) mean[size_t(c)] += d.pose[size_t(i * dim + c)] / n;
  }
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < dim; ++c) {
      const double v = d.pose[size_t(i * dim + c)] - mean[size_t(c)];
      sd[size_t(c)] += v * v / n;
    }
  }
  for (double& v : sd) v = std::sqrt(v);
  std::vector<float> x(static_cast<size_t>(q)), y(static_cast<size_t>(dim));
  Reconstruction r;
  double sum_p = 0.0, sum_m = 0.0, sum_h = 0.0;
  long count_p = 0, count_m = 0;
  for (const bl::DatasetClip& c : d.clips) {
    for (int t = c.start; t < c.start + c.count; ++t) {
      const auto p0 = m->latent_point(t);
      for (int k = 0; k < q; ++k) x[size_t(k)] = static_cast<float>(p0[size_t(k)]);
      al::latent_pose_mean(*m, x, ws, y);
      for (int ch : e.pose_channels) {
        const double z = (y[size_t(ch)] - d.pose[size_t(t * dim + ch)]) / sd[size_t(ch)];
        sum_p += z * z;
        ++count_p;
      }
      if (t + 1 >= c.start + c.count) continue;
      const auto p1 = m->latent_point(t + 1);
      for (int k = 0; k < q; ++k)
        x[size_t(k)] = static_cast<float>(0.5 * (p0[size_t(k)] + p1[size_t(k)]));
      al::latent_pose_mean(*m, x, ws, y);
      for (int ch : e.pose_channels) {
        const double a = d.pose[size_t(t * dim + ch)], b = d.pose[size_t((t + 1) * dim + ch)];
        const double z = (y[size_t(ch)] - 0.5 * (a + b)) / sd[size_t(ch)];
        const double h = 0.5 * (b - a) / sd[size_t(ch)];
        sum_m += z * z;
        sum_h += h * h;
        ++count_m;
      }
    }
  }
  r.at_points = std::sqrt(sum_p / std::max(count_p, 1L));
  r.at_midpoints = std::sqrt(sum_m / std::max(count_m, 1L));
  r.half_step = std::sqrt(sum_h / std::max(count_m, 1L));
  return r;
}

void report_run(const char* label, const Skeleton& skeleton, const std::string& skeleton_name,
                const std::vector<Clip>& clips, bl::EmbedOptions o, const std::string& out) {
  const auto t0 = Clock::now();
  const std::clock_t c0 = std::clock();
  auto e = bl::embed(skeleton, skeleton_name, clips, o);
  const double wall = seconds_since(t0);
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  if (!e) die(e.error().message);
  const auto& c = e->connectivity;
  const Reconstruction rec = reconstruction(*e);
  std::printf(
      "%s: frames %d q %d | iterations %d evaluations %d | wall %.1f s cpu %.1f s | "
      "%.3f s/eval wall %.3f cpu, eig %.3f s | stop: %s | log posterior %.6g -> %.6g | K_d min %.3g "
      "softmin %.3g mean %.3g neighbours %.3g between clips %.3g | reconstruction (channel "
      "std) at frames %.2g, at midpoints %.3f vs half-step %.3f\n",
      label, e->dataset.frame_count, e->objective.latent_dim, e->train.iterations,
      e->train.evaluations, wall, cpu, e->train.seconds / std::max(1, e->train.evaluations),
      e->train.cpu_seconds / std::max(1, e->train.evaluations),
      c.eigendecomposition_seconds, e->train.stop_reason.c_str(), e->train.initial_terms.total(),
      e->train.final_terms.total(), c.min, c.softmin, c.mean, c.mean_temporal_neighbors,
      c.mean_between_segments, rec.at_points, rec.at_midpoints, rec.half_step);
  std::fflush(stdout);
  if (!out.empty()) {
    bake::PackWriter w;
    if (!w.add_skeleton(skeleton_name, skeleton).ok()) die("skeleton section");
    if (!bl::add_latent_model(w, "model", e->model).ok()) die("model section");
    if (auto r = w.write_file(out); !r) die(r.error().message);
    const std::string json = bl::embedding_report_json(*e);
    std::vector<std::byte> b(json.size());
    for (size_t i = 0; i < json.size(); ++i) b[i] = std::byte(static_cast<unsigned char>(json[i]));
    if (auto r = bake::write_file_atomic(out + ".json", b); !r) die(r.error().message);
  }
}

bl::EmbedOptions options_from(const Args& a) {
  bl::EmbedOptions o;
  if (const std::string p = a.get("preset"); !p.empty()) {
    if (auto r = bl::apply_embed_preset(o, p); !r) die(r.error().message);
  }
  for (const std::string& kv : a.all("set")) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) die("--set expects key=value");
    if (auto r = bl::set_embed_option(o, kv.substr(0, eq), kv.substr(eq + 1)); !r) {
      die(r.error().message);
    }
  }
  if (const std::string v = a.get("wc"); !v.empty()) {
    if (auto r = bl::set_embed_option(o, "connectivity_weight", v); !r) die(r.error().message);
  }
  if (const std::string v = a.get("iterations"); !v.empty()) {
    if (auto r = bl::set_embed_option(o, "iterations", v); !r) die(r.error().message);
  }
  if (const std::string v = a.get("max-seconds"); !v.empty()) {
    if (auto r = bl::set_embed_option(o, "max_seconds", v); !r) die(r.error().message);
  }
  return o;
}

int cmd_train(const Args& a) {
  if (a.positional.empty()) die("train PACK --clips a,b,...");
  auto bytes = read_file_bytes(a.positional[0]);
  if (!bytes) die(bytes.error().message);
  auto asset = bake::unpack_asset(*bytes, a.positional[0]);
  if (!asset) die(asset.error().message);
  std::vector<Clip> clips;
  for (const std::string& name : split(a.get("clips"))) {
    bool found = false;
    for (const Clip& c : asset->clips) {
      if (c.name() == name) {
        clips.push_back(c);
        found = true;
      }
    }
    if (!found) die("no clip named " + name);
  }
  if (clips.empty()) clips = asset->clips;
  report_run(a.get("label", "train").c_str(), asset->skeleton, "skeleton", clips, options_from(a),
             a.get("out"));
  return 0;
}

// One CMU clip without the converter's T-pose frame 0, cut to `seconds` (0: whole clip).
Clip cmu_clip(const std::string& dir, const std::string& file, double seconds, Skeleton& skel) {
  bake::ImportOptions io;
  io.unit_scale = 0.056444f;
  auto asset = bake::import_file(dir + "/" + file, io);
  if (!asset) die(asset.error().message);
  skel = asset->skeleton;
  const Clip& c = asset->clips.at(0);
  const int j = c.joint_count();
  int last = c.frame_count() - 1;
  if (seconds > 0.0)
    last = std::min(last, 1 + static_cast<int>(std::lround(seconds * c.sample_rate())));
  std::vector<Transform> frames(c.frames().begin() + j, c.frames().begin() + (last + 1) * j);
  auto r = Clip::create(file.substr(0, file.size() - 4), c.sample_rate(), j, std::move(frames));
  if (!r) die(r.error().message);
  return *r;
}

int cmd_cmu(const Args& a) {
  if (a.positional.empty()) die("cmu DIR --set-name 10s|30s|60s|fig7");
  const std::string dir = a.positional[0];
  const std::string set = a.get("set-name", "30s");
  struct Part {
    const char* file;
    double seconds;
  };
  std::vector<Part> parts;
  if (set == "10s") {
    parts = {{"cmu_09_12_navigate_walk_fwd_back_sideways.bvh", 10.0}};
  } else if (set == "30s") {
    parts = {{"cmu_02_05_punch_strike.bvh", 0.0}, {"cmu_02_07_swordplay.bvh", 14.6}};
  } else if (set == "60s") {
    parts = {{"cmu_01_01_forward_jumps_turn_around.bvh", 0.0},
             {"cmu_01_02_playground_climb.bvh", 36.1}};
  } else if (set == "fig7") {
    parts = {{"cmu_02_05_punch_strike.bvh", 10.0}, {"cmu_02_07_swordplay.bvh", 10.0}};
  } else {
    die("unknown --set-name " + set);
  }
  Skeleton skel;
  std::vector<Clip> clips;
  for (const Part& p : parts) clips.push_back(cmu_clip(dir, p.file, p.seconds, skel));
  bl::EmbedOptions o = options_from(a);
  if (a.get("preset").empty()) {
    if (auto r = bl::apply_embed_preset(o, set == "10s" ? "locomotion" : "strikes"); !r) {
      die(r.error().message);
    }
    o.dataset.mirror = false;  // sizes are reported as measured, without mirrored copies
    for (const std::string& kv : a.all("set")) {  // --set wins over the preset
      const size_t eq = kv.find('=');
      (void)bl::set_embed_option(o, kv.substr(0, eq), kv.substr(eq + 1));
    }
    if (const std::string v = a.get("wc"); !v.empty()) {
      (void)bl::set_embed_option(o, "connectivity_weight", v);
    }
  }
  report_run(("cmu " + set).c_str(), skel, "cmu", clips, o, a.get("out"));
  return 0;
}

// Microseconds per call: the fastest of 7 batches, so other processes' load inflates it less.
template <class F>
double time_per_call(int calls, F&& f) {
  double best = 1e300;
  for (int batch = 0; batch < 7; ++batch) {
    const auto t0 = Clock::now();
    for (int i = 0; i < calls; ++i) f(batch * calls + i);
    best = std::min(best, seconds_since(t0) / calls * 1e6);
  }
  return best;
}

int cmd_predict(const Args& a) {
  const std::vector<std::string> sizes = split(a.get("sizes", "100,200,400,800,1600"));
  const int calls = std::atoi(a.get("calls", "200").c_str());
  // A 23-joint synthetic skeleton so the pose and velocity vectors have realistic sizes.
  std::vector<std::string> names;
  std::vector<int16_t> parents;
  for (int j = 0; j < 23; ++j) {
    std::string name = "j";  // (not "j" + to_string: GCC 12 warns falsely, -Wrestrict)
    name += std::to_string(j);
    names.push_back(std::move(name));
    parents.push_back(static_cast<int16_t>(j - 1));
  }
  auto skel = Skeleton::create(names, parents, std::vector<Transform>(23));
  if (!skel) die(skel.error().message);
  std::printf(
      "frames | pose mean | pose var | velocity root | velocity all+var | dynamics+var | "
      "conditional | invert | sparse m=64 mean+var (microseconds per call)\n");
  for (const std::string& s : sizes) {
    const int n = std::atoi(s.c_str());
    std::vector<Transform> f(static_cast<size_t>(n) * 23);
    for (int t = 0; t < n; ++t) {
      for (int j = 0; j < 23; ++j) {
        const float a1 = 0.2f * t + 0.7f * j, a2 = 0.13f * t - 0.3f * j;
        f[size_t(t * 23 + j)].rotation = glm::normalize(
            glm::quat(1.0f, 0.3f * std::sin(a1), 0.2f * std::cos(a2), 0.1f * std::sin(a1 + a2)));
      }
      f[size_t(t * 23)].translation = glm::vec3(0.02f * t, 1.0f + 0.05f * std::sin(0.3f * t), 0.0f);
    }
    auto clip = Clip::create("synthetic", 30.0f, 23, std::move(f));
    if (!clip) die(clip.error().message);
    bl::EmbedOptions o;
    o.train.max_iterations = 0;
    o.dataset.max_frames = 20000;
    auto e = bl::embed(*skel, "s", std::vector<Clip>{*clip}, o);
    if (!e) die(e.error().message);
    auto m = al::LatentModel::create(e->model);
    if (!m) die(m.error().message);
    al::LatentWorkspace ws(*m);
    const int q = m->latent_dim();
    std::vector<float> x(q), xp(q), xd(q), y(m->pose_dim()), yp(m->pose_dim()),
        v(m->velocity_dim()), xn(q);
    auto at = [&](int i, std::vector<float>& out, float shift) {
      const auto p = m->latent_point((i * 7) % n);
      for (int k = 0; k < q; ++k) out[size_t(k)] = static_cast<float>(p[size_t(k)]) + shift;
    };
    double sink = 0.0;
    const double t_mean = time_per_call(calls, [&](int i) {
      at(i, x, 0.01f);
      al::latent_pose_mean(*m, x, ws, y);
      sink += y[0];
    });
    const double t_var = time_per_call(calls, [&](int i) {
      at(i, x, 0.01f);
      sink += al::latent_pose_variance(*m, x, ws);
    });
    const double t_vel = time_per_call(calls, [&](int i) {
      at(i, x, 0.01f);
      at(i + 1, xd, -0.01f);
      sink += al::latent_velocity(*m, x, xd, ws, v, al::kRootVelocityChannels);
    });
    const double t_vel_all = time_per_call(calls, [&](int i) {
      at(i, x, 0.01f);
      at(i + 1, xd, -0.01f);
      sink += al::latent_velocity(*m, x, xd, ws, v, -1, true);
    });
    const double t_dyn = time_per_call(calls, [&](int i) {
      at(i, x, 0.01f);
      at(i + 1, xp, 0.0f);
      sink += al::latent_dynamics(*m, x, xp, ws, xn);
    });
    al::latent_pose_mean(*m, x, ws, yp);
    const double t_cond = time_per_call(calls, [&](int i) {
      at(i, x, 0.01f);
      at(i + 1, xp, 0.0f);
      sink += al::latent_pose_conditional(*m, x, xp, yp, ws, y);
    });
    const double t_inv = time_per_call(std::max(1, calls / 20), [&](int i) {
      at(i, x, 0.02f);
      al::latent_pose_mean(*m, x, ws, yp);
      sink += al::latent_invert(*m, yp, ws, xn).objective;
    });
    const double t_sparse = time_per_call(calls, [&](int i) {
      at(i, x, 0.01f);
      sink += al::latent_pose_sparse(*m, x, ws, y, true);
    });
    std::printf("%6d | %9.1f | %8.1f | %13.1f | %16.1f | %12.1f | %11.1f | %6.0f | %8.1f   (%g)\n",
                n, t_mean, t_var, t_vel, t_vel_all, t_dyn, t_cond, t_inv, t_sparse, sink * 0.0);
    std::fflush(stdout);
  }
  return 0;
}

int cmd_sparse(const Args& a) {
  if (a.positional.empty()) die("sparse MODEL.anpk [--points 16,32,64,128]");
  auto bytes = read_file_bytes(a.positional[0]);
  if (!bytes) die(bytes.error().message);
  auto pack = Pack::open(*bytes);
  if (!pack) die(pack.error().message);
  auto base = al::read_latent_model(*pack);
  if (!base) die(base.error().message);
  const int n = base->frame_count(), q = base->latent_dim();
  std::printf("model %s: %d frames, q %d\n", a.positional[0].c_str(), n, q);
  std::printf(
      "m | mean abs error / channel spread | max abs error | variance rel. error | "
      "exact us/call | sparse us/call\n");
  for (const std::string& s : split(a.get("points", "16,32,64,128,256"))) {
    const int m = std::atoi(s.c_str());
    // Rebuild the sparse block for m points with the bake-side code. The model does not store
    // the training poses, so the exact predictor's reconstructions at the training points stand
    // in for them: this compares the sparse predictor with the exact one, not with the data.
    al::LatentModelDesc d = base->desc();
    std::vector<double> Y(static_cast<size_t>(n) * d.pose_mean.size());
    al::LatentWorkspace ws0(*base);
    std::vector<float> y(d.pose_mean.size()), x(q);
    for (int i = 0; i < n; ++i) {
      const auto p = base->latent_point(i);
      for (int k = 0; k < q; ++k) x[size_t(k)] = static_cast<float>(p[size_t(k)]);
      al::latent_pose_mean(*base, x, ws0, y);
      for (size_t c = 0; c < y.size(); ++c) Y[size_t(i) * y.size() + c] = y[c];
    }
    bl::Dataset ds;
    ds.joint_count = d.joint_count;
    ds.frame_count = n;
    ds.pose_dim = static_cast<int>(d.pose_mean.size());
    ds.velocity_dim = al::velocity_vector_size(d.joint_count);
    ds.pose = Y;
    for (const auto& c : d.clips) ds.clips.push_back({c.name, c.start, c.count, c.mirrored});
    std::vector<int> pc(d.pose_channels.begin(), d.pose_channels.end());
    std::vector<double> params(d.x);
    for (double v : d.alpha) params.push_back(std::log(v));
    for (double v : d.beta) params.push_back(std::log(v));
    for (double w : d.pose_scale) params.push_back(std::log(w));
    bl::ObjectiveOptions oo;
    oo.latent_dim = q;
    oo.velocity_term = false;
    oo.dynamics_term = false;
    auto sd = bl::build_model_desc(ds, pc, {}, oo, params, m, "s");
    if (!sd) die(sd.error().message);
    d.sparse_points = sd->sparse_points;
    d.sparse_weights = sd->sparse_weights;
    d.sparse_vinv = sd->sparse_vinv;
    auto model = al::LatentModel::create(d);
    if (!model) die(model.error().message);
    al::LatentWorkspace ws(*model);
    std::vector<float> ye(y.size()), ys(y.size());
    double err = 0.0, max_err = 0.0, spread = 0.0, var_err = 0.0;
    int count = 0;
    for (int i = 0; i + 1 < n; i += 3) {
      const auto p0 = model->latent_point(i), p1 = model->latent_point(i + 1);
      for (int k = 0; k < q; ++k)
        x[size_t(k)] = static_cast<float>(0.5 * (p0[size_t(k)] + p1[size_t(k)]));
      al::latent_pose_mean(*model, x, ws, ye);
      const double ve = al::latent_pose_variance(*model, x, ws);
      const double vs = al::latent_pose_sparse(*model, x, ws, ys, true);
      for (size_t c : std::vector<size_t>(pc.begin(), pc.end())) {
        const double e = std::abs(ye[c] - ys[c]);
        err += e;
        max_err = std::max(max_err, e);
        spread += std::abs(ye[c] - d.pose_mean[c]);
      }
      var_err += std::abs(vs - ve) / std::max(ve, 1e-12);
      ++count;
    }
    const int calls = 300;
    double sink = 0.0;
    const double te = time_per_call(calls, [&](int i) {
      const auto p = model->latent_point(i % n);
      for (int k = 0; k < q; ++k) x[size_t(k)] = static_cast<float>(p[size_t(k)]) + 0.001f;
      al::latent_pose_mean(*model, x, ws, ye);
      sink += al::latent_pose_variance(*model, x, ws);
    });
    const double ts = time_per_call(calls, [&](int i) {
      const auto p = model->latent_point(i % n);
      for (int k = 0; k < q; ++k) x[size_t(k)] = static_cast<float>(p[size_t(k)]) + 0.001f;
      sink += al::latent_pose_sparse(*model, x, ws, ys, true);
    });
    std::printf("%4d | %.4f | %.4f | %.3f | %.1f | %.1f (%g)\n", m, err / std::max(spread, 1e-12),
                max_err, var_err / std::max(count, 1), te, ts, sink * 0.0);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2)
    die("usage: anima-latent-bench train|cmu|predict|sparse ... (see the source header)");
  anima::bake::latent::retain_freed_memory();
  const std::string cmd = argv[1];
  const Args a = parse(argc, argv);
  if (cmd == "train") return cmd_train(a);
  if (cmd == "cmu") return cmd_cmu(a);
  if (cmd == "predict") return cmd_predict(a);
  if (cmd == "sparse") return cmd_sparse(a);
  die("unknown command " + cmd);
}
