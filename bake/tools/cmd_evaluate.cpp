// anima-bake evaluate POLICY.anpk [--method latent,fields,graph,matching] [--policy NAME]
//   [--predictor local|sparse|exact|both|all] [--character CLIPS.anpk] [--match-db MTCH.anpk]
//   [--steps 1000] [--seeds 20] [--first-seed 0] [--tasks FILE.csv] [--speed M/S] [--curve CURVE.csv]
//   [--plot CURVE.png] [--cleanup [--stage]] [--export ROLLOUT.glb [--export-method M] [--export-seed S]]
//   [--field-k 8] [--field-pull 0.1] [--graph-quantile 0.02] [--graph-min-jump 10]
//   [--matching-adjust 1.5]
// Runs every locomotion method on the same data through one harness (bake/policy evaluate.h):
// the latent controller of the pack's PLCY policy (local and/or exact predictor), and the
// Fig. 6 baselines built in process from the clips the policy's latent model was trained on
// (from --character, default the policy pack itself): motion fields, a motion graph, and motion
// matching (a database built from the same clips, or --match-db's MTCH section). Each runs for
// --steps steps at 30 Hz per seed with the same desired heading changes for every method (random
// every 2-5 s, or FILE.csv: a header line, then "t,heading" rows in seconds and world radians),
// and one table prints accumulated task reward without R_Q (mean ± std over seeds, from the
// root track), the latent controller's own reward (a cross-check) and own R_Q (Σ of its quality
// term: R + R_Q is what it maximises), changes reached within 10° and the mean time to reach,
// pose-GP variance / μσ (latent only), toe slide per contact frame and the step cost. --curve / --plot write the mean heading error after a change per step as
// CSV / PNG; --export writes one method's rollout of one seed as glTF (cleaned with --cleanup).
// A strike policy (task strike) gets a new target in reach every 2-5 s instead, or FILE.csv's
// targets ("t,target_x,target_z" rows in seconds and world metres; the rollout starts at the
// origin facing +Z), and prints reward, closest joint-to-target distance and hits, told and blind
// (evaluate_strike_policy); --export writes the told rollout of --export-method (latent-local or
// latent-exact) and --export-seed.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>

#include "anima/bake/baselines/baselines.h"
#include "anima/bake/canvas.h"
#include "anima/bake/import.h"
#include "anima/bake/pack_writer.h"
#include "anima/bake/policy/evaluate.h"
#include "anima/bake/preview.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "commands.h"

