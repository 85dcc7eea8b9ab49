// anima-bake plan SCENARIO.json --seed S [--budget SECONDS] -o OUT.glb
// Plans a scenario with the grasp-based planner (runtime/planner, docs/planner.md), writes the
// motion on the default humanoid (the planar figure in its sagittal plane) with the scenario's
// obstacles as meshes beside it, and prints one JSON line of statistics on stdout. A plan that
// does not reach the goal within the budget prints its statistics ("success": false), writes
// nothing and exits 1 with one line on stderr.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "anima/bake/import.h"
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
};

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
  auto result = planner::plan(file->scenario, file->params);
  if (!result) {
    fail("plan", a.scenario + ": " + result.error().message);
    return;
  }
  const planner::PlanStats& s = result->stats;
  std::printf("%s\n", bake::plan_stats_json(file->scenario, file->params, s).c_str());
  std::fflush(stdout);
  if (!s.success) {
    fail("plan", a.scenario + ": no plan within the budget (" + s.failure + ")");
    return;
  }
  if (a.output.empty()) return;
  const Skeleton skeleton = content::humanoid_skeleton();
  auto clip = bake::plan_to_clip(*result, file->params, skeleton, a.speed,
                                 file->scenario.name.empty() ? "plan" : file->scenario.name);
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
  cmd->add_option("-o,--output", args->output, "Output .glb or .gltf (omit: statistics only)");
  cmd->callback([args] { run_plan(*args); });
}

}  // namespace anima::tools
