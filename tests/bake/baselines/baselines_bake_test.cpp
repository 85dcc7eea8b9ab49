// The evaluation harness with every locomotion method (bake/policy evaluate.h, bake/baselines):
// determinism, the root-track reward against the latent controller's own, the motion-field and
// motion-graph controllers following a constant heading, and `anima-bake evaluate`'s errors.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "../../test_util.h"
#include "anima/bake/baselines/baselines.h"
#include "anima/bake/policy/evaluate.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"

using namespace anima;
namespace bp = anima::bake::policy;
namespace bb = anima::bake::baselines;
namespace fs = std::filesystem;

namespace {

// A small walk model and policy (CLI: author, embed 60 iterations, policy without refinement).
struct Fixture {
  fs::path dir;
  std::string humanoid, model, policy;
  std::vector<std::byte> policy_bytes, humanoid_bytes;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.dir = test::scratch_dir("baselines_bake");
    x.humanoid = (x.dir / "h.anpk").string();
    x.model = (x.dir / "m.anpk").string();
    x.policy = (x.dir / "p.anpk").string();
    REQUIRE(test::run_bake("author humanoid -o " + x.humanoid, x.dir).status == 0);
    auto e = test::run_bake("embed " + x.humanoid + " --clips walk,walk_turn_left_sharp,walk_turn_right_sharp "
                            "--no-mirror --iterations 60 --quiet -o " + x.model, x.dir);
    REQUIRE_MESSAGE(e.status == 0, e.err);
    auto p = test::run_bake("policy " + x.model + " -o " + x.policy + " --set refine_steps=0 --quiet", x.dir);
    REQUIRE_MESSAGE(p.status == 0, p.err);
    x.policy_bytes = read_file_bytes(x.policy).value();
    x.humanoid_bytes = read_file_bytes(x.humanoid).value();
    return x;
  }();
  return f;
}

struct Loaded {
  Pack pack, clips_pack;
  latent::LatentModel model;
  Skeleton skeleton;
  std::unique_ptr<control::Policy> policy;
  std::unique_ptr<CharacterModel> clips;
  std::unique_ptr<anima::baselines::ExampleSet> examples;
};

std::unique_ptr<Loaded> load() {
  const Fixture& f = fixture();
  auto l = std::make_unique<Loaded>();
  l->pack = Pack::open(f.policy_bytes).value();
  l->clips_pack = Pack::open(f.humanoid_bytes).value();
  l->model = latent::read_latent_model(l->pack).value();
  l->skeleton = read_skeleton(l->pack, l->model.desc().skeleton).value();
  auto desc = control::read_policy(l->pack).value();
  l->policy = std::make_unique<control::Policy>(control::Policy::create(l->model, std::move(desc), "p").value());
  auto clips = bb::latent_training_clips(l->model, l->clips_pack, l->skeleton);
  REQUIRE_MESSAGE(clips.ok(), (clips.ok() ? "" : clips.error().message));
  l->clips = std::make_unique<CharacterModel>(std::move(*clips));
  auto ex = anima::baselines::ExampleSet::create(*l->clips);
  REQUIRE_MESSAGE(ex.ok(), (ex.ok() ? "" : ex.error().message));
  l->examples = std::make_unique<anima::baselines::ExampleSet>(std::move(*ex));
  return l;
}

}  // namespace

TEST_CASE("harness: the same seeds give identical results, for the latent controller and a baseline") {
  auto l = load();
  CHECK(l->clips->clips().size() == 3);
  bp::EvalOptions o;
  o.steps = 150;
  o.seeds = 2;
  o.first_seed = 3;
  o.kappa = l->policy->params().kappa;
  bp::LatentSubject latent(*l->policy, l->skeleton, {});
  auto graph = bb::make_graph_subject(*l->examples, {});
  REQUIRE(graph.ok());
  for (const bp::EvalSubject* s : {static_cast<const bp::EvalSubject*>(&latent), static_cast<const bp::EvalSubject*>(graph->get())}) {
    auto a = bp::evaluate_method(*s, l->skeleton, o);
    auto b = bp::evaluate_method(*s, l->skeleton, o);
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    CHECK(a->reward_mean == b->reward_mean);
    CHECK(a->curve == b->curve);
    CHECK(a->skate_cm_mean == b->skate_cm_mean);
    CHECK(a->rollouts[1].reward == b->rollouts[1].reward);
    CHECK(a->rollouts[0].reward != a->rollouts[1].reward);  // different seeds, different tasks
  }
  // Every method sees the same heading changes for a seed.
  const auto s3 = bp::eval_task_script(o, 3), s4 = bp::eval_task_script(o, 4);
  CHECK(s3.size() >= 2);
  CHECK(s3[0].heading != s4[0].heading);
  CHECK(bp::eval_task_script(o, 3)[1].t == s3[1].t);
}

TEST_CASE("harness: the root-track reward equals the latent controller's own reward") {
  auto l = load();
  for (control::Predictor p : {control::Predictor::kLocal, control::Predictor::kExact}) {
    bp::EvalOptions o;
    o.steps = 300;
    o.seeds = 2;
    o.controller.predictor = p;
    auto r = bp::evaluate_policy(*l->policy, l->skeleton, o);
    REQUIRE(r.ok());
    for (const bp::EvalRollout& x : r->rollouts) {
      MESSAGE(std::string(control::predictor_name(p)), ": root track ", x.reward, ", own ", x.own_reward);
      // The method interface shows a step one frame after it is chosen, so the two sums differ
      // by the frames around each heading change (a few per 300 steps), never more.
      CHECK(std::fabs(x.reward - x.own_reward) < 0.02 * o.steps);
      CHECK(x.reward > 0.0);
    }
    CHECK(std::isfinite(r->variance_mean));
    CHECK(r->variance_mean > 0.0);
  }
}

