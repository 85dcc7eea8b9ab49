// Runtime latent controllers: the PLCY section and its binding, the action set, the local
// predictor against the exact one, and the controller as a motion method (deterministic,
// allocation-free, frame-rate independent). The policy is baked by anima-bake from the authored
// walk and sharp turns (a small model, 60 iterations: seconds, not a quality controller).
#define ANIMA_ALLOC_COUNTER_DEFINE
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "../../alloc_counter.h"
#include "../../test_util.h"
#include "anima/character/frame.h"
#include "anima/control/controller.h"
#include "anima/control/switcher.h"
#include "anima/core/pose.h"
#include "anima/core/sections.h"

namespace fs = std::filesystem;
using namespace anima;

namespace {

struct Baked {
  std::vector<std::byte> bytes;
  Pack pack;
  latent::LatentModel model;
  Skeleton skeleton;
  control::PolicyDesc desc;
};

// Bakes humanoid -> small model of `clips` (named `model`) -> policy into `dir` and loads it.
Baked bake_small(const fs::path& dir,
                 const std::string& clips = "walk,walk_turn_left_sharp,walk_turn_right_sharp",
                 const std::string& model = "m") {
  const std::string h = (dir / "h.anpk").string(), m = (dir / (model + ".anpk")).string(),
                    p = (dir / (model + "_p.anpk")).string();
  if (!fs::exists(h)) REQUIRE(test::run_bake("author humanoid -o " + h, dir).status == 0);
  REQUIRE(test::run_bake("embed " + h + " --clips " + clips +
                         " --no-mirror --iterations 60 --quiet -o " + m, dir).status == 0);
  const auto run = test::run_bake("policy " + m + " -o " + p +
                                  " --set refine_steps=1 --set rollouts=10 --set threads=2 --quiet", dir);
  INFO(run.err);
  REQUIRE(run.status == 0);
  Baked b;
  b.bytes = read_file_bytes(p).value();
  auto pack = Pack::open(b.bytes);
  REQUIRE(pack.ok());
  b.pack = std::move(*pack);
  auto desc = control::read_policy(b.pack);
  REQUIRE(desc.ok());
  b.desc = std::move(*desc);
  b.model = std::move(latent::read_latent_model(b.pack, b.desc.model).value());
  b.skeleton = std::move(read_skeleton(b.pack).value());
  return b;
}

}  // namespace

TEST_CASE("policy section: binds to its model, refuses another model and bad payloads") {
  const fs::path dir = test::scratch_dir("control_policy");
  Baked b = bake_small(dir);
  CHECK(b.desc.model == "m");
  CHECK(b.desc.task == control::TaskKind::kHeading);
  CHECK(b.desc.sample_count() > b.model.frame_count() - 3 * 2);  // examples + refinement
  auto policy = control::Policy::create(b.model, b.desc);
  REQUIRE(policy.ok());
  CHECK(policy->sample_count() == b.desc.sample_count());

  // A model with one latent coordinate changed is another model.
  latent::LatentModelDesc other = b.model.desc();
  other.x[0] += 1e-3;
  auto changed = latent::LatentModel::create(other);
  REQUIRE(changed.ok());
  auto refused = control::Policy::create(*changed, b.desc, "walk_policy");
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("policy 'walk_policy': was baked for latent model 'm'") == 0);

  // Truncations and a bumped version are refused with a message, never a crash.
  const PackSection* s = b.pack.find(control::kSectionPolicy);
  REQUIRE(s);
  for (size_t cut : {size_t(0), size_t(7), size_t(40), s->data.size() / 2, s->data.size() - 1}) {
    PackSection t = *s;
    t.data = s->data.first(cut);
    auto r = control::decode_policy(t);
    CHECK_FALSE(r.ok());
    if (!r.ok()) CHECK(r.error().message.find("PLCY") != std::string::npos);
  }
  PackSection v4 = *s;
  v4.version = 4;
  CHECK_FALSE(control::decode_policy(v4).ok());
  // A NaN value is refused: the last value (before the v3 expansion block: its anchors and its
  // coefficients, each padded to 16 bytes) and the first expansion coefficient.
  const control::PoseExpansion& pe = b.desc.pose_expansion;
  auto pad16 = [](size_t n) { return (n + 15) / 16 * 16; };
  const size_t coefficients = s->data.size() - pad16(8 * pe.coefficients.size());
  const size_t block = coefficients - pad16(12 + 4 * pe.anchors.size());
  const size_t last_value = block - pad16(4 * b.desc.values.size()) + 4 * (b.desc.values.size() - 1);
  const float nan = std::nanf("");
  const double nan64 = std::nan("");
  for (const auto& [at, bytes] : {std::pair<size_t, const void*>{last_value, &nan}, {coefficients, &nan64}}) {
    std::vector<std::byte> bad(s->data.begin(), s->data.end());
    std::memcpy(bad.data() + at, bytes, at == coefficients ? 8 : 4);
    PackSection t = *s;
    t.data = bad;
    auto r = control::decode_policy(t);
    CHECK_FALSE(r.ok());
    if (!r.ok()) CHECK(r.error().message.find("non-finite") != std::string::npos);
  }
}

