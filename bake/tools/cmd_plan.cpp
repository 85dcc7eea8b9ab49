// anima-bake plan SCENARIO.json --seed S [--budget SECONDS] -o OUT.glb
// Plans a scenario with the grasp-based planner (runtime/planner, docs/planner.md), writes the
// motion on the default humanoid (the planar figure in its sagittal plane) with the scenario's
// obstacles as meshes beside it, and prints one JSON line of statistics on stdout. A plan that
// does not reach the goal within the budget prints its statistics ("success": false), writes
// no glb and exits 1 with one line on stderr (--png still shows how far it got).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>
#include <memory>

#include "anima/bake/import.h"
#include "anima/bake/canvas.h"
#include "anima/bake/preview.h"
#include "anima/bake/planner_scenario.h"
#include "anima/content/humanoid.h"
#include "commands.h"

namespace anima::tools {
namespace {

struct PlanArgs {
  std::string scenario;
  std::string output;
  uint32_t seed = 1;
  double budget = 10.0;
  float speed = 1.0f;
  bool no_smooth = false;
  bool no_canned = false;
  bool full_ik = false;
  std::string playback = "spline";
  std::string png;
  int png_every = 10;
};

// A side view: obstacles, grasp points by type (load green, pendent blue, hybrid orange), the
// goal (magenta), the centre-of-mass path and every `every`-th pose coloured by mode (walking
// black, climbing red, swinging blue, crawling green; limbs B thinner).
bake::Image plan_sheet(const planner::Scenario& s, const planner::Plan& plan,
                                const planner::Params& params, int every) {
  using bake::preview::Rgb;
  const float ppm = std::min(120.0f, 2400.0f / std::max(s.bounds.z - s.bounds.x, s.bounds.w - s.bounds.y));
  const int w = int((s.bounds.z - s.bounds.x) * ppm) + 1, h = int((s.bounds.w - s.bounds.y) * ppm) + 1;
  bake::preview::Canvas c(w, h, Rgb(1.0f));
  const bake::preview::Rect all{0, 0, w, h};
  auto px = [&](glm::vec2 p) { return glm::vec2((p.x - s.bounds.x) * ppm, (s.bounds.w - p.y) * ppm); };
  for (const auto& poly : s.obstacles) {
    const std::vector<uint32_t> tri = bake::triangulate_polygon(poly);
    for (size_t t = 0; t + 2 < tri.size(); t += 3) {
      auto v = [&](uint32_t i) { return glm::vec3(px(poly[i]), 0.5f); };
      c.triangle(v(tri[t]), v(tri[t + 1]), v(tri[t + 2]), Rgb(0.66f, 0.62f, 0.57f), all);
    }
  }
  for (const planner::GraspPoint& g : plan.grasps) {
    const Rgb col = g.type == planner::GraspType::kLoad ? Rgb(0.1f, 0.65f, 0.1f)
                    : g.type == planner::GraspType::kPendent ? Rgb(0.1f, 0.1f, 0.85f) : Rgb(0.95f, 0.5f, 0.0f);
    c.dot(px(g.at), 3.0f, col, all);
  }
  const planner::FigureModel m = planner::thesis_figure(params.figure_scale);
  for (size_t i = 1; i < plan.states.size(); ++i) {
    c.line(px(planner::figure_com(m, planner::figure_points(m, plan.states[i - 1].pose))),
           px(planner::figure_com(m, planner::figure_points(m, plan.states[i].pose))), Rgb(0.9f, 0.3f, 0.9f), 1.0f, all);
  }
  c.dot(px(s.goal), std::max(3.0f, s.goal_radius * ppm), Rgb(0.9f, 0.0f, 0.9f), all);
  const Rgb mode_col[4] = {Rgb(0.0f), Rgb(0.8f, 0.0f, 0.0f), Rgb(0.0f, 0.0f, 0.8f), Rgb(0.0f, 0.5f, 0.0f)};
  const int links[10][2] = {{planner::kNeckPt, planner::kHeadTop}, {planner::kPelvis, planner::kNeckPt},
                            {planner::kNeckPt, planner::kElbowAPt}, {planner::kElbowAPt, planner::kHandAPt},
                            {planner::kNeckPt, planner::kElbowBPt}, {planner::kElbowBPt, planner::kHandBPt},
                            {planner::kPelvis, planner::kKneeAPt}, {planner::kKneeAPt, planner::kFootAPt},
                            {planner::kPelvis, planner::kKneeBPt}, {planner::kKneeBPt, planner::kFootBPt}};
  for (size_t i = 0; i < plan.states.size(); ++i) {
    if (every > 1 && i % size_t(every) != 0 && i + 1 != plan.states.size()) continue;
    const planner::PlanState& st = plan.states[i];
    const planner::Points p = planner::figure_points(m, st.pose);
    for (int l = 0; l < 10; ++l) {
      const bool side_b = l == 4 || l == 5 || l == 8 || l == 9;
      c.line(px(p[size_t(links[l][0])]), px(p[size_t(links[l][1])]), mode_col[int(st.mode)], side_b ? 1.0f : 2.0f, all);
    }
  }
  return bake::Image{w, h, c.rgb()};
}

void run_plan(const PlanArgs& a) {
  if (!(a.budget > 0.0) || a.budget > 86400.0) {
    fail("plan", "--budget must be in (0, 86400] seconds");
    return;
  }
  if (!(a.speed > 0.01f) || a.speed > 100.0f) {
    fail("plan", "--speed must be in (0.01, 100] m/s");
    return;
  }
  planner::Params defaults;
  defaults.seed = a.seed;
  defaults.budget_seconds = a.budget;
  defaults.smooth = !a.no_smooth;
  auto file = bake::load_planner_scenario(a.scenario, defaults);
  if (!file) {
    fail("plan", file.error().message);
    return;
  }
  file->params.seed = a.seed;
  file->params.budget_seconds = a.budget;
  file->params.smooth = !a.no_smooth;
  if (a.no_canned) file->params.canned = false;
  if (a.full_ik) file->params.full_ik = true;
  auto result = planner::plan(file->scenario, file->params);
  if (!result) {
    fail("plan", a.scenario + ": " + result.error().message);
    return;
  }
  const planner::PlanStats& s = result->stats;
  std::printf("%s\n", bake::plan_stats_json(file->scenario, file->params, s).c_str());
  std::fflush(stdout);
  if (!a.png.empty()) {
    if (auto r = bake::write_png(a.png, plan_sheet(file->scenario, *result, file->params, a.png_every)); !r) {
      fail("plan", r.error().message);
      return;
    }
  }
  if (!s.success) {
    fail("plan", a.scenario + ": no plan within the budget (" + s.failure + ")");
    return;
  }
  if (a.output.empty()) return;
  const Skeleton skeleton = content::humanoid_skeleton();
  auto clip = bake::plan_to_clip(*result, file->params, skeleton, a.speed,
                                 file->scenario.name.empty() ? "plan" : file->scenario.name, 30.0f, a.playback == "spline",
                                 &file->scenario);
  if (!clip) {
    fail("plan", clip.error().message);
    return;
  }
  const SkinnedMesh mesh = content::humanoid_mesh(skeleton);
  std::vector<bake::GltfStaticMesh> props;
  auto add = [&](const char* name, bake::PlannerMesh pm, glm::vec3 color) {
    if (pm.positions.empty()) return;
    props.push_back({name, std::move(pm.positions), std::move(pm.normals), std::move(pm.indices), color});
  };
  add("obstacles", bake::scenario_obstacle_mesh(file->scenario), glm::vec3(0.55f, 0.5f, 0.45f));
  add("grasps", bake::scenario_grasp_mesh(result->grasps), glm::vec3(0.9f, 0.3f, 0.1f));
  if (auto r = bake::export_gltf(a.output, skeleton, {*clip}, &mesh, props); !r) {
    fail("plan", r.error().message);
    return;
  }
  std::fprintf(stderr, "anima-bake plan: wrote %s: %d frames, %zu obstacle(s), %zu grasp point(s)\n",
               a.output.c_str(), clip->frame_count(), file->scenario.obstacles.size(), result->grasps.size());
}

}  // namespace

void register_plan(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  auto* cmd = app.add_subcommand("plan", "Plan a walk/climb/swing/crawl scenario (Kalisiak 1999)");
  cmd->add_option("scenario", args->scenario, "Scenario file (.json, docs/planner.md)")->required();
  cmd->add_option("--seed", args->seed, "Random seed (default 1)");
  cmd->add_option("--budget", args->budget, "Planning time budget in seconds (default 10)");
  cmd->add_option("--speed", args->speed, "Playback speed of the fastest point, m/s (default 1)");
  cmd->add_flag("--no-smooth", args->no_smooth, "Keep the raw search path (no smoothing passes)");
  cmd->add_option("--playback", args->playback,
                  "Playback in the glb: spline (default; C1, velocity continuous at every key) or linear (the thesis)")
      ->check(CLI::IsMember({"linear", "spline"}));
  cmd->add_flag("--no-canned", args->no_canned, "The thesis's FSM effects only (no canned transition sequences)");
  cmd->add_flag("--full-ik", args->full_ik, "Full-chain IK when the 2-link limb IK reaches no grasp (beyond the thesis)");
  cmd->add_option("--png", args->png, "Also write a side view of the plan as PNG");
  cmd->add_option("--png-every", args->png_every, "Draw every N-th pose in the PNG (default 10)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("-o,--output", args->output, "Output .glb or .gltf (omit: statistics only)");
  cmd->callback([args] { run_plan(*args); });
}

}  // namespace anima::tools
