// The strike task (Levine et al. 2012 §7.1): its reward, the target's motion under root motion,
// multilinear grid weights over the 2-D polar grid, and a strike controller steering its joint
// toward a StrikeTask's target. The policy is baked by anima-bake from three authored punches (a
// small model, 40 iterations, no refinement: seconds, not a quality controller).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "../../alloc_counter.h"
#include "../../test_util.h"
#include "anima/control/controller.h"
#include "anima/core/pose.h"
#include "anima/core/sections.h"

namespace fs = std::filesystem;
using namespace anima;

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

struct StrikeBaked {
  std::vector<std::byte> bytes;
  Pack pack;
  latent::LatentModel model;
  Skeleton skeleton;
  control::PolicyDesc desc;
};

// humanoid -> small strikes model -> punch policy with the right hand, once per test run.
const StrikeBaked& strike_policy() {
  static const StrikeBaked* baked = [] {
    const fs::path dir = test::scratch_dir("control_strike");
    const std::string h = (dir / "h.anpk").string(), m = (dir / "m.anpk").string(),
                      p = (dir / "p.anpk").string();
    REQUIRE(test::run_bake("author humanoid -o " + h, dir).status == 0);
    REQUIRE(test::run_bake("embed " + h + " --clips punch_forward,punch_right,punch_low "
                           "--preset strikes --no-mirror --iterations 40 --quiet -o " + m, dir).status == 0);
    const auto run = test::run_bake("policy " + m + " -o " + p + " --task strike --set joint=RightHand"
                                    " --set step_floor=2.5 --set refine_steps=0 --set threads=2 --quiet", dir);
    INFO(run.err);
    REQUIRE(run.status == 0);
    auto* b = new StrikeBaked;
    b->bytes = read_file_bytes(p).value();
    b->pack = Pack::open(b->bytes).value();
    b->desc = control::read_policy(b->pack).value();
    b->model = std::move(latent::read_latent_model(b->pack, b->desc.model).value());
    b->skeleton = std::move(read_skeleton(b->pack).value());
    return b;
  }();
  return *baked;
}

}  // namespace

TEST_CASE("strike task: reward is exp(-κ d) times the speed threshold; the target follows the root") {
  const StrikeBaked& b = strike_policy();
  REQUIRE(b.desc.task == control::TaskKind::kStrike);
  CHECK(b.desc.task_dims == 2);
  CHECK(b.desc.strike_chain.front() == 0);
  CHECK(b.desc.strike_chain.back() == b.skeleton.find("RightHand"));
  CHECK(b.desc.strike_speed > 1.0f);  // 0.3 x the hand's peak speed in the authored punches
  auto policy = control::Policy::create(b.model, b.desc);
  REQUIRE(policy.ok());
  const float kappa = policy->params().kappa, v = policy->desc().strike_speed;
  CHECK(kappa == 5.0f);

  control::Candidate c;
  c.joint[0] = 0.1f;
  c.joint[1] = 1.3f;
  c.joint[2] = 0.5f;
  c.joint_speed = 2.0f * v;
  const float on[2] = {std::hypot(0.1f, 0.5f), std::atan2(0.1f, 0.5f)};
  CHECK(control::task_reward(*policy, on, c) == doctest::Approx(1.0f));
  // 0.2 m to the side (horizontal distance only: θ is the target's ground position).
  const float side[2] = {std::hypot(0.3f, 0.5f), std::atan2(0.3f, 0.5f)};
  CHECK(control::task_reward(*policy, side, c) == doctest::Approx(std::exp(-kappa * 0.2f)).epsilon(1e-4));
  c.joint[1] = 0.2f;
  CHECK(control::task_reward(*policy, on, c) == doctest::Approx(1.0f));
  // The threshold: nothing below v/2, half at 3/4 v, full from v.
  c.joint_speed = 0.4f * v;
  CHECK(control::task_reward(*policy, on, c) == 0.0f);
  c.joint_speed = 0.75f * v;
  CHECK(control::task_reward(*policy, on, c) == doctest::Approx(0.5f));
  c.joint_speed = v;
  CHECK(control::task_reward(*policy, on, c) == doctest::Approx(1.0f));
  CHECK(control::strike_speed_gate(1.0f, 0.0f) == 1.0f);

  // Walking forward 1.5 m/s for one step: a target 0.5 m ahead is 0.05 m closer, still ahead.
  control::Candidate step;
  step.root[1] = 1.5f;
  const float ahead[2] = {0.5f, 0.0f};
  float next[2];
  control::advance_task(*policy, ahead, step, next);
  CHECK(next[0] == doctest::Approx(0.45f));
  CHECK(next[1] == doctest::Approx(0.0f));
  // Turning by +0.1 rad (positive yaw turns +Z toward +X): the target moves to -0.1 rad.
  step.root[1] = 0.0f;
  step.root[2] = 3.0f;
  control::advance_task(*policy, ahead, step, next);
  CHECK(next[0] == doctest::Approx(0.5f));
  CHECK(next[1] == doctest::Approx(-0.1f));
  // Sidestepping to +X by the target's offset puts it straight ahead.
  const float right[2] = {std::hypot(0.1f, 0.5f), std::atan2(0.1f, 0.5f)};
  step.root[0] = 3.0f;
  step.root[2] = 0.0f;
  control::advance_task(*policy, right, step, next);
  CHECK(next[0] == doctest::Approx(0.5f));
  CHECK(next[1] == doctest::Approx(0.0f).epsilon(1e-5));
}