TEST_CASE("action set: 17 actions around the dynamics mean, the local predictor follows the exact one") {
  const fs::path dir = test::scratch_dir("control_actions");
  Baked b = bake_small(dir);
  control::LocalOptions capped;  // capped: the local pose variance is computed (as the bound)
  capped.pose_expansion = false;
  capped.exact_pose_evaluations = 2;
  auto policy = control::Policy::create(b.model, b.desc, "policy", capped);
  REQUIRE(policy.ok());
  const int q = b.model.latent_dim();
  control::ControlWorkspace ws(*policy);
  double worst_root = 0, worst_var = 0, scale_root = 0;
  for (int i = 0; i < policy->sample_count() && i < b.model.frame_count() - 3; i += 7) {
    const float* s = policy->sample(i).data();
    std::vector<float> xp(static_cast<size_t>(q));
    for (int c = 0; c < q; ++c) xp[size_t(c)] = s[c] - s[q + c];
    control::ActionSet exact, local;
    REQUIRE(control::build_actions(*policy, std::span<const float>(s, size_t(q)), xp,
                                   control::Predictor::kExact, ws, exact));
    REQUIRE(control::build_actions(*policy, std::span<const float>(s, size_t(q)), xp,
                                   control::Predictor::kLocal, ws, local));
    CHECK(exact.count == control::kMaxActions);
    REQUIRE(local.count == exact.count);
    // Ring points lie at the radius, orthogonal to the mean step.
    for (int a = 1; a < exact.count; ++a) {
      double r2 = 0, dot = 0, step2 = 0;
      for (int c = 0; c < q; ++c) {
        const double d = exact.actions[a].x[c] - exact.mean[c], st = exact.mean[c] - s[c];
        r2 += d * d;
        dot += d * st;
        step2 += st * st;
      }
      CHECK(std::sqrt(r2) == doctest::Approx(exact.radius).epsilon(1e-3));
      CHECK(std::fabs(dot) <= 1e-3 * std::sqrt(r2 * step2) + 1e-9);
      CHECK(exact.actions[a].quality < 0.0f);
    }
    for (int a = 0; a < exact.count; ++a) {
      for (int c = 0; c < 3; ++c) {
        worst_root = std::max(worst_root, double(std::fabs(exact.actions[a].root[c] - local.actions[a].root[c])));
        scale_root = std::max(scale_root, double(std::fabs(exact.actions[a].root[c])));
      }
      const double ve = exact.actions[a].pose_variance, vl = local.actions[a].pose_variance;
      // A local GP conditions on fewer points: its variance is never below the exact one.
      CHECK(vl >= ve * (1 - 1e-6) - 1e-12);
      worst_var = std::max(worst_var, (vl - ve) / (b.model.desc().alpha[0]));
    }
  }
  MESSAGE("local vs exact: root motion off by at most " << worst_root << " (of " << scale_root
          << "), pose variance by " << worst_var << " of alpha1");
  CHECK(worst_root < 0.1 * scale_root);
  CHECK(worst_var < 0.05);
}

