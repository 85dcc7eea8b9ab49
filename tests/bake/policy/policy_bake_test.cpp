// Policy bake: options, value iteration (a fixed point of the runtime's own Bellman backup),
// refinement, the value function's shape, the PLCY encoder and anima-bake policy / evaluate errors.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "../../test_util.h"
#include "anima/bake/policy/evaluate.h"
#include "anima/bake/manifest.h"
#include "anima/bake/policy/policy_bake.h"
#include "anima/core/sections.h"

namespace fs = std::filesystem;
using namespace anima;
namespace bp = anima::bake::policy;

namespace {

latent::LatentModel small_model(const fs::path& dir) {
  const std::string h = (dir / "h.anpk").string(), m = (dir / "m.anpk").string();
  REQUIRE(test::run_bake("author humanoid -o " + h, dir).status == 0);
  REQUIRE(test::run_bake("embed " + h + " --clips walk,walk_turn_left_sharp,walk_turn_right_sharp "
                         "--no-mirror --iterations 60 --quiet -o " + m, dir).status == 0);
  auto bytes = read_file_bytes(m).value();
  auto pack = Pack::open(bytes).value();
  return std::move(latent::read_latent_model(pack).value());
}

}  // namespace

TEST_CASE("policy options: every key parses its default, bad keys and values are refused") {
  bp::PolicyBakeOptions o;
  CHECK(bp::set_policy_option(o, "discount", "0.95").ok());
  CHECK(o.params.discount == doctest::Approx(0.95f));
  CHECK(bp::set_policy_option(o, "neighbours", "12").ok());
  CHECK(o.params.neighbours == 12);
  CHECK_FALSE(bp::set_policy_option(o, "discount", "1.5").ok());
  CHECK_FALSE(bp::set_policy_option(o, "neighbours", "0").ok());
  CHECK_FALSE(bp::set_policy_option(o, "grid", "nan").ok());
  auto unknown = bp::set_policy_option(o, "gamma", "0.9");
  REQUIRE_FALSE(unknown.ok());
  CHECK(unknown.error().message.find("unknown key 'gamma'") != std::string::npos);
  const std::string help = bp::policy_option_help();
  for (const std::string& k : bp::policy_option_keys()) {
    CHECK(help.find(k + " (") != std::string::npos);
  }
}

TEST_CASE("value iteration: the values are a fixed point of the runtime's backup; refinement adds samples") {
  const fs::path dir = test::scratch_dir("policy_bake");
  const latent::LatentModel model = small_model(dir);
  bp::PolicyBakeOptions o;
  o.refine_steps = 1;
  o.rollouts = 10;
  o.threads = 2;
  std::vector<bp::PolicyProgress> progress;
  o.progress = [&](const bp::PolicyProgress& p) { progress.push_back(p); };
  auto r = bp::bake_policy(model, "m", o);
  REQUIRE(r.ok());
  const control::PolicyDesc& d = r->desc;
  int examples = 0;
  for (const auto& c : model.desc().clips) examples += c.count - 1;
  REQUIRE(r->steps.size() == 2);
  CHECK(r->steps[0].samples == examples);
  CHECK(r->steps[0].added > 0);
  CHECK(r->steps[0].added <= (examples + 1) / 2);
  CHECK(d.sample_count() == examples + r->steps[0].added);
  CHECK(r->steps[1].residual < o.tolerance);
  CHECK(progress.back().phase == std::string("done"));
  CHECK(r->mu_sigma > r->mu_sigma_examples);  // midpoints lie between the examples

  // Bellman error at the samples: V_i ≈ max_a R + R_Q + γ V̂(a) evaluated by the runtime functions
  // (exact predictor, brute-force kNN) — the bake's nanoflann transitions agree with them.
  auto policy = control::Policy::create(model, d);
  REQUIRE(policy.ok());
  const int q = model.latent_dim();
  control::ControlWorkspace ws(*policy);
  const double bound = 3 * o.tolerance;  // sweeps stop below the tolerance
  double worst = 0;
  for (int i = 0; i < policy->sample_count(); i += 11) {
    const float* s = policy->sample(i).data();
    std::vector<float> xp(static_cast<size_t>(q));
    for (int c = 0; c < q; ++c) xp[size_t(c)] = s[c] - s[q + c];
    control::ActionSet acts;
    REQUIRE(control::build_actions(*policy, std::span<const float>(s, size_t(q)), xp,
                                   control::Predictor::kExact, ws, acts));
    for (int g = 0; g < d.cells(); g += 5) {
      const float theta = d.grid_min[0] + (d.grid_max[0] - d.grid_min[0]) * float(g) / float(d.grid[0]);
      const control::Choice ch = control::choose_action(*policy, std::span<const float>(s, size_t(q)), acts,
                                                        std::span<const float>(&theta, 1),
                                                        control::Predictor::kExact, ws);
      worst = std::max(worst, std::fabs(double(ch.score) - d.values[size_t(i * d.cells() + g)]));
    }
  }
  MESSAGE("worst Bellman residual at the samples " << worst << " (bound " << bound << ")");
  CHECK(worst < bound);

  // Walking straight ahead is worth most when the desired heading is ahead: at the first example
  // (the straight walk) V peaks at θ = 0 and is lowest behind.
  const float* v = &d.values[0];
  const int ahead = d.grid[0] / 2, behind = 0;
  CHECK(v[ahead] > v[behind]);
}