TEST_CASE("strike task: grid weights are multilinear over the 2-D polar grid") {
  control::PolicyDesc d;
  d.task = control::TaskKind::kStrike;
  d.task_dims = 2;
  d.grid = {5, 9};
  d.grid_min = {0.2f, -kPi / 2};
  d.grid_max = {1.0f, kPi / 2};
  d.periodic = {0, 0};
  // Values linear in (r, φ) are reproduced exactly inside the grid and clamped at its edges.
  auto node = [&](int cell, int k) {
    const int i = k == 0 ? cell % 5 : cell / 5;
    return d.grid_min[size_t(k)] + (d.grid_max[size_t(k)] - d.grid_min[size_t(k)]) * float(i) / float(d.grid[size_t(k)] - 1);
  };
  auto interpolate = [&](float r, float a) {
    const float theta[2] = {r, a};
    int cell[4];
    float w[4];
    const int n = control::grid_weights(d, theta, cell, w);
    REQUIRE(n == 4);
    float sum = 0, value = 0;
    for (int j = 0; j < n; ++j) {
      REQUIRE(cell[j] >= 0);
      REQUIRE(cell[j] < d.cells());
      CHECK(w[j] >= -1e-6f);
      sum += w[j];
      value += w[j] * (2.0f + 3.0f * node(cell[j], 0) - 0.5f * node(cell[j], 1));
    }
    CHECK(sum == doctest::Approx(1.0f));
    return value;
  };
  for (const auto& [r, a] : {std::pair{0.2f, -kPi / 2}, std::pair{0.3f, 0.0f}, std::pair{0.55f, 0.4f},
                             std::pair{0.99f, -1.2f}, std::pair{1.0f, kPi / 2}, std::pair{0.73f, 0.01f}}) {
    CHECK(interpolate(r, a) == doctest::Approx(2.0f + 3.0f * r - 0.5f * a).epsilon(1e-5));
  }
  CHECK(interpolate(0.05f, -3.0f) == doctest::Approx(2.0f + 3.0f * 0.2f + 0.5f * kPi / 2).epsilon(1e-5));
  CHECK(interpolate(4.0f, 3.0f) == doctest::Approx(2.0f + 3.0f - 0.5f * kPi / 2).epsilon(1e-5));
  // A grid node gets all the weight.
  {
    const float theta[2] = {0.6f, 0.0f};
    int cell[4];
    float w[4];
    control::grid_weights(d, theta, cell, w);
    float at = 0;
    for (int j = 0; j < 4; ++j) at += cell[j] == 2 + 5 * 4 ? w[j] : 0.0f;
    CHECK(at == doctest::Approx(1.0f));
  }
  // A periodic angle dimension wraps: a quarter cell below +π is 3/4 of the way from the last
  // column (at π - one cell) to the first (at -π).
  d.grid = {5, 8};
  d.grid_min[1] = -kPi;
  d.grid_max[1] = kPi;
  d.periodic[1] = 1;
  const float wrap[2] = {0.2f, kPi - 0.25f * (2 * kPi / 8)};
  int cell[4];
  float w[4];
  control::grid_weights(d, wrap, cell, w);
  float last = 0, first = 0;
  for (int j = 0; j < 4; ++j) {
    if (cell[j] == 5 * 7) last += w[j];
    if (cell[j] == 0) first += w[j];
  }
  CHECK(last == doctest::Approx(0.25f));
  CHECK(first == doctest::Approx(0.75f));
}