TEST_CASE("latent controller: deterministic, allocation-free, frame-rate independent") {
  const fs::path dir = test::scratch_dir("control_controller");
  Baked b = bake_small(dir);
  auto policy = control::Policy::create(b.model, b.desc);
  REQUIRE(policy.ok());
  auto one = control::make_latent_controller(b.skeleton, *policy);
  auto two = control::make_latent_controller(b.skeleton, *policy);
  auto fast = control::make_latent_controller(b.skeleton, *policy);
  REQUIRE(one.ok());
  REQUIRE(two.ok());
  REQUIRE(fast.ok());
  const size_t j = size_t(b.skeleton.joint_count());
  std::vector<Transform> p1(j), p2(j), p3(j);  // j is a variable: no vexing parse
  RootState r1, r2, r3;
  REQUIRE(test::allocation_counter_works());
  long allocations = 0;
  for (int f = 0; f < 120; ++f) {
    const HeadingTask heading{f < 60 ? 1.5f : -1.5f, 1.3f};
    const Task task(heading);
    RootDelta d1, d2;
    const long before = test::allocation_count();
    REQUIRE((*one)->advance(1.0f / 30.0f, task, r1, p1, d1));
    allocations += test::allocation_count() - before;
    REQUIRE((*two)->advance(1.0f / 30.0f, task, r2, p2, d2));
    // The same controller at 60 Hz: two half steps per 30 Hz step.
    for (int k = 0; k < 2; ++k) {
      RootDelta d3;
      REQUIRE((*fast)->advance(1.0f / 60.0f, task, r3, p3, d3));
      float speed = 0;
      REQUIRE(stage_integrate_root(d3, 1.0f / 60.0f, r3, speed).ok());
    }
    float speed = 0;
    REQUIRE(stage_integrate_root(d1, 1.0f / 30.0f, r1, speed).ok());
    REQUIRE(stage_integrate_root(d2, 1.0f / 30.0f, r2, speed).ok());
    for (size_t k = 0; k < j; ++k) {
      REQUIRE(std::memcmp(&p1[k], &p2[k], sizeof(Transform)) == 0);
      REQUIRE(std::isfinite(p1[k].rotation.w));
    }
  }
  CHECK(allocations == 0);
  CHECK(std::memcmp(&r1, &r2, sizeof r1) == 0);
  // Same latent steps at either rate: the 60 Hz root ends where the 30 Hz root does.
  CHECK(glm::length(r1.position - r3.position) < 1e-3f * std::max(1.0f, glm::length(r1.position)));
  CHECK(r1.yaw == doctest::Approx(r3.yaw).epsilon(1e-4));
  CHECK(glm::length(r1.position) > 2.0f);  // it walked (4 s at ~1.3 m/s)
  const auto& st = (*one)->controller_status();
  CHECK(st.steps == 120);
  CHECK(st.action_count == control::kMaxActions);
  CHECK(st.choice.reward > 0.0f);
  // The wrong skeleton is refused.
  Skeleton small = std::move(Skeleton::create({"a", "b"}, {-1, 0}, std::vector<Transform>(2)).value());
  auto refused = control::make_latent_controller(small, *policy);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("joints") != std::string::npos);
}

TEST_CASE("golden PLCY v1 opens, decodes every value and binds to its model") {
  std::vector<std::byte> bytes;
  REQUIRE(test::read_hex_file(fs::path(test::source_dir()) / "tests/golden/pack_v1_plcy_v1.anpk.hex", bytes));
  auto pack = Pack::open(bytes);
  REQUIRE(pack.ok());
  auto d = control::read_policy(*pack, "tiny_policy");
  REQUIRE(d.ok());
  CHECK(d->model == "tiny");
  CHECK(d->task == control::TaskKind::kHeading);
  CHECK(d->task_dims == 1);
  CHECK(d->grid[0] == 4);
  CHECK(d->periodic[0] == 1);
  CHECK(d->params.discount == 0.98f);
  CHECK(d->params.c_y == 0.5f);
  CHECK(d->params.velocity_scale == 2.0f);
  CHECK(d->params.dynamics_floor == 0.25f);
  CHECK(d->params.neighbours == 8);
  const int q = d->latent_dim;
  REQUIRE(d->sample_count() == 3);
  for (int s = 0; s < 3; ++s) {
    for (int c = 0; c < 2 * q; ++c) CHECK(d->samples[size_t(s * 2 * q + c)] == 0.25f * float(s + 1) - 0.125f * float(c));
    for (int g = 0; g < 4; ++g) CHECK(d->values[size_t(s * 4 + g)] == float(s) - 0.5f * float(g));
  }
  auto model = latent::read_latent_model(*pack, d->model);
  REQUIRE(model.ok());
  CHECK(control::Policy::create(*model, *d).ok());
}

