// anima-segments-bench [--out DIR]: the measurements of docs/segments.md on one core.
//   1. held-out walks: end-effector error of the interpreted motion against the real one
//   2. DP throughput at the paper's walk size (70 segments, 10 Hz, +-0.2 s, 57 s input): exact,
//      beam, refinement, assembly; linearity in input length; beam width vs score gap/agreement;
//      streaming cost per frame
//   3. salsa: database from takes 01-03 (+ mirrors), synthetic followers for takes 04 and 12
//      (per-segment error, step kinds right); throughput at the paper's dance size (168
//      segments, 7.5 Hz, +-0.15 s, 150 s input)
// --out DIR writes the assembled held-out motions as .glb for motion_stats.py (foot skate), each
// also after the foot cleanup (NAME_cleaned.glb).
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "anima/bake/import.h"
#include "anima/bake/segments/build.h"
#include "anima/bake/segments/evaluate.h"
#include "anima/constraints/foot_cleanup.h"
#include "anima/segments/interpret.h"
#include "anima/segments/stream.h"

using namespace anima;
namespace bs = anima::bake::segments;
namespace sg = anima::segments;
// Thread CPU time: the build machine is shared, and wall time would count other processes' turns.
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  }
};

namespace {

std::string g_data = std::string(ANIMA_BENCH_SHARED_DIR) + "/motiondata";
std::string g_out;

double seconds_since(double t) { return Clock::now() - t; }

struct Loaded {
  Skeleton skeleton;
  Clip clip;
};

Loaded load(const std::string& rel, float scale, int trim) {
  auto a = bake::import_file(g_data + "/" + rel, scale);
  if (!a || a->clips.empty()) {
    std::fprintf(stderr, "anima-segments-bench: %s: %s\n", rel.c_str(), a ? "no motion" : a.error().message.c_str());
    std::exit(1);
  }
  return {a->skeleton, bs::prepare_clip(a->clips[0], 30.0f, trim)};
}

template <class T>
T need(Result<T> r, const char* what) {
  if (!r) {
    std::fprintf(stderr, "anima-segments-bench: %s: %s\n", what, r.error().message.c_str());
    std::exit(1);
  }
  return std::move(*r);
}

// Best of `reps` wall times of f().
template <class F>
double best_time(int reps, F&& f) {
  double best = 1e30;
  for (int i = 0; i < reps; ++i) {
    const auto t = Clock::now();
    f();
    best = std::min(best, seconds_since(t));
  }
  return best;
}

// A performed walk: 1.0-1.5 m/s, heading drifting and turning at random (seed fixed), 30 Hz.
std::vector<float> random_path_control(float seconds, float separation, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const int n = int(seconds * 30.0f) + 1;
  std::vector<float> pts(size_t(n) * 2);
  float x = 0, z = 0, yaw = 0, speed = 1.25f, turn = 0;
  for (int f = 0; f < n; ++f) {
    if (f % 45 == 0) turn = 0.6f * u(rng), speed = std::clamp(speed + 0.2f * u(rng), 1.0f, 1.5f);
    yaw += turn / 30.0f;
    x += std::sin(yaw) * speed / 30.0f;
    z += std::cos(yaw) * speed / 30.0f;
    pts[size_t(2 * f)] = x, pts[size_t(2 * f + 1)] = z;
  }
  std::vector<float> c(size_t(n) * 6);
  sg::control_from_path(pts, separation, c);
  return c;
}

std::vector<float> downsample(const std::vector<float>& full, int points, float from, float to, int& frames) {
  const int n = int(full.size() / size_t(points * 3));
  frames = int(std::lround((n - 1) * double(to) / from)) + 1;
  std::vector<float> out(size_t(frames) * points * 3);
  sg::resample_cloud(full.data(), n, points, frames, out.data());
  return out;
}

// Fraction of input frames whose covering segment id agrees.
double agreement(const sg::Interpretation& a, const sg::Interpretation& b) {
  const int T = a.segments.back().end;
  std::vector<int> sa(size_t(T + 1)), sb(size_t(T + 1));
  for (const auto& p : a.segments) for (int f = p.start; f <= p.end; ++f) sa[size_t(f)] = p.segment;
  for (const auto& p : b.segments) for (int f = p.start; f <= p.end && f <= T; ++f) sb[size_t(f)] = p.segment;
  int same = 0;
  for (int f = 0; f <= T; ++f) same += sa[size_t(f)] == sb[size_t(f)];
  return double(same) / (T + 1);
}

// Eq. 5 of a placement sequence over `input` (to compare the streaming answer with the exact one).
double score_of(const sg::Interpreter& in, const std::vector<float>& input, const sg::Interpretation& r, float k) {
  double total = 0.0;
  float prev_tail[3 * sg::kMaxPoints];
  for (size_t i = 0; i < r.segments.size(); ++i) {
    const sg::Placement& p = r.segments[i];
    const int pair = in.find_pair(p.segment, p.end - p.start);
    if (pair < 0) return -1.0;
    sg::GroundTransform m;
    total += in.window(pair, input.data(), p.start, &m);
    float head[3 * sg::kMaxPoints], tail[3 * sg::kMaxPoints];
    for (int j = 0; j < in.target_points(); ++j) {
      const float* h = in.head(pair) + 3 * j;
      const float* e = in.tail(pair) + 3 * j;
      const glm::vec3 a = m.apply({h[0], h[1], h[2]}), b = m.apply({e[0], e[1], e[2]});
      head[3 * j] = a.x, head[3 * j + 1] = a.y, head[3 * j + 2] = a.z;
      tail[3 * j] = b.x, tail[3 * j + 1] = b.y, tail[3 * j + 2] = b.z;
    }
    if (i > 0) total += k * sg::continuity(prev_tail, head, in.target_points());
    std::copy_n(tail, 3 * in.target_points(), prev_tail);
  }
  return total;
}

void throughput(const char* label, const sg::SegmentDatabase& db, const std::vector<float>& control_full,
                float rate, float stretch, float k, const std::vector<float>& beams, bool linearity) {
  const int cp = db.control_points;
  int T = 0;
  const auto low = downsample(control_full, cp, db.sample_rate, rate, T);
  auto coarse = need(sg::Interpreter::create(db, rate, stretch), "interpreter");
  auto full = need(sg::Interpreter::create(db, db.sample_rate, stretch), "interpreter");
  const double input_s = (T - 1) / double(rate);
  sg::SolveOptions exact_o;
  exact_o.continuity_weight = k;
  sg::Interpretation exact;
  const double t_exact = best_time(3, [&] { exact = need(sg::interpret(coarse, low, T, exact_o), "solve"); });
  const int Tf = int(control_full.size() / size_t(cp * 3));
  sg::Interpretation refined;
  const double t_refine = best_time(3, [&] { refined = need(sg::refine(full, exact, control_full, Tf, exact_o), "refine"); });
  std::printf("\n%s: %zu segments, P = %d legal (segment, duration) pairs at %.3g Hz (+-%.2f s), "
              "T = %d frames (%.1f s of input), k = %.3g\n",
              label, db.segments.size(), coarse.pair_count(), double(rate), double(stretch), T - 1, input_s, double(k));
  std::printf("  %-26s  %9s  %12s  %14s  %12s  %10s\n", "solve", "time s", "real-time x", "evaluations", "score gap %", "agreement");
  std::printf("  %-26s  %9.4f  %12.0f  %14llu  %12s  %10s\n", "exact DP (Eqs. 6-8)", t_exact, input_s / t_exact,
              (unsigned long long)exact.evaluations, "0", "1");
  for (float w : beams) {
    sg::SolveOptions bo = exact_o;
    bo.beam_width = w;
    sg::Interpretation b;
    const double t = best_time(3, [&] { b = need(sg::interpret(coarse, low, T, bo), "beam"); });
    char name[64];
    std::snprintf(name, sizeof name, "beam w = %g", double(w));
    std::printf("  %-26s  %9.4f  %12.0f  %14llu  %12.3f  %10.3f\n", name, t, input_s / t,
                (unsigned long long)b.evaluations, 100.0 * (b.score - exact.score) / exact.score, agreement(exact, b));
  }
  std::printf("  %-26s  %9.4f  (constrained full-rate DP, %d frames at %.3g Hz)\n", "refinement", t_refine, Tf - 1,
              double(db.sample_rate));
  // Streaming at the solve rate: cost per pushed frame.
  sg::StreamOptions so;
  so.solve = exact_o;
  so.solve.beam_width = beams.empty() ? 0.0f : beams[beams.size() / 2];
  auto stream = need(sg::StreamingInterpreter::create(coarse, so), "stream");
  std::vector<double> per(static_cast<size_t>(T));
  sg::Interpretation st;
  st.rate = rate;
  sg::Placement p;
  for (int f = 0; f < T; ++f) {
    const auto t = Clock::now();
    stream.push(std::span<const float>(&low[size_t(f) * cp * 3], size_t(cp * 3)));
    per[size_t(f)] = seconds_since(t);
    while (stream.pop(p)) st.segments.push_back(p);
  }
  stream.finish();
  while (stream.pop(p)) st.segments.push_back(p);
  double mean = 0, worst = 0;
  for (double v : per) mean += v / T, worst = std::max(worst, v);
  std::sort(per.begin(), per.end());
  const int covered = st.segments.empty() ? 0 : st.segments.back().end;
  std::printf("  streaming (beam w = %g, %d live, lag %d frames = %.1f s): %.1f us per frame mean, "
              "%.1f us median, %.1f us p99, %.1f us max; covers %d of %d frames, score gap %.2f %%, "
              "agreement with exact %.3f\n",
              double(so.solve.beam_width), so.max_live, stream.lag(), stream.lag() / double(rate), mean * 1e6,
              per[size_t(T / 2)] * 1e6, per[size_t(0.99 * (T - 1))] * 1e6, worst * 1e6, covered, T - 1,
              covered == T - 1 ? 100.0 * (score_of(coarse, low, st, k) - exact.score) / exact.score : -1.0,
              st.segments.empty() ? 0.0 : agreement(exact, st));
  if (!linearity) return;
  std::printf("  linearity (exact DP): ");
  for (int mult : {1, 2, 4}) {
    std::vector<float> longer;
    for (int m = 0; m < mult; ++m) longer.insert(longer.end(), low.begin(), low.end());
    const int Tl = int(longer.size() / size_t(cp * 3));
    const double t = best_time(2, [&] { (void)need(sg::interpret(coarse, longer, Tl, exact_o), "solve"); });
    std::printf("%.0f s input: %.4f s (%.2f us per input frame)%s", (Tl - 1) / double(rate), t, 1e6 * t / Tl,
                mult == 4 ? "\n" : "; ");
  }
}

// NAME.glb as assembled and NAME_cleaned.glb after the constraints module's foot cleanup (what
// anima-bake interpret writes by default).
void write_glb(const std::string& name, const Skeleton& s, const Clip& c) {
  if (g_out.empty()) return;
  std::filesystem::create_directories(g_out);
  if (auto ok = bake::export_gltf(g_out + "/" + name + ".glb", s, {c}); !ok) {
    std::fprintf(stderr, "anima-segments-bench: %s\n", ok.error().message.c_str());
  }
  auto legs = constraints::FootCleanup::find_legs(s);
  if (!legs) {
    std::fprintf(stderr, "anima-segments-bench: foot cleanup: %s\n", legs.error().message.c_str());
    return;
  }
  auto cleaned = constraints::foot_cleanup_clip(s, c, *legs, {});
  if (!cleaned) {
    std::fprintf(stderr, "anima-segments-bench: foot cleanup: %s\n", cleaned.error().message.c_str());
  } else if (auto ok = bake::export_gltf(g_out + "/" + name + "_cleaned.glb", s, {*cleaned}); !ok) {
    std::fprintf(stderr, "anima-segments-bench: %s\n", ok.error().message.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc) g_out = argv[++i];
  }
  if (!std::filesystem::is_directory(g_data)) {
    std::fprintf(stderr, "anima-segments-bench: %s is absent\n", g_data.c_str());
    return 1;
  }
  const float kWalkScale = 0.056444f, kSalsaScale = 1.4f;
  const float k = 4.0f;
  // ---- walks: database from three takes (+ mirrors), held out: 02_01 (another subject), 07_04.
  const char* train[] = {"cmu/cmu_07_01_walk.bvh", "cmu/cmu_09_12_navigate_walk_fwd_back_sideways.bvh",
                         "cmu/cmu_06_10_dribble_90deg_left_turns.bvh"};
  std::vector<bs::WalkExample> ex;
  Skeleton walk_skel;
  for (const char* f : train) {
    Loaded l = load(f, kWalkScale, 1);
    walk_skel = l.skeleton;
    ex.push_back({l.clip, {}});
  }
  bs::BuildOptions wo;
  wo.mirror = true;
  auto t0 = Clock::now();
  auto walk_all = need(bs::build_walk_database(walk_skel, ex, "walk", wo), "walk database");
  const double t_build = seconds_since(t0);
  wo.max_segments = 70;
  auto walk70 = need(bs::build_walk_database(walk_skel, ex, "walk", wo), "walk database");
  std::printf("walk database: %u footplant-to-footplant instances from %zu takes + mirrors (%.2f s to build), "
              "clustered to %zu (complete linkage)\n",
              walk_all.db.raw_instances, ex.size(), t_build, walk70.db.segments.size());
  std::printf("\nheld-out walks (control: projected hips, separation %.2f m; 10 Hz solve, +-0.2 s, k = %g, refined at 30 Hz)\n",
              double(wo.hip_separation), double(k));
  std::printf("  %-22s  %8s  %10s  %14s  %14s  %12s\n", "walk", "length s", "database", "effector cm", "root path cm", "segments");
  for (const char* f : {"cmu/cmu_02_01_walk.bvh", "cmu/cmu_07_04_slow_walk.bvh"}) {
    Loaded l = load(f, kWalkScale, 1);
    const auto control = bs::walk_control(l.skeleton, l.clip, wo.hip_separation);
    for (const bs::BuiltDatabase* b : {&walk_all, &walk70}) {
      auto coarse = need(sg::Interpreter::create(b->db, 10.0f, 0.2f), "interpreter");
      auto full = need(sg::Interpreter::create(b->db, 30.0f, 0.2f), "interpreter");
      sg::SolveOptions o;
      o.continuity_weight = k;
      auto r = need(sg::interpret_multirate(coarse, full, control, l.clip.frame_count(), o), "solve");
      auto e = need(bs::evaluate(b->db, walk_skel, b->clips.clips, r, l.skeleton, l.clip), "evaluate");
      double root = 0;
      for (int fr = 0; fr < l.clip.frame_count(); ++fr) {
        const glm::vec3 a = e.assembly.clip.frame(fr)[0].translation, c = l.clip.frame(fr)[0].translation;
        root += std::hypot(a.x - c.x, a.z - c.z) / l.clip.frame_count();
      }
      std::printf("  %-22s  %8.2f  %10zu  %14.1f  %14.1f  %12zu\n", std::filesystem::path(f).stem().string().substr(4).c_str(),
                  l.clip.duration(), b->db.segments.size(), 100 * e.effector_error, 100 * root, r.segments.size());
      if (b == &walk70) write_glb(std::filesystem::path(f).stem().string() + "_interpreted", walk_skel, e.assembly.clip);
    }
  }
  // Throughput at the paper's walk size: a 57 s performed path.
  throughput("walk DP at the paper's size", walk70.db, random_path_control(57.0f, wo.hip_separation, 1), 10.0f, 0.2f,
             k, {2.0f, 1.0f, 0.5f, 0.25f, 0.1f}, true);

  // ---- salsa: database from takes 01-03 (+ mirrors), held out: 04 and 12.
  std::vector<bs::DanceExample> dx;
  Skeleton lead_skel, follow_skel;
  for (const char* n : {"01", "02", "03"}) {
    Loaded l = load(std::string("pairs/salsa_") + n + "_leader_cmu60.bvh", kSalsaScale, 0);
    Loaded f = load(std::string("pairs/salsa_") + n + "_follower_cmu61.bvh", kSalsaScale, 0);
    lead_skel = l.skeleton, follow_skel = f.skeleton;
    dx.push_back({l.clip, f.clip, {}});
  }
  bs::BuildOptions dop;
  dop.mirror = true;
  auto dance = need(bs::build_dance_database(lead_skel, follow_skel, dx, "salsa", dop), "dance database");
  std::printf("\nsalsa database: %u two-beat instances from 3 takes + mirrors (tempo detected:", dance.db.raw_instances);
  for (size_t i = 0; i < 3; ++i) std::printf(" %s", dance.notes[i].substr(dance.notes[i].find(':') + 2, 9).c_str());
  std::printf(")\n  %-10s  %8s  %14s  %18s  %14s\n", "held out", "length s", "effector cm", "per-segment median", "kind right");
  for (const char* n : {"04", "12"}) {
    Loaded l = load(std::string("pairs/salsa_") + n + "_leader_cmu60.bvh", kSalsaScale, 0);
    Loaded f = load(std::string("pairs/salsa_") + n + "_follower_cmu61.bvh", kSalsaScale, 0);
    const auto control = bs::leader_control(l.skeleton, l.clip);
    auto coarse = need(sg::Interpreter::create(dance.db, 7.5f, 0.15f), "interpreter");
    auto full = need(sg::Interpreter::create(dance.db, 30.0f, 0.15f), "interpreter");
    sg::SolveOptions o;
    o.continuity_weight = k;
    auto r = need(sg::interpret_multirate(coarse, full, control, l.clip.frame_count(), o), "solve");
    auto e = need(bs::evaluate(dance.db, follow_skel, dance.clips.clips, r, f.skeleton, f.clip, &l.skeleton, &l.clip), "evaluate");
    std::vector<double> s = e.segment_error;
    std::sort(s.begin(), s.end());
    std::printf("  salsa %-4s  %8.2f  %14.1f  %18.1f  %8d of %-3d\n", n, l.clip.duration(), 100 * e.effector_error,
                100 * s[s.size() / 2], e.kinds_matched, e.kinds_total);
    write_glb(std::string("salsa_") + n + "_follower_interpreted", follow_skel, e.assembly.clip);
  }
  // Throughput at the paper's dance size: every take + mirrors clustered to 168; a 150 s leader
  // input made of the held-out leaders one after another, repeated.
  for (const char* n : {"04", "12"}) {
    Loaded l = load(std::string("pairs/salsa_") + n + "_leader_cmu60.bvh", kSalsaScale, 0);
    Loaded f = load(std::string("pairs/salsa_") + n + "_follower_cmu61.bvh", kSalsaScale, 0);
    dx.push_back({l.clip, f.clip, {}});
  }
  dop.max_segments = 168;
  auto dance168 = need(bs::build_dance_database(lead_skel, follow_skel, dx, "salsa", dop), "dance database");
  std::vector<float> lead_input;
  while (lead_input.size() < size_t(150 * 30 + 1) * 12) {
    for (size_t i = 3; i < 5; ++i) {
      const auto c = bs::leader_control(lead_skel, dx[i].leader);
      lead_input.insert(lead_input.end(), c.begin(), c.end());
    }
  }
  lead_input.resize(size_t(150 * 30 + 1) * 12);
  std::printf("\nsalsa database for throughput: %u instances (5 takes + mirrors) clustered to %zu\n",
              dance168.db.raw_instances, dance168.db.segments.size());
  throughput("dance DP at the paper's size", dance168.db, lead_input, 7.5f, 0.15f, k, {20.0f, 10.0f, 5.0f, 2.0f}, false);
  return 0;
}
