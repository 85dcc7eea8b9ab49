// anima-bake evaluate POLICY.anpk [--policy NAME] [--steps 1000] [--seeds 20]
//   [--predictor local|exact|both] [--tasks FILE.csv] [--curve CURVE.csv] [--cleanup]
//   [--export ROLLOUT.glb]
// Runs a latent controller (docs/controllers.md) for --steps steps at 30 Hz per seed with the
// desired heading changed at random every 2-5 s (or as FILE.csv scripts it: a header line, then
// "t,heading" rows in seconds and world radians) and prints accumulated task reward without R_Q
// (mean ± std over seeds), mean pose-GP variance (in units of μσ), foot skate and the step cost;
// --curve writes the mean heading error after a change per step as CSV. --cleanup also runs every
// shown pose through the constraints module's FootCleanup and prints the toe slide per contact
// frame with and without it (same rollouts); --export writes the first seed's rollout of the first
// predictor as glTF (cleaned with --cleanup), e.g. for ../shared/tools/motion_stats.py.
// A strike policy (task strike) gets a new target in reach every 2-5 s instead and prints reward,
// closest joint-to-target distance and hits, told and blind (evaluate_strike_policy).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "anima/bake/import.h"
#include "anima/bake/pack_writer.h"
#include "anima/bake/policy/evaluate.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "commands.h"