namespace {

// Largest joint position change (m, character frame) from pose a to pose b.
float max_joint_jump(const Skeleton& skeleton, std::span<const Transform> a,
                     std::span<const Transform> b, std::vector<glm::mat4>& wa,
                     std::vector<glm::mat4>& wb) {
  fk_matrices(skeleton, a, wa);
  fk_matrices(skeleton, b, wb);
  float worst = 0;
  for (size_t j = 0; j < wa.size(); ++j) worst = std::max(worst, glm::length(glm::vec3(wa[j][3] - wb[j][3])));
  return worst;
}

struct SwitchRun {
  float ordinary = 0;  // largest frame-to-frame joint jump away from the switches
  float at_switch = 0;  // largest jump over the switch frames and the two after each
  long allocations = 0;
  std::vector<Transform> poses;  // every frame
};

// 30 Hz: walk 60 frames, switch to run, 60 frames, back to walk, 60 frames; headings change.
SwitchRun run_switches(const Skeleton& skeleton, std::span<const control::Policy* const> policies,
                       const control::SwitcherParams& params) {
  auto made = control::make_controller_switcher(skeleton, policies, params);
  REQUIRE(made.ok());
  control::ControllerSwitcher& sw = **made;
  const size_t j = size_t(skeleton.joint_count());
  std::vector<Transform> pose(j), last(j);
  std::vector<glm::mat4> wa(j), wb(j);
  RootState root;
  SwitchRun out;
  for (int f = 0; f < 180; ++f) {
    if (f == 60) REQUIRE(sw.request(1));
    if (f == 120) REQUIRE(sw.request(0));
    const HeadingTask heading{f % 90 < 45 ? 0.8f : -0.8f, 2.0f};
    RootDelta d;
    const long before = test::allocation_count();
    REQUIRE(sw.advance(1.0f / 30.0f, Task(heading), root, pose, d));
    out.allocations += test::allocation_count() - before;
    float speed = 0;
    REQUIRE(stage_integrate_root(d, 1.0f / 30.0f, root, speed).ok());
    if (f > 0) {
      const float jump = max_joint_jump(skeleton, last, pose, wa, wb);
      const bool near_switch = (f >= 60 && f < 63) || (f >= 120 && f < 123);
      (near_switch ? out.at_switch : out.ordinary) = std::max(near_switch ? out.at_switch : out.ordinary, jump);
    }
    out.poses.insert(out.poses.end(), pose.begin(), pose.end());
    last = pose;
  }
  CHECK(sw.last_switch().switches == 2);
  CHECK(sw.active() == 0);
  return out;
}

}  // namespace

TEST_CASE("controller switcher: walk <-> run by latent inversion, no pop, allocation-free, deterministic") {
  const fs::path dir = test::scratch_dir("control_switcher");
  Baked walk = bake_small(dir);
  Baked run = bake_small(dir, "run,run_turn_left,run_turn_right", "r");
  auto wp = control::Policy::create(walk.model, walk.desc);
  auto rp = control::Policy::create(run.model, run.desc);
  REQUIRE(wp.ok());
  REQUIRE(rp.ok());
  const control::Policy* policies[] = {&*wp, &*rp};
  REQUIRE(test::allocation_counter_works());

  control::SwitcherParams blended;
  const SwitchRun a = run_switches(walk.skeleton, policies, blended);
  const SwitchRun b = run_switches(walk.skeleton, policies, blended);
  control::SwitcherParams hard;
  hard.blend_time = 0.0f;  // inversion only: the new controller's pose from the switch frame on
  const SwitchRun c = run_switches(walk.skeleton, policies, hard);
  MESSAGE("largest joint jump per frame: ordinary " << a.ordinary << " m, at the switches blended "
          << a.at_switch << " m, unblended " << c.at_switch << " m");
  CHECK(a.allocations == 0);
  CHECK(c.allocations == 0);
  REQUIRE(a.poses.size() == b.poses.size());
  CHECK(std::memcmp(a.poses.data(), b.poses.data(), a.poses.size() * sizeof(Transform)) == 0);
  // No visible pop: the switch frames move no more than ordinary running frames do.
  CHECK(a.at_switch <= 1.25f * a.ordinary);
  CHECK(c.at_switch > 1.25f * c.ordinary);

  // Bad input is refused.
  CHECK_FALSE(control::make_controller_switcher(walk.skeleton, {}).ok());
  Skeleton small = std::move(Skeleton::create({"a", "b"}, {-1, 0}, std::vector<Transform>(2)).value());
  CHECK_FALSE(control::make_controller_switcher(small, policies).ok());
  auto sw = control::make_controller_switcher(walk.skeleton, policies);
  REQUIRE(sw.ok());
  CHECK_FALSE((*sw)->request(2));
  CHECK_FALSE((*sw)->request(-1));
}