TEST_CASE("anima-bake policy and evaluate: outputs, reports, one-line errors, nothing partial") {
  const fs::path dir = test::scratch_dir("policy_cli");
  small_model(dir);
  const std::string m = (dir / "m.anpk").string(), p = (dir / "p.anpk").string();
  auto ok = test::run_bake("policy " + m + " -o " + p + " --set refine_steps=0 --report " +
                               (dir / "r.json").string(), dir);
  INFO(ok.err);
  REQUIRE(ok.status == 0);
  CHECK(ok.out.find("policy 'p' for model 'm'") != std::string::npos);
  CHECK(ok.err.find("Bellman residual") != std::string::npos);
  CHECK(test::read_text(dir / "r.json").find("\"mu_sigma\"") != std::string::npos);
  auto dump = test::run_bake("dump " + p, dir);
  CHECK(dump.out.find("latent controller policy, task heading, for latent model 'm'") != std::string::npos);
  // A heading policy carries the degree-8 pose-variance expansion around every frame by default
  // (printed, reported, dumped); pose_degree=0 stores none.
  CHECK(ok.out.find("pose variance: degree-8 expansions (") != std::string::npos);
  CHECK(test::read_text(dir / "r.json").find("\"pose_expansion\": {\"degree\": 8,") != std::string::npos);
  CHECK(dump.out.find("pose variance: expansions of degree 8") != std::string::npos);
  const std::string p0 = (dir / "p0.anpk").string();
  auto off = test::run_bake("policy " + m + " -o " + p0 + " --set refine_steps=0 --set pose_degree=0", dir);
  REQUIRE(off.status == 0);
  CHECK(off.out.find("pose variance:") == std::string::npos);
  CHECK(test::run_bake("dump " + p0, dir).out.find("pose variance: exact (no expansion)") != std::string::npos);
  auto too_many = test::run_bake("policy " + m + " -o " + (dir / "bad.anpk").string() +
                                     " --set refine_steps=0 --set pose_degree=17", dir);
  CHECK(too_many.status != 0);
  CHECK(too_many.err.find("pose_degree") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "bad.anpk"));
  CHECK(test::run_bake("evaluate " + p + " --seeds 1 --steps 30 --predictor local --no-pose-expansion", dir).status == 0);

  auto ev = test::run_bake("evaluate " + p + " --seeds 2 --steps 100 --predictor both --curve " +
                               (dir / "c.csv").string(), dir);
  INFO(ev.err);
  REQUIRE(ev.status == 0);
  CHECK(ev.out.find("local") != std::string::npos);
  CHECK(ev.out.find("exact") != std::string::npos);
  CHECK(test::read_text(dir / "c.csv").rfind("step,seconds,heading_error_latent-local,heading_error_latent-exact\n", 0) == 0);
  test::write_text(dir / "tasks.csv", "t,heading\n0,0.5\n2,-1\n");
  CHECK(test::run_bake("evaluate " + p + " --seeds 1 --steps 90 --tasks " + (dir / "tasks.csv").string(), dir).status == 0);
  auto cleaned = test::run_bake("evaluate " + p + " --seeds 1 --steps 60 --cleanup --export " +
                                    (dir / "rollout.glb").string(), dir);
  INFO(cleaned.err);
  REQUIRE(cleaned.status == 0);
  CHECK(cleaned.out.find("cleaned (cm/frame)") != std::string::npos);
  CHECK(test::read_text(dir / "rollout.glb").rfind("glTF", 0) == 0);

  // Errors: one line, exit 1, no output.
  const std::string h = (dir / "h.anpk").string(), out = (dir / "none.anpk").string();
  auto no_model = test::run_bake("policy " + h + " -o " + out, dir);
  CHECK(no_model.status == 1);
  CHECK(no_model.err.rfind("anima-bake policy: ", 0) == 0);
  CHECK(no_model.err.find("no LATM section") != std::string::npos);
  CHECK(std::count(no_model.err.begin(), no_model.err.end(), '\n') == 1);
  auto bad_key = test::run_bake("policy " + m + " -o " + out + " --set gamma=1", dir);
  CHECK(bad_key.status == 1);
  CHECK(bad_key.err.find("unknown key 'gamma'") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  test::write_text(dir / "bad.csv", "t,heading\n0,zero\n");
  auto bad_tasks = test::run_bake("evaluate " + p + " --tasks " + (dir / "bad.csv").string(), dir);
  CHECK(bad_tasks.status == 1);
  CHECK(bad_tasks.err.find("bad.csv:2: expected 't,heading'") != std::string::npos);
  fs::create_directories(dir / "a_folder.glb");  // an --export path that cannot be written
  auto bad_export = test::run_bake("evaluate " + p + " --seeds 1 --steps 30 --export " +
                                       (dir / "a_folder.glb").string(), dir);
  CHECK(bad_export.status == 1);
  CHECK(bad_export.err.rfind("anima-bake evaluate: ", 0) == 0);
  CHECK(std::count(bad_export.err.begin(), bad_export.err.end(), '\n') == 1);
  CHECK(fs::is_directory(dir / "a_folder.glb"));
  auto no_policy = test::run_bake("evaluate " + m, dir);
  CHECK(no_policy.status == 1);
  CHECK(no_policy.err.find("no PLCY section") != std::string::npos);

  // The strike task: a striking joint is required and must exist; one-line errors, no output.
  auto no_joint = test::run_bake("policy " + m + " -o " + out + " --task strike", dir);
  CHECK(no_joint.status == 1);
  CHECK(no_joint.err == "anima-bake policy: policy options: the strike task needs a striking joint (--set joint=NAME)\n");
  auto bad_joint = test::run_bake("policy " + m + " -o " + out + " --task strike --set joint=Tail", dir);
  CHECK(bad_joint.status == 1);
  CHECK(bad_joint.err.find("the skeleton has no joint 'Tail'") != std::string::npos);
  auto bad_task = test::run_bake("policy " + m + " -o " + out + " --task dance", dir);
  CHECK(bad_task.status == 1);
  CHECK(bad_task.err.find("expected heading or strike") != std::string::npos);
  auto bad_grid = test::run_bake("policy " + m + " -o " + out + " --task strike --set joint=RightHand"
                                 " --set distance_min=1 --set distance_max=0.5", dir);
  CHECK(bad_grid.status == 1);
  CHECK(bad_grid.err.find("distance_max > distance_min") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  // A strike policy (on the walk model: the bake does not care what the clips are), its dump
  // and its evaluation: told and blind rows for each predictor.
  const std::string sp = (dir / "strike.anpk").string();
  auto strike = test::run_bake("policy " + m + " -o " + sp + " --task strike --set joint=RightHand"
                               " --set refine_steps=0 --set distance_grid=3 --set angle_grid=3"
                               " --report " + (dir / "s.json").string(), dir);
  INFO(strike.err);
  REQUIRE(strike.status == 0);
  CHECK(strike.out.find("samples x 9 cells") != std::string::npos);
  CHECK(test::read_text(dir / "s.json").find("\"strike_peak_speed\"") != std::string::npos);
  auto sdump = test::run_bake("dump " + sp, dir);
  CHECK(sdump.out.find("task strike") != std::string::npos);
  CHECK(sdump.out.find("pose variance: exact (no expansion)") != std::string::npos);  // -1: none for strikes
  CHECK(sdump.out.find("striking joint") != std::string::npos);
  auto sev = test::run_bake("evaluate " + sp + " --seeds 2 --steps 60 --predictor both", dir);
  INFO(sev.err);
  REQUIRE(sev.status == 0);
  for (const char* row : {"\nlatent-local ", "\nlatent-local blind ", "\nlatent-exact ", "\nlatent-exact blind "}) {
    CHECK_MESSAGE(sev.out.find(row) != std::string::npos, row);
  }
  CHECK(sev.out.find("%/2 ") != std::string::npos);  // 2 s per seed, a target every 2-5 s: 1 per seed
  // A strike script (world targets, the same for every seed) and the told rollout as glTF.
  test::write_text(dir / "targets.csv", "t,target_x,target_z\n0,0,0.5\n1,-0.2,0.4\n1.5,0.1,0.6\n");
  const std::string sglb = (dir / "strike.glb").string();
  auto scripted = test::run_bake("evaluate " + sp + " --seeds 2 --first-seed 100 --steps 60 --predictor both --tasks " +
                                     (dir / "targets.csv").string() + " --export " + sglb + " --export-method latent-exact", dir);
  INFO(scripted.err);
  REQUIRE(scripted.status == 0);
  CHECK(scripted.out.find("seeds 100..101 x 60 steps, " + (dir / "targets.csv").string()) != std::string::npos);
  CHECK(scripted.out.find("%/6 ") != std::string::npos);  // 3 scripted targets in 2 s, 2 seeds
  CHECK(test::read_text(dir / "strike.glb").rfind("glTF", 0) == 0);
  // Bad strike scripts and flags: one line, exit 1, nothing written.
  const std::string none_glb = (dir / "none.glb").string();
  const std::pair<std::string, std::string> bad_scripts[] = {
      {"t,target_x,target_z\n0,0.5\n", "bad_strike.csv:2: expected 't,target_x,target_z'"},
      {"t,target_x,target_z\n0,0,nan\n", "bad_strike.csv:2: expected 't,target_x,target_z'"},
      {"t,target_x,target_z\n1,0,0.5\n1,0,0.4\n", "bad_strike.csv:3: times must start at >= 0 and increase"},
      {"t,target_x,target_z\n", "bad_strike.csv: no 't,target_x,target_z' rows"}};
  for (const auto& [text, message] : bad_scripts) {
    test::write_text(dir / "bad_strike.csv", text);
    auto bad = test::run_bake("evaluate " + sp + " --tasks " + (dir / "bad_strike.csv").string() + " --export " + none_glb, dir);
    CHECK(bad.status == 1);
    CHECK_MESSAGE(bad.err.find(message) != std::string::npos, bad.err);
    CHECK(std::count(bad.err.begin(), bad.err.end(), '\n') == 1);
  }
  for (const std::string& flags : {std::string("--method fields"), std::string("--curve c2.csv"), "--export " + none_glb + " --export-method graph"}) {
    auto bad = test::run_bake("evaluate " + sp + " --seeds 1 --steps 30 " + flags, dir);
    CHECK_MESSAGE(bad.status == 1, flags);
    CHECK(bad.err.rfind("anima-bake evaluate: ", 0) == 0);
    CHECK(std::count(bad.err.begin(), bad.err.end(), '\n') == 1);
  }
  CHECK_FALSE(fs::exists(none_glb));
  CHECK_FALSE(fs::exists(dir / "c2.csv"));

  // The library: a script's targets are scored in the world frame; the rollout is recorded.
  auto sbytes = read_file_bytes(sp).value();
  auto spack = Pack::open(sbytes).value();
  auto bound = control::read_pack_policy(spack, "").value();
  bp::EvalOptions o;
  o.steps = 90;
  o.seeds = 2;
  o.first_seed = 100;
  o.strike_script = bp::parse_strike_script("t,target_x,target_z\n0,0,0.5\n2,-0.3,0.3\n", "s.csv").value();
  o.record = true;
  o.record_seed = 101;
  auto told = bp::evaluate_strike_policy(*bound.policy, bound.skeleton, o).value();
  CHECK(told.targets == 4);  // two scripted targets per seed
  REQUIRE(told.rollout.frame_count() == 90);
  CHECK(glm::length(told.rollout.root_track()[0].position) < 0.1f);  // starts at the origin
  // The same script, but every target 10 m further: out of reach in 3 s (this policy walks; the
  // model's clips are walks), so never hit, and scored against the script's own targets.
  o.strike_script = bp::parse_strike_script("t,target_x,target_z\n0,0,10.5\n2,-0.3,10.3\n", "far.csv").value();
  auto far = bp::evaluate_strike_policy(*bound.policy, bound.skeleton, o).value();
  CHECK(far.hit_rate == 0.0);
  CHECK(far.closest_mean > told.closest_mean + 4.0);
  CHECK(far.reward_mean < told.reward_mean);
  // seeds 100..101 are not seeds 0..1: the start samples differ
  o.first_seed = 0;
  o.record_seed = 1;
  o.strike_script = bp::parse_strike_script("t,target_x,target_z\n0,0,0.5\n2,-0.3,0.3\n", "s.csv").value();
  auto other = bp::evaluate_strike_policy(*bound.policy, bound.skeleton, o).value();
  CHECK(other.rollout.frame_count() == 90);
  CHECK(other.closest_mean != told.closest_mean);
}

TEST_CASE("evaluate with cleanup: the controller's planted toes slide less in the same rollouts") {
  const fs::path dir = test::scratch_dir("policy_eval_cleanup");
  const latent::LatentModel model = small_model(dir);
  bp::PolicyBakeOptions po;
  po.refine_steps = 0;
  po.threads = 2;
  auto baked = bp::bake_policy(model, "m", po);
  REQUIRE(baked.ok());
  auto policy = control::Policy::create(model, baked->desc, "p");
  REQUIRE(policy.ok());
  auto bytes = read_file_bytes((dir / "m.anpk").string()).value();
  auto pack = Pack::open(bytes).value();
  auto skeleton = read_skeleton(pack, model.desc().skeleton);
  REQUIRE(skeleton.ok());
  bp::EvalOptions o;
  o.steps = 240;
  o.seeds = 2;
  auto plain = bp::evaluate_policy(*policy, *skeleton, o);
  REQUIRE(plain.ok());
  o.cleanup = true;
  o.record = true;
  auto cleaned = bp::evaluate_policy(*policy, *skeleton, o);
  REQUIRE(cleaned.ok());
  // The cleanup is applied after the controller: the rollouts themselves are the same.
  CHECK(cleaned->reward_mean == plain->reward_mean);
  CHECK(cleaned->skate_cm_mean == plain->skate_cm_mean);
  CHECK(plain->skate_cm_cleaned_mean == 0.0);
  long long contacts = 0;
  for (const auto& r : cleaned->rollouts) contacts += r.contact_frames_cleaned;
  CHECK(contacts > 100);
  MESSAGE("toe slide per contact frame: ", cleaned->skate_cm_mean, " cm raw, ",
          cleaned->skate_cm_cleaned_mean, " cm cleaned");
  CHECK(cleaned->skate_cm_mean > 0.15);  // the raw rollout does slide (0.34 cm when written)
  CHECK(cleaned->skate_cm_cleaned_mean < 0.3 * cleaned->skate_cm_mean);
  // The first seed's shown (cleaned) poses as a clip with its root track.
  CHECK(cleaned->rollout.frame_count() == o.steps);
  CHECK(cleaned->rollout.has_root_motion());
  CHECK(plain->rollout.frame_count() == 0);
  // The controller's own quality term: R_Q = -c_x |x' - f_x|^2 / f_σx - c_y s^2 <= 0 per step,
  // and not zero (the chosen poses have some variance).
  for (const auto& r : plain->rollouts) {
    CHECK(std::isfinite(r.own_quality));
    CHECK(r.own_quality < 0.0);
  }
}

TEST_CASE("policy step: the manifest accepts exactly the keys of anima-bake policy --set") {
  std::set<std::string> manifest(std::begin(anima::bake::kPolicyOptionKeys),
                                 std::end(anima::bake::kPolicyOptionKeys));
  const std::vector<std::string> keys = bp::policy_option_keys();
  CHECK(manifest == std::set<std::string>(keys.begin(), keys.end()));
}
