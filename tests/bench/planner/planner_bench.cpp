// anima-planner-bench [--seeds N] [--first-seed S] [--budget SECONDS] [--cpu-budget SECONDS] [--per-seed] [--no-canned] [--full-ik] [--as-points] [--cpu-only] [--playback] SCENARIO.json...
// Plans every scenario with seeds S..S+N-1, one after another on this thread (one core), and
// prints a Markdown table: success rate within the (wall-clock) budget, success rate within a
// CPU-time budget (a plan that succeeded using at most that much of this thread's CPU time; on a
// loaded machine run with a larger wall budget to measure it), median and interquartile range of
// wall time and of this thread's CPU time, median backtracks and random walks, and the share of
// time in posture correction. --per-seed: one line per plan on stderr; --no-canned: the thesis's
// FSM effects only (Params::canned off); --full-ik: full-chain IK on (Params::full_ik); the table
// also gives the median raw poses, reach failures and full-chain reaches; --cpu-only: the planner's own budget is the CPU budget
// (Params::budget_cpu), so a loaded machine does not cut plans short; --playback: a second table
// (after the first), linear playback (the thesis) beside spline playback over the solved plans
// (planner::sample_plan with the scenario's bitmap, planner::playback_metrics): median of the
// largest velocity jump of any figure point at 30 Hz and at 240 Hz samples (a velocity break stays
// the same at the higher rate, a continuous velocity's jump shrinks with the step), median mean
// jerk at 30 Hz, the largest grasp drift, colliding samples and spline segments played linearly;
// --as-points: the thesis's discrete grasps in place of a scenario's grasp surfaces (points every
// grasp_spacing along each surface, planner::surface_grasp_points; "grasps": "surfaces" becomes
// generated grasps); the first table's last column is the median of grasps taken on a surface.
// docs/planner.md quotes its output.
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "anima/bake/planner_scenario.h"