TEST_CASE("local predictor: the exact predictor's choices and reward on a few seeds") {
  const fs::path dir = test::scratch_dir("control_faithful");
  Baked b = bake_small(dir);
  auto policy = control::Policy::create(b.model, b.desc);
  REQUIRE(policy.ok());
  const int q = b.model.latent_dim();
  const float pi = 3.14159265f;
  // Along the exact controller's rollouts: how often the local predictor picks the same action
  // (with the policy's pose-variance expansion, the default, and with the branch and bound on the
  // exact s² instead).
  control::ControlWorkspace ws(*policy);
  control::LocalOptions off;
  off.pose_expansion = false;
  auto branch = control::Policy::create(b.model, b.desc, "policy", off);
  REQUIRE(branch.ok());
  control::ControlWorkspace brws(*branch);
  int same = 0, same_branch = 0, states = 0;
  double reward[2] = {0, 0};
  for (int seed = 0; seed < 4; ++seed) {
    for (const control::Predictor p : {control::Predictor::kExact, control::Predictor::kLocal}) {
      control::ControllerParams cp;
      cp.predictor = p;
      cp.start_sample = (seed * 53) % policy->sample_count();
      control::LatentController run(b.skeleton, *policy, cp);
      float yaw = 0;
      for (int step = 0; step < 240; ++step) {
        const float target = std::sin(1.7f * float(seed) + float(step / 50)) * pi;
        const float theta = std::remainder(target - yaw, 2 * pi);
        const control::ControllerStatus before = run.controller_status();
        REQUIRE(run.step(std::span<const float>(&theta, 1)));
        const control::ControllerStatus& st = run.controller_status();
        if (p == control::Predictor::kExact) {
          const std::span<const float> x(before.x, size_t(q)), xp(before.x_prev, size_t(q));
          control::ActionSet local;
          REQUIRE(control::build_actions(*policy, x, xp, control::Predictor::kLocal, ws, local));
          const control::Choice c = control::choose_action(*policy, x, local, std::span<const float>(&theta, 1),
                                                           control::Predictor::kLocal, ws);
          same += c.action == st.choice.action;
          REQUIRE(control::build_actions(*branch, x, xp, control::Predictor::kLocal, brws, local));
          same_branch += control::choose_action(*branch, x, local, std::span<const float>(&theta, 1),
                                                control::Predictor::kLocal, brws).action == st.choice.action;
          ++states;
        }
        const float err = std::fabs(std::remainder(std::atan2(st.root[0], st.root[1]) - theta, 2 * pi));
        reward[p == control::Predictor::kLocal] += std::exp(-policy->params().kappa * err);
        yaw += st.root[2] / 30.0f;
      }
    }
  }
  const double agree = double(same) / states;
  MESSAGE("local picks the exact action in " << agree * 100 << " % of " << states
          << " states (branch and bound instead of the expansion: " << 100.0 * same_branch / states
          << " %); task reward exact " << reward[0] << ", local " << reward[1]);
  // Without the exact pose variances (exact_pose_evaluations = 0, pose_points = 48, the previous
  // design) it agreed in 92.7 % here and in ~65 % on the default walk model; the branch and bound
  // 97.4 % (before the expansion; the policy's refinement then used it).
  CHECK(agree >= 0.95);
  CHECK(agree >= double(same_branch) / states - 0.02);
  CHECK(reward[1] >= 0.9 * reward[0]);
  CHECK(reward[1] <= 1.1 * reward[0]);

  // kSparse (the subset GP over M inducing rows) on the same exact states. With every row
  // inducing it is the exact pose variance, so its choices are kLocal's; with the default M its
  // variance bounds the exact one from above (fewer rows conditioned on) and, on this model as on
  // the default walk (docs/controllers.md), it does not rank the candidates like the exact one.
  control::LocalOptions all_rows;
  all_rows.inducing_points = b.model.frame_count();
  all_rows.pose_expansion = false;  // kLocal here: the branch and bound on the exact s²
  auto full = control::Policy::create(b.model, b.desc, "policy", all_rows);
  REQUIRE(full.ok());
  CHECK(int(full->inducing_rows().size()) == b.model.frame_count());
  control::ControlWorkspace fws(*full);
  // LocalOptions::kernel_bound only skips candidates that provably cannot win: the same choices.
  control::LocalOptions bounded = all_rows;
  bounded.kernel_bound = true;
  auto bpolicy = control::Policy::create(b.model, b.desc, "policy", bounded);
  REQUIRE(bpolicy.ok());
  control::ControlWorkspace bws(*bpolicy);
  int same_bound = 0, evaluations[2] = {0, 0};
  int same_full = 0, same_sparse = 0, sparse_states = 0;
  long sparse_allocations = 0;
  REQUIRE(test::allocation_counter_works());
  for (int seed = 0; seed < 2; ++seed) {
    control::ControllerParams cp;
    cp.predictor = control::Predictor::kExact;
    cp.start_sample = (seed * 53) % policy->sample_count();
    control::LatentController run(b.skeleton, *policy, cp);
    for (int step = 0; step < 240; ++step) {
      const float theta = std::sin(1.7f * float(seed) + float(step / 50)) * pi;
      const control::ControllerStatus before = run.controller_status();
      REQUIRE(run.step(std::span<const float>(&theta, 1)));
      const std::span<const float> x(before.x, size_t(q)), xp(before.x_prev, size_t(q)), th(&theta, 1);
      control::ActionSet set;
      REQUIRE(control::build_actions(*full, x, xp, control::Predictor::kLocal, fws, set));
      const control::Choice local = control::choose_action(*full, x, set, th, control::Predictor::kLocal, fws);
      evaluations[0] += fws.exact_evaluations_;
      const control::Choice all = control::choose_action(*full, x, set, th, control::Predictor::kSparse, fws);
      same_full += all.action == local.action;
      control::ActionSet bset;
      REQUIRE(control::build_actions(*bpolicy, x, xp, control::Predictor::kLocal, bws, bset));
      const control::Choice bchoice = control::choose_action(*bpolicy, x, bset, th, control::Predictor::kLocal, bws);
      same_bound += bchoice.action == local.action && bchoice.score == local.score;
      evaluations[1] += bws.exact_evaluations_;
      CHECK(all.pose_variance == doctest::Approx(local.pose_variance).epsilon(1e-3));
      const long before_alloc = test::allocation_count();
      REQUIRE(control::build_actions(*policy, x, xp, control::Predictor::kSparse, ws, set));
      const control::Choice sparse = control::choose_action(*policy, x, set, th, control::Predictor::kSparse, ws);
      sparse_allocations += test::allocation_count() - before_alloc;
      same_sparse += sparse.action == run.controller_status().choice.action;
      const float exact = latent::latent_pose_variance(
          b.model, std::span<const float>(set.actions[sparse.action].x, size_t(q)), ws.latent());
      CHECK(sparse.pose_variance >= exact * (1 - 1e-4f) - 1e-7f);
      ++sparse_states;
    }
  }
  MESSAGE("sparse (M = " << policy->inducing_rows().size() << " of " << b.model.frame_count()
          << ") picks the exact action in " << 100.0 * same_sparse / sparse_states << " % of "
          << sparse_states << " states; with every row inducing, local's in "
          << 100.0 * same_full / sparse_states << " %");
  CHECK(double(same_full) / sparse_states >= 0.99);
  MESSAGE("kernel bound: " << evaluations[1] << " exact s² instead of " << evaluations[0]);
  CHECK(same_bound == sparse_states);
  CHECK(evaluations[1] <= evaluations[0]);
  CHECK(sparse_allocations == 0);
}