TEST_CASE("baselines: motion fields and the motion graph follow a constant heading") {
  // The default walk model's five clips (walk, gentle and sharp turns both ways); no latent model.
  const fs::path dir = test::scratch_dir("baselines_heading");
  REQUIRE(test::run_bake("author humanoid -o " + (dir / "h.anpk").string(), dir).status == 0);
  const auto bytes = read_file_bytes((dir / "h.anpk").string()).value();
  const Pack pack = Pack::open(bytes).value();
  auto all = CharacterModel::from_pack(pack).value();
  std::vector<Clip> walks;
  for (const Clip& c : all.clips()) {
    if (c.name().rfind("walk", 0) == 0) walks.push_back(clip_extract_root_motion(c));
  }
  REQUIRE(walks.size() == 5);
  const CharacterModel model = CharacterModel::create("walk", all.skeleton(), std::move(walks)).value();
  auto examples = anima::baselines::ExampleSet::create(model);
  REQUIRE(examples.ok());
  bp::EvalOptions o;
  o.steps = 240;  // 8 s
  o.seeds = 2;
  o.curve_seconds = 8.0f;
  o.script = {{0.0f, 1.2f}};  // 69 degrees left of the start
  bb::ValueIterationReport rep;
  auto field = bb::make_field_subject(*examples, {}, {}, &rep);
  REQUIRE(field.ok());
  CHECK(rep.residual < 1e-3);
  auto graph = bb::make_graph_subject(*examples, {}, {}, &rep);
  REQUIRE(graph.ok());
  CHECK(rep.residual < 1e-3);
  for (const auto* s : {field->get(), graph->get()}) {
    auto r = bp::evaluate_method(*s, model.skeleton(), o);
    REQUIRE(r.ok());
    double late = 0;
    int n = 0;
    for (size_t k = 90; k < r->curve.size(); ++k, ++n) late += r->curve[k];
    late /= n;
    MESSAGE(r->name, ": mean heading error after 3 s ", late * 57.3, " deg, at 0 s ", r->curve[0] * 57.3);
    CHECK(late < 0.05);  // rad, 3 degrees (0.1-0.2 degrees when written)
    CHECK(r->curve[0] > 0.8);
    CHECK(r->reached_fraction == 1.0);
    CHECK(std::isnan(r->variance_mean));  // not a latent method
  }
}

TEST_CASE("anima-bake evaluate: every method in one table, curve CSV and PNG, one-line errors") {
  const Fixture& f = fixture();
  const fs::path dir = f.dir;
  auto ok = test::run_bake("evaluate " + f.policy + " --character " + f.humanoid + " --seeds 1 --steps 60 --curve " +
                               (dir / "c.csv").string() + " --plot " + (dir / "c.png").string() +
                               " --export " + (dir / "r.glb").string() + " --export-method graph",
                           dir);
  REQUIRE_MESSAGE(ok.status == 0, ok.err);
  for (const char* m : {"latent-local", "fields", "graph", "matching"}) CHECK(ok.out.find(m) != std::string::npos);
  const std::string csv = test::read_text(dir / "c.csv");
  CHECK(csv.rfind("step,seconds,heading_error_latent-local,heading_error_fields,heading_error_graph,heading_error_matching\n", 0) == 0);
  CHECK(fs::file_size(dir / "c.png") > 1000);
  CHECK(fs::file_size(dir / "r.glb") > 1000);
  const std::string policy = f.policy, chars = " --character " + f.humanoid;
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"evaluate " + policy + " --method latent,walk", "unknown method 'walk'"},
      {"evaluate " + policy + " --predictor fast", "--predictor must be"},
      {"evaluate " + policy + " --seeds 0", "--seeds must be positive"},
      {"evaluate " + policy + " --seeds 2 --export-seed 5 --export x.glb", "--export-seed"},
      {"evaluate " + policy + " --method fields", "--character"},  // the policy pack holds no clips
      {"evaluate " + policy + chars + " --method fields --field-k 0", "neighbours must be"},
      {"evaluate " + policy + chars + " --method graph --graph-quantile 2", "transition_quantile"},
      {"evaluate " + policy + chars + " --method latent --export-method graph --export x.glb", "not among"},
      {"evaluate " + policy + " --character " + (dir / "missing.anpk").string(), "missing.anpk"},
  };
  for (const auto& [args, what] : bad) {
    auto r = test::run_bake(args, dir);
    CHECK_MESSAGE(r.status == 1, args);
    CHECK_MESSAGE(r.err.rfind("anima-bake evaluate: ", 0) == 0, r.err);
    CHECK_MESSAGE(r.err.find(what) != std::string::npos, r.err);
    CHECK_MESSAGE(std::count(r.err.begin(), r.err.end(), '\n') == 1, r.err);
  }
  CHECK_FALSE(fs::exists(dir / "x.glb"));
}