namespace anima::tools {
namespace {

constexpr const char* kCmd = "evaluate";
const char* const kMethods[] = {"latent", "fields", "graph", "matching"};

struct EvaluateArgs {
  std::string input, policy, predictor = "local", tasks, curve, plot, export_path, export_method;
  std::string methods, character, match_db;
  int steps = 1000, seeds = 20, first_seed = 0, export_seed = -1;
  float speed = -1.0f;
  bool cleanup = false;
  bool stage = false;
  bool no_pose_expansion = false;
  baselines::FieldParams field;
  baselines::GraphParams graph;
  matching::MatchingParams matching;
};

struct Opened {
  PackBuffer buffer;
  Pack pack;
};

Result<Opened> open_pack(const std::string& path) {
  auto buffer = PackBuffer::read_file(path);
  if (!buffer) return buffer.error();
  Opened o{std::move(*buffer), {}};
  auto pack = o.buffer.open();
  if (!pack) return make_error(path + ": " + pack.error().message);
  o.pack = std::move(*pack);
  return o;
}

// The heading-error curves as a PNG line chart: error (degrees) against seconds after a change.
Result<void> write_curve_png(const std::string& path, const std::vector<bake::policy::EvalResult>& results,
                             float rate) {
  using bake::preview::Canvas;
  using bake::preview::Rect;
  using bake::preview::Rgb;
  const int w = 720, h = 420, left = 60, right = 170, top = 36, bottom = 44;
  Canvas c(w, h, Rgb(0.97f, 0.97f, 0.95f));
  const Rect all{0, 0, w, h}, plot{left, top, w - left - right, h - top - bottom};
  c.fill(plot, Rgb(1.0f));
  c.text(left, 10, "heading error after a change", Rgb(0.1f), 2, all);
  size_t len = 0;
  for (const auto& r : results) len = std::max(len, r.curve.size());
  const float seconds = float(std::max<size_t>(len, 2) - 1) / rate;
  auto px = [&](float t, double deg) {
    return glm::vec2(float(plot.x) + t / seconds * float(plot.w),
                     float(plot.y + plot.h) - float(std::clamp(deg, 0.0, 180.0) / 180.0) * float(plot.h));
  };
  for (int d = 0; d <= 180; d += 45) {
    c.line(px(0, d), px(seconds, d), Rgb(0.85f), 1.0f, plot);
    c.text(8, int(px(0, d).y) - 3, std::to_string(d), Rgb(0.2f), 1, all);
  }
  for (int s = 0; s <= int(seconds); ++s) {
    c.line(px(float(s), 0), px(float(s), 180), Rgb(0.85f), 1.0f, plot);
    c.text(int(px(float(s), 0).x) - 3, plot.y + plot.h + 6, std::to_string(s), Rgb(0.2f), 1, all);
  }
  c.text(left + plot.w / 2 - 40, h - 18, "seconds", Rgb(0.2f), 1, all);
  c.text(8, top - 14, "degrees", Rgb(0.2f), 1, all);
  const Rgb colors[] = {{0.85f, 0.2f, 0.15f}, {0.15f, 0.4f, 0.85f}, {0.1f, 0.6f, 0.25f},
                        {0.6f, 0.3f, 0.75f},  {0.9f, 0.55f, 0.1f}, {0.3f, 0.3f, 0.3f}};
  for (size_t m = 0; m < results.size(); ++m) {
    const Rgb col = colors[m % std::size(colors)];
    const auto& curve = results[m].curve;
    for (size_t k = 1; k < curve.size(); ++k) {
      c.line(px(float(k - 1) / rate, curve[k - 1] * 57.29578), px(float(k) / rate, curve[k] * 57.29578), col, 2.0f, plot);
    }
    const int ly = top + 10 + int(m) * 18;
    c.fill({w - right + 12, ly, 16, 4}, col);
    c.text(w - right + 34, ly - 2, results[m].name, Rgb(0.1f), 1, all);
  }
  bake::Image img{w, h, c.rgb()};
  return bake::write_png(path, img);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Strike policies: reward, closest joint-to-target distance and hits, told and blind
// (evaluate_strike_policy); --export writes the told rollout of one predictor and seed.
void run_strike_evaluate(const control::Policy& policy, const Skeleton& skeleton, const std::string& name,
                         const std::vector<control::Predictor>& predictors, bake::policy::EvalOptions o,
                         const EvaluateArgs& a, int export_seed) {
  if (a.cleanup || !a.curve.empty() || !a.plot.empty() || (!a.methods.empty() && a.methods != "latent")) {
    return fail(kCmd, "a strike policy is evaluated by the latent controller only (no --method other than latent, "
                      "--curve, --plot or --cleanup)");
  }
  std::string export_method = a.export_method.empty() ? std::string("latent-") + control::predictor_name(predictors[0])
                                                      : a.export_method;
  if (!a.export_path.empty() &&
      std::none_of(predictors.begin(), predictors.end(), [&](control::Predictor p) {
        return export_method == std::string("latent-") + control::predictor_name(p);
      })) {
    return fail(kCmd, "--export-method '" + export_method + "' is not among the evaluated methods");
  }
  std::printf("strike policy '%s' on model '%s': seeds %d..%d x %d steps, %s (blind: the same targets, "
              "never told)\n%-18s %22s %20s %10s %16s %12s\n",
              name.c_str(), policy.desc().model.c_str(), o.first_seed, o.first_seed + o.seeds - 1, o.steps,
              o.strike_script.empty() ? "a target in reach every 2-5 s" : a.tasks.c_str(), "method",
              "task reward (mean±std)", "closest (m, mean/med)", "hits", "pose var / μσ", "step (µs)");
  for (int run = 0; run < 2 * int(predictors.size()); ++run) {
    const control::Predictor p = predictors[size_t(run / 2)];
    const bool blind = run % 2 == 1;  // the same targets, never told: chance level
    const std::string method = std::string("latent-") + control::predictor_name(p);
    o.controller.predictor = p;
    o.record = !a.export_path.empty() && !blind && method == export_method;
    o.record_seed = export_seed;
    auto r = bake::policy::evaluate_strike_policy(policy, skeleton, o, blind);
    if (!r) return fail(kCmd, r.error().message);
    std::printf("%-18s %12.1f ± %-7.1f %10.3f / %-7.3f %5.0f%%/%-4d %16.3g %12.1f\n",
                (method + (blind ? " blind" : "")).c_str(), r->reward_mean, r->reward_std, r->closest_mean,
                r->closest_median, 100.0 * r->hit_rate, r->targets, r->variance_mean, r->seconds_per_step * 1e6);
    if (r->rollout.frame_count() > 0) {
      if (auto e = bake::export_gltf(a.export_path, skeleton, {r->rollout}, nullptr); !e) {
        return fail(kCmd, e.error().message);
      }
    }
  }
}

void run_evaluate(const EvaluateArgs& a) {
  namespace bp = bake::policy;
  namespace bb = bake::baselines;
  if (a.input.empty()) return fail(kCmd, "expected POLICY.anpk (see anima-bake evaluate --help)");
  std::vector<control::Predictor> predictors;
  if (a.predictor == "local" || a.predictor == "both") predictors.push_back(control::Predictor::kLocal);
  if (a.predictor == "sparse" || a.predictor == "all") predictors.push_back(control::Predictor::kSparse);
  if (a.predictor == "exact" || a.predictor == "both" || a.predictor == "all") predictors.push_back(control::Predictor::kExact);
  if (a.predictor == "all") predictors.insert(predictors.begin(), control::Predictor::kLocal);
  if (predictors.empty()) return fail(kCmd, "--predictor must be local, sparse, exact, both (local, exact) or all");
  std::vector<std::string> methods = split(a.methods);
  const bool explicit_methods = !methods.empty();
  for (const std::string& m : methods) {
    if (std::find(std::begin(kMethods), std::end(kMethods), m) == std::end(kMethods)) {
      return fail(kCmd, "--method: unknown method '" + m + "' (latent, fields, graph, matching)");
    }
  }
  if (!explicit_methods) methods.assign(std::begin(kMethods), std::end(kMethods));
  auto wants = [&](const char* m) { return std::find(methods.begin(), methods.end(), m) != methods.end(); };
  bp::EvalOptions o;
  o.steps = a.steps;
  o.seeds = a.seeds;
  o.cleanup = a.cleanup;
  o.stage = a.stage;
  if (o.steps < 1 || o.seeds < 1 || o.steps > 10000000 || o.seeds > 100000) {
    return fail(kCmd, "--steps and --seeds must be positive");
  }
  if (a.stage && !a.cleanup) return fail(kCmd, "--stage needs --cleanup");
  if (a.first_seed < 0 || a.first_seed > 1000000000) return fail(kCmd, "--first-seed must be >= 0");
  o.first_seed = a.first_seed;
  const int export_seed = a.export_seed < 0 ? a.first_seed : a.export_seed;
  if (export_seed < a.first_seed || export_seed >= a.first_seed + o.seeds) {
    return fail(kCmd, "--export-seed must be one of the evaluated seeds (--first-seed .. + --seeds - 1)");
  }
  if (!(a.matching.max_adjust >= 0.0f && a.matching.max_adjust <= 10.0f)) {
    return fail(kCmd, "--matching-adjust must be in [0, 10] rad/s");
  }
  if (a.speed != -1.0f && !(a.speed >= 0.0f && a.speed < 100.0f)) return fail(kCmd, "--speed must be in [0, 100) m/s");
  std::string tasks_text;
  if (!a.tasks.empty()) {
    auto bytes = read_file_bytes(a.tasks);
    if (!bytes) return fail(kCmd, bytes.error().message);
    tasks_text.assign(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  }
  auto opened = open_pack(a.input);
  if (!opened) return fail(kCmd, opened.error().message);
  const Pack& pack = opened->pack;
  auto bound = control::read_pack_policy(pack, a.policy);
  if (!bound) return fail(kCmd, a.input + ": " + bound.error().message);
  const latent::LatentModel* model = bound->model.get();
  const Skeleton* skeleton = &bound->skeleton;
  const control::Policy* policy = bound->policy.get();
  const std::string& name = bound->name;
  std::unique_ptr<control::Policy> unexpanded;  // --no-pose-expansion: rebound ignoring it
  if (a.no_pose_expansion) {
    control::LocalOptions lo;
    lo.pose_expansion = false;
    auto p = control::Policy::create(*model, policy->desc(), name, lo);
    if (!p) return fail(kCmd, a.input + ": " + p.error().message);
    unexpanded = std::make_unique<control::Policy>(std::move(*p));
    policy = unexpanded.get();
  }
  if (policy->desc().task == control::TaskKind::kStrike) {
    if (!a.tasks.empty()) {
      auto script = bp::parse_strike_script(tasks_text, a.tasks);
      if (!script) return fail(kCmd, script.error().message);
      o.strike_script = std::move(*script);
    }
    return run_strike_evaluate(*policy, *skeleton, name, predictors, o, a, export_seed);
  }
  if (!a.tasks.empty()) {
    auto script = bp::parse_task_script(tasks_text, a.tasks);
    if (!script) return fail(kCmd, script.error().message);
    o.script = std::move(*script);
  }
  o.kappa = policy->params().kappa;
  o.rate = policy->params().step_rate;

  // The baselines' data: the latent model's training clips.
  const bool baselines = wants("fields") || wants("graph") || wants("matching");
  std::optional<Opened> clip_pack;
  std::unique_ptr<CharacterModel> clips;
  std::unique_ptr<anima::baselines::ExampleSet> examples;
  std::string no_baselines;
  if (baselines) {
    const std::string& from = a.character.empty() ? a.input : a.character;
    Result<CharacterModel> made = make_error("");
    if (!a.character.empty()) {
      auto cp = open_pack(a.character);
      if (!cp) return fail(kCmd, cp.error().message);
      clip_pack.emplace(std::move(*cp));
      made = bb::latent_training_clips(*model, clip_pack->pack, *skeleton);
    } else {
      made = bb::latent_training_clips(*model, pack, *skeleton);
    }
    if (!made) {
      no_baselines = from + ": " + made.error().message + " (give --character PACK with the model's clips)";
      if (explicit_methods && (wants("fields") || wants("graph") || (wants("matching") && a.match_db.empty()))) {
        return fail(kCmd, no_baselines);
      }
    } else {
      clips = std::make_unique<CharacterModel>(std::move(*made));
      auto ex = anima::baselines::ExampleSet::create(*clips);
      if (!ex) return fail(kCmd, ex.error().message);
      examples = std::make_unique<anima::baselines::ExampleSet>(std::move(*ex));
    }
  }
  if (a.speed >= 0.0f) {
    o.speed = a.speed;
  } else if (examples) {  // the median ground speed of the example frames (robust to stops)
    std::vector<float> v;
    for (int i = 0; i < examples->size(); ++i) v.push_back(glm::length(examples->step(i).translation) * examples->rate());
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    o.speed = v[v.size() / 2];
  }
  std::printf("policy '%s' on model '%s' (%d frames): seeds %d..%d x %d steps, %s, speed %.2f m/s\n", name.c_str(),
              policy->desc().model.c_str(), model->frame_count(), o.first_seed, o.first_seed + o.seeds - 1, o.steps,
              o.script.empty() ? "random heading every 2-5 s" : a.tasks.c_str(), double(o.speed));
  if (!no_baselines.empty()) std::printf("baselines skipped: %s\n", no_baselines.c_str());

  std::vector<std::unique_ptr<bp::EvalSubject>> subjects;
  if (wants("latent")) {
    for (control::Predictor p : predictors) {
      control::ControllerParams cp;
      cp.predictor = p;
      subjects.push_back(std::make_unique<bp::LatentSubject>(*policy, *skeleton, cp));
    }
  }
  const float gamma = policy->params().discount;
  const int grid = policy->desc().grid[0];
  if (examples && wants("fields")) {
    baselines::FieldParams fp = a.field;
    fp.discount = gamma;
    fp.kappa = o.kappa;
    fp.grid = grid;
    bb::ValueIterationReport rep;
    auto s = bb::make_field_subject(*examples, fp, {}, &rep);
    if (!s) return fail(kCmd, "fields: " + s.error().message);
    std::printf("fields: %d example states x %d actions x %d headings, value iteration %d sweeps (residual %.2g), %.1f s\n",
                examples->size(), fp.neighbours + 1, grid, rep.sweeps, rep.residual, rep.seconds);
    subjects.push_back(std::move(*s));
  }
  if (examples && wants("graph")) {
    baselines::GraphParams gp = a.graph;
    gp.discount = gamma;
    gp.kappa = o.kappa;
    gp.grid = grid;
    bb::ValueIterationReport rep;
    std::string summary;
    auto s = bb::make_graph_subject(*examples, gp, {}, &rep, &summary);
    if (!s) return fail(kCmd, "graph: " + s.error().message);
    std::printf("graph: %s, value iteration %d sweeps (residual %.2g), %.1f s\n", summary.c_str(), rep.sweeps,
                rep.residual, rep.seconds);
    subjects.push_back(std::move(*s));
  }
  std::optional<Opened> match_pack;
  if (wants("matching") && (!a.match_db.empty() || clips)) {
    Result<std::unique_ptr<bp::EvalSubject>> s = make_error("");
    if (!a.match_db.empty()) {
      auto mp = open_pack(a.match_db);
      if (!mp) return fail(kCmd, mp.error().message);
      match_pack.emplace(std::move(*mp));
      s = bb::make_matching_subject(match_pack->pack, a.matching);
      std::printf("matching: the MTCH section of %s\n", a.match_db.c_str());
    } else {
      s = bb::make_matching_subject(*clips, model->desc().skeleton, a.matching);
      std::printf("matching: a feature database built from the model's %zu clips\n", clips->clips().size());
    }
    if (!s) {
      if (explicit_methods) return fail(kCmd, "matching: " + s.error().message);
      std::printf("matching skipped: %s\n", s.error().message.c_str());
    } else {
      subjects.push_back(std::move(*s));
    }
  }
  if (subjects.empty()) return fail(kCmd, "no method to evaluate");
  if (!a.export_method.empty() &&
      std::none_of(subjects.begin(), subjects.end(), [&](const auto& s) { return s->name() == a.export_method; })) {
    return fail(kCmd, "--export-method '" + a.export_method + "' is not among the evaluated methods");
  }
  const std::string export_method = a.export_method.empty() ? subjects[0]->name() : a.export_method;

  std::vector<bp::EvalResult> results;
  for (const auto& s : subjects) {
    bp::EvalOptions so = o;
    so.record = !a.export_path.empty() && s->name() == export_method;
    so.record_seed = export_seed;
    auto r = bp::evaluate_method(*s, *skeleton, so);
    if (!r) return fail(kCmd, r.error().message);
    results.push_back(std::move(*r));
  }
  std::printf("%-13s %22s %11s %10s %9s %10s %14s %12s", "method", "task reward (mean±std)", "own reward", "own R_Q",
              "≤10° hit", "t→10° (s)", "pose var / μσ", "slide cm/fr");
  if (a.cleanup) std::printf(" %18s", "cleaned (cm/frame)");
  std::printf(" %10s\n", "step (µs)");
  for (const bp::EvalResult& r : results) {
    char own[32] = "-", own_q[32] = "-", var[32] = "n/a";
    if (std::isfinite(r.own_reward_mean)) std::snprintf(own, sizeof own, "%.1f", r.own_reward_mean);
    if (std::isfinite(r.own_quality_mean)) std::snprintf(own_q, sizeof own_q, "%.1f", r.own_quality_mean);
    if (std::isfinite(r.variance_mean)) std::snprintf(var, sizeof var, "%.3g", r.variance_mean);
    std::printf("%-13s %12.1f ± %-7.1f %11s %10s %8.0f%% %10.2f %14s %12.3f", r.name.c_str(), r.reward_mean,
                r.reward_std, own, own_q, 100.0 * r.reached_fraction, r.reach_seconds_mean, var, r.skate_cm_mean);
    if (a.cleanup) std::printf(" %18.3f", r.skate_cm_cleaned_mean);
    std::printf(" %10.1f\n", r.seconds_per_step * 1e6);
  }
  for (const bp::EvalResult& r : results) {
    if (r.rollout.frame_count() == 0) continue;
    if (auto e = bake::export_gltf(a.export_path, *skeleton, {r.rollout}, nullptr); !e) return fail(kCmd, e.error().message);
  }
  if (!a.curve.empty()) {
    std::string csv = "step,seconds";
    for (const auto& r : results) csv += ",heading_error_" + r.name;
    csv += "\n";
    for (size_t k = 0; k < results[0].curve.size(); ++k) {
      char b[64];
      std::snprintf(b, sizeof b, "%zu,%.4f", k, double(k) / double(o.rate));
      csv += b;
      for (const auto& r : results) {
        std::snprintf(b, sizeof b, ",%.5f", r.curve[k]);
        csv += b;
      }
      csv += "\n";
    }
    std::vector<std::byte> bytes(csv.size());
    for (size_t i = 0; i < csv.size(); ++i) bytes[i] = std::byte(static_cast<unsigned char>(csv[i]));
    if (auto ok = bake::write_file_atomic(a.curve, bytes); !ok) return fail(kCmd, ok.error().message);
  }
  if (!a.plot.empty()) {
    if (auto ok = write_curve_png(a.plot, results, o.rate); !ok) return fail(kCmd, ok.error().message);
  }
}

}  // namespace

void register_evaluate(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  auto* cmd = app.add_subcommand("evaluate",
                                 "Measure locomotion methods in one harness: the latent controller and the Fig. 6 "
                                 "baselines (task reward, heading error, pose quality, foot skate, step cost)");
  cmd->add_option("policy_pack", a->input, "pack with a PLCY policy and its LATM model and SKEL skeleton");
  cmd->add_option("--method", a->methods, "comma-separated: latent, fields, graph, matching (default: all available)");
  cmd->add_option("--policy", a->policy, "PLCY section name (default: the first)");
  cmd->add_option("--predictor", a->predictor, "latent controller: local, sparse, exact, both (local and exact) or all (side by side)");
  cmd->add_option("--character", a->character, "pack with the latent model's clips (default: the policy pack)");
  cmd->add_option("--match-db", a->match_db, "pack with an MTCH section (and its SKEL/CLIP/ROLE) for matching");
  cmd->add_option("--steps", a->steps, "steps per rollout (30 Hz)");
  cmd->add_option("--seeds", a->seeds, "rollouts (seeds)");
  cmd->add_option("--first-seed", a->first_seed, "first seed (e.g. hold out the seeds used for tuning)");
  cmd->add_option("--tasks", a->tasks, "CSV task script: header, then t,heading rows (strike policies: t,target_x,target_z)");
  cmd->add_option("--speed", a->speed, "HeadingTask speed in m/s (default: the example frames' median ground speed)");
  cmd->add_option("--curve", a->curve, "write the heading error after a change as CSV");
  cmd->add_option("--plot", a->plot, "write the heading error after a change as a PNG chart");
  cmd->add_flag("--cleanup", a->cleanup, "also run the poses through FootCleanup; skate side by side");
  cmd->add_flag("--no-pose-expansion", a->no_pose_expansion,
               "latent controller, local predictor: ignore the policy's pose-variance expansion (branch and bound on the exact s²)");
  cmd->add_flag("--stage", a->stage, "with --cleanup: run it as the ConstraintStage (conditional mean of the controller's model, then the cleanup)");
  cmd->add_option("--export", a->export_path, "write one rollout as glTF (.glb)");
  cmd->add_option("--export-method", a->export_method, "the method whose rollout --export writes (default: the first)");
  cmd->add_option("--export-seed", a->export_seed, "the seed whose rollout --export writes (default: --first-seed)");
  cmd->add_option("--field-k", a->field.neighbours, "motion fields: neighbours k (actions k + 1)");
  cmd->add_option("--field-pull", a->field.pull, "motion fields: pull towards the neighbours' next poses per step");
  cmd->add_option("--graph-quantile", a->graph.transition_quantile, "motion graph: transition distance quantile");
  cmd->add_option("--graph-min-jump", a->graph.min_jump, "motion graph: least frames between a transition's ends in one clip");
  cmd->add_option("--matching-adjust", a->matching.max_adjust,
                  "motion matching: most extra turn of the facing adjustment, rad/s (0: the clips' own turning)");
  cmd->callback([a] { run_evaluate(*a); });
}

}  // namespace anima::tools