TEST_CASE("pose-variance expansion: near-exact s² at the candidates, exact fallback outside the radius, the exact choices") {
  const fs::path dir = test::scratch_dir("control_expansion");
  Baked b = bake_small(dir);
  const control::PoseExpansion& pe = b.desc.pose_expansion;
  REQUIRE(pe.degree == 8);  // the bake's default
  CHECK(pe.anchors.size() == size_t(b.model.frame_count()));
  auto policy = control::Policy::create(b.model, b.desc);
  REQUIRE(policy.ok());
  REQUIRE(policy->pose_expansion_active());
  control::LocalOptions off;
  off.pose_expansion = false;
  auto branch = control::Policy::create(b.model, b.desc, "policy", off);
  REQUIRE(branch.ok());
  CHECK_FALSE(branch->pose_expansion_active());
  // Wrong coefficient order (each anchor's terms reversed) and wrong scaling (radius doubled):
  // the tolerance below must reject both.
  control::PolicyDesc reversed = b.desc, scaled = b.desc;
  const size_t terms = pe.coefficients.size() / pe.anchors.size();
  for (size_t a = 0; a < pe.anchors.size(); ++a) {
    std::reverse(reversed.pose_expansion.coefficients.begin() + std::ptrdiff_t(a * terms),
                 reversed.pose_expansion.coefficients.begin() + std::ptrdiff_t((a + 1) * terms));
  }
  scaled.pose_expansion.radius *= 2.0f;
  auto wrong_order = control::Policy::create(b.model, reversed);
  auto wrong_scale = control::Policy::create(b.model, scaled);
  REQUIRE(wrong_order.ok());
  REQUIRE(wrong_scale.ok());
  const int q = b.model.latent_dim();
  const double cy = policy->params().c_y;
  const float pi = 3.14159265f;
  control::ControlWorkspace ws(*policy), bws(*branch), ows(*wrong_order), sws(*wrong_scale);
  latent::LatentWorkspace lws(b.model);
  double worst = 0, sum = 0, worst_order = 0, worst_scale = 0;
  int candidates = 0, fallbacks = 0, same = 0, states = 0;
  REQUIRE(test::allocation_counter_works());
  long allocations = 0;
  for (int seed = 0; seed < 3; ++seed) {
    control::ControllerParams cp;
    cp.start_sample = (seed * 71) % policy->sample_count();
    control::LatentController run(b.skeleton, *policy, cp);
    for (int step = 0; step < 200; ++step) {
      const float theta = std::sin(0.9f * float(seed) + float(step / 40)) * pi;
      const control::ControllerStatus before = run.controller_status();
      const long at = test::allocation_count();
      REQUIRE(run.step(std::span<const float>(&theta, 1)));
      allocations += test::allocation_count() - at;
      const control::ControllerStatus& st = run.controller_status();
      CHECK(st.exact_evaluations == st.pose_fallbacks);
      fallbacks += st.pose_fallbacks;
      const control::ActionSet& acts = run.last_actions();
      const std::span<const float> x(before.x, size_t(q)), xp(before.x_prev, size_t(q)), th(&theta, 1);
      control::ActionSet order, scale;
      REQUIRE(control::build_actions(*wrong_order, x, xp, control::Predictor::kLocal, ows, order));
      REQUIRE(control::build_actions(*wrong_scale, x, xp, control::Predictor::kLocal, sws, scale));
      for (int a = 0; a < acts.count; ++a) {
        const double exact = latent::latent_pose_variance(b.model, std::span<const float>(acts.actions[a].x, size_t(q)), lws);
        const double e = cy * std::fabs(double(acts.actions[a].pose_variance) - exact);
        worst = std::max(worst, e);
        sum += e;
        worst_order = std::max(worst_order, cy * std::fabs(double(order.actions[a].pose_variance) - exact));
        worst_scale = std::max(worst_scale, cy * std::fabs(double(scale.actions[a].pose_variance) - exact));
        ++candidates;
      }
      // The branch and bound on the exact s² from the same state, everything else the same.
      control::ActionSet bset;
      REQUIRE(control::build_actions(*branch, x, xp, control::Predictor::kLocal, bws, bset));
      same += control::choose_action(*branch, x, bset, th, control::Predictor::kLocal, bws).action == st.choice.action;
      ++states;
    }
  }
  MESSAGE("expansion: c_y |s² error| mean " << sum / candidates << ", max " << worst << " over " << candidates
          << " candidates (" << fallbacks << " fell back); reversed coefficients max " << worst_order
          << ", doubled radius max " << worst_scale << "; the branch and bound's choice in "
          << 100.0 * same / states << " % of " << states << " states");
  CHECK(worst < 0.02);
  CHECK(sum / candidates < 0.005);
  CHECK(worst_order > 0.02);
  CHECK(worst_scale > 0.02);
  CHECK(double(same) / states >= 0.98);
  CHECK(allocations == 0);

  // A radius too small for any candidate: every s² is the exact one (all fall back), so the
  // choices and scores are the branch and bound's.
  control::PolicyDesc tiny = b.desc;
  tiny.pose_expansion.radius = 1e-7f;
  auto fallback = control::Policy::create(b.model, tiny);
  REQUIRE(fallback.ok());
  control::ControllerParams cp;
  control::LatentController fall(b.skeleton, *fallback, cp), bb(b.skeleton, *branch, cp);
  for (int step = 0; step < 60; ++step) {
    const float theta = step < 30 ? 1.0f : -2.0f;
    REQUIRE(fall.step(std::span<const float>(&theta, 1)));
    REQUIRE(bb.step(std::span<const float>(&theta, 1)));
    const control::ControllerStatus& f = fall.controller_status();
    CHECK(f.pose_fallbacks == f.action_count);
    CHECK(f.choice.action == bb.controller_status().choice.action);
    CHECK(f.choice.score == doctest::Approx(bb.controller_status().choice.score).epsilon(1e-5));
  }
  // Policy::create refuses an expansion that does not fit the model.
  control::PolicyDesc bad = b.desc;
  bad.pose_expansion.anchors.back() = b.model.frame_count();
  CHECK_FALSE(control::Policy::create(b.model, bad).ok());
  bad = b.desc;
  bad.pose_expansion.coefficients.pop_back();
  CHECK_FALSE(control::Policy::create(b.model, bad).ok());
  bad = b.desc;
  bad.pose_expansion.coefficients[5] = std::nan("");
  CHECK_FALSE(control::Policy::create(b.model, bad).ok());
}