TEST_CASE("strike controller: a StrikeTask's target draws the hand to it, allocation-free") {
  REQUIRE(test::allocation_counter_works());
  const StrikeBaked& b = strike_policy();
  auto policy = control::Policy::create(b.model, b.desc);
  REQUIRE(policy.ok());
  const int hand = b.skeleton.find("RightHand");
  // Where the punches put the hand, in the world (the character stands at (3, -2) facing +X).
  const RootState start{{3.0f, -2.0f}, kPi / 2};
  auto to_world = [&](glm::vec2 local) {
    const float c = std::cos(start.yaw), s = std::sin(start.yaw);
    return glm::vec3(start.position.x + c * local.x + s * local.y, 1.4f,
                     start.position.y - s * local.x + c * local.y);
  };
  const glm::vec3 ahead = to_world({-0.03f, 0.60f}), right = to_world({-0.50f, 0.45f});
  // Closest horizontal approach (m) of the shown hand (forward kinematics of the output pose on
  // the skeleton) to `point` at no less than the policy's strike speed (a hit), over 4 s at 60 Hz
  // while the task targets `target`.
  auto closest = [&](const glm::vec3& target, const glm::vec3& point) {
    auto made = control::make_latent_controller(b.skeleton, *policy);
    REQUIRE(made.ok());
    control::LatentController& run = **made;
    StrikeTask strike{Action::kPunch, target, true};
    const Task task(strike);
    RootState root = start;
    std::vector<Transform> pose(size_t(b.skeleton.joint_count()));
    std::vector<glm::mat4> world(pose.size());
    float best = INFINITY;
    glm::vec3 last(0.0f);
    long allocations = 0;
    for (int f = 0; f < 240; ++f) {
      RootDelta delta;
      const long before = test::allocation_count();
      const bool ok = run.advance(1.0f / 60.0f, task, root, pose, delta);
      allocations += test::allocation_count() - before;
      REQUIRE(ok);
      const float c = std::cos(root.yaw), s = std::sin(root.yaw);
      root.position += glm::vec2(c * delta.translation.x + s * delta.translation.y,
                                 -s * delta.translation.x + c * delta.translation.y);
      root.yaw += delta.yaw;
      fk_matrices(b.skeleton, pose, world);
      const glm::vec4 p = world[size_t(hand)][3];
      const float cy = std::cos(root.yaw), sy = std::sin(root.yaw);
      const glm::vec3 at(root.position.x + cy * p.x + sy * p.z, p.y, root.position.y - sy * p.x + cy * p.z);
      const float speed = glm::length(at - last) * 60.0f;
      last = at;
      if (f > 0 && speed >= policy->desc().strike_speed) {
        best = std::min(best, glm::length(glm::vec2(at.x - point.x, at.z - point.z)));
      }
    }
    CHECK(allocations == 0);  // the strike path of a step allocates nothing either
    return best;
  };
  const float ahead_when_ahead = closest(ahead, ahead), ahead_when_right = closest(right, ahead);
  const float right_when_right = closest(right, right), right_when_ahead = closest(ahead, right);
  MESSAGE("closest hand distance (m): ahead " << ahead_when_ahead << " (targeting right: "
          << ahead_when_right << "), right " << right_when_right << " (targeting ahead: "
          << right_when_ahead << ")");
  // Each target is struck, and struck closer when it is the task than when the other one is.
  CHECK(ahead_when_ahead < 0.15f);
  CHECK(right_when_right < 0.15f);
  CHECK(ahead_when_ahead < ahead_when_right);
  CHECK(ahead_when_ahead + right_when_right + 0.15f < ahead_when_right + right_when_ahead);

  // StrikeTask::action: the target is struck only while a punch or kick is asked for; with no
  // action (or a jump) the controller keeps its guard (the grid's far edge straight ahead).
  for (const Action action : {Action::kNone, Action::kJump, Action::kPunch, Action::kKick}) {
    auto made = control::make_latent_controller(b.skeleton, *policy);
    REQUIRE(made.ok());
    StrikeTask strike{action, ahead, true};
    std::vector<Transform> pose(size_t(b.skeleton.joint_count()));
    RootDelta delta;
    REQUIRE((*made)->advance(1.0f / 30.0f, Task(strike), start, pose, delta));
    const float* theta = (*made)->controller_status().theta;
    const bool strikes = action == Action::kPunch || action == Action::kKick;
    CHECK_MESSAGE(theta[0] == doctest::Approx(strikes ? 0.60f : policy->desc().grid_max[0]).epsilon(0.02),
                  action_name(action));
  }
}