namespace {

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double at = q * double(v.size() - 1);
  const size_t i = size_t(at);
  const double f = at - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 100;
  unsigned first = 1;
  double budget = 10.0;
  double cpu_budget = -1.0;
  bool per_seed = false;
  bool no_canned = false;
  bool full_ik = false, as_points = false;
  bool cpu_only = false;
  bool playback = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "anima-planner-bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--seeds") seeds = std::atoi(next());
    else if (a == "--first-seed") first = unsigned(std::atol(next()));
    else if (a == "--budget") budget = std::atof(next());
    else if (a == "--cpu-budget") cpu_budget = std::atof(next());
    else if (a == "--per-seed") per_seed = true;
    else if (a == "--no-canned") no_canned = true;
    else if (a == "--full-ik") full_ik = true;
    else if (a == "--as-points") as_points = true;
    else if (a == "--cpu-only") cpu_only = true;
    else if (a == "--playback") playback = true;
    else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "anima-planner-bench: unknown option %s\n", a.c_str());
      return 2;
    } else files.push_back(a);
  }
  if (files.empty() || seeds < 1 || !(budget > 0)) {
    std::fprintf(stderr, "usage: anima-planner-bench [--seeds N] [--first-seed S] [--budget SECONDS] [--cpu-budget SECONDS] [--per-seed] [--no-canned] [--full-ik] [--as-points] [--cpu-only] [--playback] SCENARIO.json...\n");
    return 2;
  }
  if (cpu_budget <= 0) cpu_budget = budget;
  std::printf("| scenario | success (wall <= %g s) | success (CPU <= %g s) | wall median (ms) | wall IQR (ms) | CPU median (ms) | CPU IQR (ms) | backtracks median (max) | random walks median | in correction | raw poses median | reach failures median | full-chain reaches median | surface grasps median |\n", budget, cpu_budget);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  struct PlaybackRow {
    std::string name;
    const char* method;
    std::vector<double> jump30, jump240, jerk;
    double drift = 0;
    int collisions = 0, samples = 0, fallbacks = 0;
  };
  std::vector<PlaybackRow> rows;
  for (const std::string& f : files) {
    auto file = anima::bake::load_planner_scenario(f);
    if (!file) {
      std::fprintf(stderr, "anima-planner-bench: %s\n", file.error().message.c_str());
      return 1;
    }
    if (as_points) {
      anima::planner::Scenario& sc = file->scenario;
      const auto pts = anima::planner::surface_grasp_points(sc.surfaces, file->params.grasp_spacing);
      sc.grasps.insert(sc.grasps.end(), pts.begin(), pts.end());
      sc.surfaces.clear();
      sc.edge_surfaces = false;
    }
    std::vector<double> wall, cpu, back, walks, poses, reach_fail, chain, surf;
    rows.push_back({file->scenario.name, "linear"});
    rows.push_back({file->scenario.name, "spline"});
    double corr = 0, total = 0;
    int ok = 0, ok_cpu = 0, max_back = 0;
    for (int s = 0; s < seeds; ++s) {
      anima::planner::Params p = file->params;
      p.seed = first + unsigned(s);
      p.budget_seconds = budget;
      if (cpu_only) p.budget_cpu = true, p.budget_seconds = cpu_budget;
      if (no_canned) p.canned = false;
      if (full_ik) p.full_ik = true;
      const double c0 = thread_cpu_seconds();
      auto r = anima::planner::plan(file->scenario, p);
      const double c1 = thread_cpu_seconds();
      if (!r) {
        std::fprintf(stderr, "anima-planner-bench: %s: %s\n", f.c_str(), r.error().message.c_str());
        return 1;
      }
      const auto& st = r->stats;
      ok += st.success && st.wall_seconds <= budget;
      ok_cpu += st.success && (c1 - c0) <= cpu_budget;
      wall.push_back(st.wall_seconds * 1e3);
      cpu.push_back((c1 - c0) * 1e3);
      back.push_back(st.backtracks);
      walks.push_back(st.random_walks);
      poses.push_back(st.raw_poses);
      reach_fail.push_back(st.reach_failures);
      chain.push_back(st.chain_reaches);
      surf.push_back(st.surface_grasps);
      max_back = std::max(max_back, st.backtracks);
      if (playback && st.success) {
        const auto m = anima::planner::thesis_figure(p.figure_scale);
        for (int method = 0; method < 2; ++method) {
          PlaybackRow& row = rows[rows.size() - 2 + size_t(method)];
          int fb = 0;
          const auto s30 = anima::planner::sample_plan(m, *r, 1.0f, 30.0f, method == 1, &file->scenario, p.cell, &fb);
          const auto s240 = anima::planner::sample_plan(m, *r, 1.0f, 240.0f, method == 1, &file->scenario, p.cell);
          const auto q30 = anima::planner::playback_metrics(m, *r, s30, 30.0f, &file->scenario, p.cell);
          row.jump30.push_back(q30.max_velocity_jump);
          row.jump240.push_back(anima::planner::max_velocity_jump(m, s240, 240.0f));
          row.jerk.push_back(q30.mean_jerk);
          row.drift = std::max(row.drift, double(q30.grasp_drift));
          row.collisions += q30.collisions;
          row.samples += int(s30.size());
          row.fallbacks += fb;
        }
      }
      if (per_seed) {
        std::fprintf(stderr, "%s seed %u: %s cpu %.3f s wall %.3f s backtracks %d walks %d transitions %d%s%s\n",
                     file->scenario.name.c_str(), p.seed, st.success ? "ok" : "FAIL", c1 - c0, st.wall_seconds,
                     st.backtracks, st.random_walks, st.mode_transitions, st.success ? "" : " ",
                     st.success ? "" : st.failure.c_str());
      }
      corr += st.correction_seconds;
      total += st.wall_seconds;
    }
    std::printf("| %s | %d/%d | %d/%d | %.1f | %.1f-%.1f | %.1f | %.1f-%.1f | %.0f (%d) | %.0f | %.0f %% | %.0f | %.0f | %.0f | %.0f |\n",
                file->scenario.name.c_str(), ok, seeds, ok_cpu, seeds, quantile(wall, 0.5), quantile(wall, 0.25),
                quantile(wall, 0.75), quantile(cpu, 0.5), quantile(cpu, 0.25), quantile(cpu, 0.75),
                quantile(back, 0.5), max_back, quantile(walks, 0.5), total > 0 ? 100 * corr / total : 0.0,
                quantile(poses, 0.5), quantile(reach_fail, 0.5), quantile(chain, 0.5),
                quantile(surf, 0.5));
    std::fflush(stdout);
  }
  if (playback) {
    std::printf("\n| scenario | playback | solved | max velocity jump 30 Hz (m/s) | 240 Hz (m/s) | mean jerk (m/s^3) | grasp drift max (mm) | colliding samples | linear fallback segments |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    for (const PlaybackRow& row : rows) {
      std::printf("| %s | %s | %zu | %.2f | %.2f | %.0f | %.2f | %d/%d | %d |\n", row.name.c_str(), row.method,
                  row.jump30.size(), quantile(row.jump30, 0.5), quantile(row.jump240, 0.5), quantile(row.jerk, 0.5),
                  row.drift * 1e3, row.collisions, row.samples, row.fallbacks);
    }
  }
  return 0;
}