TEST_CASE("pose-variance expansion basis: the fast sum is the basis row's dot product, Legendre products in order") {
  // q = 2, degree 2: (0,0) (0,1) (0,2) (1,0) (1,1) (2,0) as P_i(u1) P_j(u2).
  CHECK(control::pose_expansion_terms(2, 2) == 6);
  CHECK(control::pose_expansion_terms(4, 8) == 495);
  CHECK(control::pose_expansion_terms(16, 16) == 0);  // too many terms
  const double u[2] = {0.3, -0.6};
  double row[6];
  control::pose_expansion_basis(2, 2, u, row);
  auto p2 = [](double t) { return 1.5 * t * t - 0.5; };
  const double want[6] = {1, u[1], p2(u[1]), u[0], u[0] * u[1], p2(u[0])};
  for (int j = 0; j < 6; ++j) CHECK(row[j] == doctest::Approx(want[j]).epsilon(1e-12));
  for (int q : {1, 3, 4, 5, 7}) {
    const int terms = control::pose_expansion_terms(q, 6);
    std::vector<double> coef(static_cast<size_t>(terms)), r(static_cast<size_t>(terms));
    for (int j = 0; j < terms; ++j) coef[size_t(j)] = std::sin(1.3 * j + 0.2);
    double x[8];
    for (int c = 0; c < q; ++c) x[c] = 0.9 * std::cos(2.1 * c + 0.4) / std::sqrt(double(q));
    control::pose_expansion_basis(q, 6, x, r.data());
    double dot = 0;
    for (int j = 0; j < terms; ++j) dot += r[size_t(j)] * coef[size_t(j)];
    CHECK(control::pose_expansion_value(q, 6, x, coef.data()) == doctest::Approx(dot).epsilon(1e-10));
  }
}