namespace anima::tools {
namespace {

struct EvaluateArgs {
  std::string input, policy, predictor = "local", tasks, curve, export_path;
  int steps = 1000, seeds = 20;
  bool cleanup = false;
};

// Strike policies: reward, closest joint-to-target distance and hits (evaluate_strike_policy).
void run_strike_evaluate(const control::Policy& policy, const Skeleton& skeleton,
                         const std::string& name, const std::vector<control::Predictor>& predictors,
                         bake::policy::EvalOptions o) {
  std::printf("strike policy '%s' on model '%s': %d seeds x %d steps, a target in reach every "
              "2-5 s (blind: the same targets, never told)\n%-10s %22s %20s %10s %16s %12s\n",
              name.c_str(), policy.desc().model.c_str(), o.seeds, o.steps, "predictor",
              "task reward (mean±std)", "closest (m, mean/med)", "hits", "pose var / μσ", "step (µs)");
  for (int run = 0; run < 2 * int(predictors.size()); ++run) {
    const control::Predictor p = predictors[size_t(run / 2)];
    const bool blind = run % 2 == 1;  // the same targets, never told: chance level
    o.controller.predictor = p;
    auto r = bake::policy::evaluate_strike_policy(policy, skeleton, o, blind);
    if (!r) {
      fail("evaluate", r.error().message);
      return;
    }
    std::printf("%-10s %12.1f ± %-7.1f %10.3f / %-7.3f %5.0f%%/%-4d %16.3g %12.1f\n",
                (std::string(control::predictor_name(p)) + (blind ? " blind" : "")).c_str(), r->reward_mean, r->reward_std, r->closest_mean,
                r->closest_median, 100.0 * r->hit_rate, r->targets, r->variance_mean,
                r->seconds_per_step * 1e6);
  }
}

void run_evaluate(const EvaluateArgs& a) {
  namespace bp = bake::policy;
  constexpr const char* kCmd = "evaluate";
  if (a.input.empty()) {
    fail(kCmd, "expected POLICY.anpk (see anima-bake evaluate --help)");
    return;
  }
  std::vector<control::Predictor> predictors;
  if (a.predictor == "local" || a.predictor == "both") predictors.push_back(control::Predictor::kLocal);
  if (a.predictor == "exact" || a.predictor == "both") predictors.push_back(control::Predictor::kExact);
  if (predictors.empty()) {
    fail(kCmd, "--predictor must be local, exact or both");
    return;
  }
  bp::EvalOptions o;
  o.steps = a.steps;
  o.seeds = a.seeds;
  o.cleanup = a.cleanup;
  if (o.steps < 1 || o.seeds < 1 || o.steps > 10000000 || o.seeds > 100000) {
    fail(kCmd, "--steps and --seeds must be positive");
    return;
  }
  if (!a.tasks.empty()) {
    auto bytes = read_file_bytes(a.tasks);
    if (!bytes) {
      fail(kCmd, bytes.error().message);
      return;
    }
    auto script = bp::parse_task_script(std::string(reinterpret_cast<const char*>(bytes->data()), bytes->size()), a.tasks);
    if (!script) {
      fail(kCmd, script.error().message);
      return;
    }
    o.script = std::move(*script);
  }
  auto buffer = PackBuffer::read_file(a.input);
  if (!buffer) {
    fail(kCmd, buffer.error().message);
    return;
  }
  auto pack = buffer->open();
  if (!pack) {
    fail(kCmd, a.input + ": " + pack.error().message);
    return;
  }
  auto desc = control::read_policy(*pack, a.policy);
  if (!desc) {
    fail(kCmd, a.input + ": " + desc.error().message);
    return;
  }
  auto model = latent::read_latent_model(*pack, desc->model);
  if (!model) {
    fail(kCmd, a.input + ": " + model.error().message);
    return;
  }
  auto skeleton = read_skeleton(*pack, model->desc().skeleton);
  if (!skeleton) {
    fail(kCmd, a.input + ": " + skeleton.error().message);
    return;
  }
  const std::string name = pack->find(control::kSectionPolicy, a.policy)->name;
  auto policy = control::Policy::create(*model, std::move(*desc), name);
  if (!policy) {
    fail(kCmd, a.input + ": " + policy.error().message);
    return;
  }
  if (policy->desc().task == control::TaskKind::kStrike) {
    run_strike_evaluate(*policy, *skeleton, name, predictors, o);
    return;
  }
  std::printf("policy '%s' on model '%s': %d seeds x %d steps, %s\n", name.c_str(),
              policy->desc().model.c_str(), o.seeds, o.steps,
              o.script.empty() ? "random heading every 2-5 s" : a.tasks.c_str());
  std::printf("%-10s %22s %16s %14s %12s %18s", "predictor", "task reward (mean±std)",
              "pose var / μσ", "skate (m/s)", "step (µs)", "slide (cm/frame)");
  std::printf(a.cleanup ? " %18s\n" : "\n", "cleaned (cm/frame)");
  std::string csv = "step,seconds";
  std::vector<std::vector<double>> curves;
  for (control::Predictor p : predictors) {
    o.controller.predictor = p;
    o.record = !a.export_path.empty() && p == predictors[0];
    auto r = bp::evaluate_policy(*policy, *skeleton, o);
    if (!r) {
      fail(kCmd, r.error().message);
      return;
    }
    std::printf("%-10s %12.1f ± %-7.1f %16.3g %14.3f %12.1f %18.3f", control::predictor_name(p),
                r->reward_mean, r->reward_std, r->variance_mean, r->skate_mean,
                r->seconds_per_step * 1e6, r->skate_cm_mean);
    if (a.cleanup) std::printf(" %18.3f", r->skate_cm_cleaned_mean);
    std::printf("\n");
    if (o.record) {
      if (auto e = bake::export_gltf(a.export_path, *skeleton, {r->rollout}, nullptr); !e) {
        fail(kCmd, e.error().message);
        return;
      }
    }
    csv += std::string(",heading_error_") + control::predictor_name(p);
    curves.push_back(r->curve);
  }
  if (!a.curve.empty()) {
    csv += "\n";
    for (size_t k = 0; k < curves[0].size(); ++k) {
      char b[64];
      std::snprintf(b, sizeof b, "%zu,%.4f", k, double(k) / double(policy->params().step_rate));
      csv += b;
      for (const auto& c : curves) {
        std::snprintf(b, sizeof b, ",%.5f", c[k]);
        csv += b;
      }
      csv += "\n";
    }
    std::vector<std::byte> bytes(csv.size());
    for (size_t i = 0; i < csv.size(); ++i) bytes[i] = std::byte(static_cast<unsigned char>(csv[i]));
    if (auto ok = bake::write_file_atomic(a.curve, bytes); !ok) {
      fail(kCmd, ok.error().message);
      return;
    }
  }
}

}  // namespace

void register_evaluate(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  auto* cmd = app.add_subcommand("evaluate", "Measure a latent controller: task reward, heading error, pose quality, foot skate");
  cmd->add_option("policy_pack", a->input, "pack with a PLCY policy and its LATM model and SKEL skeleton");
  cmd->add_option("--policy", a->policy, "PLCY section name (default: the first)");
  cmd->add_option("--steps", a->steps, "steps per rollout (30 Hz)");
  cmd->add_option("--seeds", a->seeds, "rollouts (seeds)");
  cmd->add_option("--predictor", a->predictor, "local, exact or both (side by side)");
  cmd->add_option("--tasks", a->tasks, "CSV task script: header, then t,heading rows");
  cmd->add_option("--curve", a->curve, "write the heading error after a change as CSV");
  cmd->add_flag("--cleanup", a->cleanup, "also run the poses through FootCleanup; skate side by side");
  cmd->add_option("--export", a->export_path, "write the first seed's rollout as glTF (.glb)");
  cmd->callback([a] { run_evaluate(*a); });
}

}  // namespace anima::tools
