// ConstraintStage on a LatentController's output (the conditional mean of §6.2 from the
// controller's own model, given the pose displayed last frame): hands on hips met within 1 mm on
// every frame, deterministic, allocation-free; the deviation the constraint caused decays back
// to the controller's pose after the release; and pose jerk at onset and release with and without
// the conditional mean. The policy is a small one baked from the authored walk and sharp turns
// (the controller tests' recipe).
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <vector>

#include "../../alloc_counter.h"
#include "../../test_util.h"
#include "anima/character/character.h"
#include "anima/constraints/constraint_stage.h"
#include "anima/core/pose.h"
#include "anima/core/sections.h"

namespace fs = std::filesystem;
using namespace anima;
using namespace anima::constraints;

namespace {

struct Setup {
  std::vector<std::byte> hbytes, pbytes;
  Pack hpack, ppack;
  std::optional<CharacterModel> character;
  std::optional<latent::LatentModel> model;
  std::optional<control::Policy> policy;
};

// humanoid -> small walk model -> policy, loaded once for every case of this file.
Setup& setup() {
  static Setup s = [] {
    const fs::path dir = test::scratch_dir("constraints-stage");
    const std::string h = (dir / "h.anpk").string(), m = (dir / "m.anpk").string(),
                      p = (dir / "p.anpk").string();
    REQUIRE(test::run_bake("author humanoid -o " + h, dir).status == 0);
    REQUIRE(test::run_bake("embed " + h + " --clips walk,walk_turn_left_sharp,walk_turn_right_sharp "
                           "--no-mirror --iterations 60 --quiet -o " + m, dir).status == 0);
    REQUIRE(test::run_bake("policy " + m + " -o " + p +
                           " --set refine_steps=1 --set rollouts=10 --set threads=2 --quiet", dir).status == 0);
    Setup r;
    r.hbytes = read_file_bytes(h).value();
    r.pbytes = read_file_bytes(p).value();
    r.hpack = Pack::open(r.hbytes).value();
    r.ppack = Pack::open(r.pbytes).value();
    r.character.emplace(CharacterModel::from_pack(r.hpack).value());
    auto desc = control::read_policy(r.ppack).value();
    r.model.emplace(latent::read_latent_model(r.ppack, desc.model).value());
    r.policy.emplace(control::Policy::create(*r.model, std::move(desc)).value());
    return r;
  }();
  return s;
}

// One walking character driven by the controller, with the stage attached.
struct Rig {
  Character character;
  control::LatentController* controller = nullptr;
  ConstraintStage stage;
  int lhand = -1, rhand = -1;

  explicit Rig(const Setup& s, bool attach = true)
      : character(*s.character, nullptr),
        stage(ConstraintStage::create(s.character->skeleton()).value()) {
    auto c = control::make_latent_controller(s.character->skeleton(), *s.policy).value();
    controller = c.get();
    character.set_method(std::move(c));
    REQUIRE(stage.set_controller(controller).ok());
    if (attach) character.set_constraint(&stage);
    const Skeleton& sk = s.character->skeleton();
    lhand = sk.find("LeftHand"), rhand = sk.find("RightHand");
    for (int side = 0; side < 2; ++side) {
      Constraint& c = stage.constraints()[size_t(side)];
      c.kind = ConstraintKind::kPosition;
      c.joint = side == 0 ? lhand : rhand;
      c.local = true;
      c.target = glm::vec3(side == 0 ? 0.2f : -0.2f, 1.0f, 0.03f);
    }
    stage.set_count(2);
  }
  void hands(bool on) {
    stage.constraints()[0].enabled = stage.constraints()[1].enabled = on;
  }
  // The heading turns every 1.5 s so the controller keeps changing what it does.
  void step(int frame, float dt) {
    HeadingTask h;
    h.heading = 1.2f * std::floor(float(frame) * dt / 1.5f);
    REQUIRE(character.update(dt, Task(h)).ok());
  }
  glm::vec3 joint(int j) const { return glm::vec3(character.model_matrices()[size_t(j)][3]); }
};

}  // namespace

TEST_CASE("constraint stage on a latent controller: hands on hips met within 1 mm, deterministic, allocation-free") {
  const Setup& s = setup();
  Rig a(s), b(s);
  a.stage.cleanup_on = b.stage.cleanup_on = true;
  float worst = 0.0f;
  bool all_reached = true, identical = true;
  long allocations = 0;
  REQUIRE(test::allocation_counter_works());
  for (int f = 0; f < 240; ++f) {
    const long before = test::allocation_count();
    a.step(f, 1.0f / 60.0f);
    allocations += f >= 2 ? test::allocation_count() - before : 0;
    b.step(f, 1.0f / 60.0f);
    all_reached = all_reached && a.stage.solver().reached();
    for (int side = 0; side < 2; ++side) {
      const Constraint& c = a.stage.constraints()[size_t(side)];
      worst = std::max(worst, glm::length(a.joint(c.joint) - c.target));
    }
    for (size_t j = 0; j < a.character.model_matrices().size(); ++j) {
      identical = identical && a.character.model_matrices()[j] == b.character.model_matrices()[j];
    }
  }
  MESSAGE("hands on hips on the controller's walk, worst target error " << 1000.0f * worst << " mm");
  CHECK(all_reached);
  CHECK(worst < 1e-3f);
  CHECK(identical);
  CHECK(allocations == 0);
  // The conditional is live: a gain in (0, 1] carried the displayed pose, the metric is the model's.
  CHECK(a.stage.gain() > 0.0);
  CHECK(a.stage.gain() <= 1.0);
  CHECK(a.stage.variance() > 0.0);
  CHECK(a.controller->controller_status().steps >= 119);
  // The kept kernel terms give the covariance the two-point form computes.
  {
    const latent::LatentModel& m = *s.model;
    const auto& st = a.controller->controller_status();
    const std::span<const float> x(st.x, size_t(m.latent_dim())), xp(st.x_prev, size_t(m.latent_dim()));
    latent::LatentWorkspace ws(m);
    latent::PosePointTerms tx(m), tp(m);
    REQUIRE(tx.set(m, x));
    REQUIRE(tp.set(m, xp));
    const latent::PoseCovariance direct = latent::latent_pose_covariance(m, x, xp, ws);
    const latent::PoseCovariance kept = latent::latent_pose_covariance(m, tx, tp);
    REQUIRE(direct.ok);
    REQUIRE(kept.ok);
    CHECK(kept.gain == doctest::Approx(direct.gain).epsilon(1e-9));
    CHECK(kept.variance == doctest::Approx(direct.variance).epsilon(1e-9));
  }
  // A controller for another skeleton is refused.
  const Skeleton two = Skeleton::create({"a", "b"}, {-1, 0}, {Transform{}, Transform{}}).value();
  auto other = ConstraintStage::create(two).value();
  CHECK_FALSE(other.set_controller(a.controller).ok());
}

TEST_CASE("constraint stage on a latent controller: foot cleanup pins the toes, knees stay inside their limits") {
  const Setup& s = setup();
  Rig a(s), free(s, false), alone(s, false);
  a.hands(false);
  const FootCleanup& cleanup = *a.stage.cleanup();
  // A FootCleanup alone on a third controller: the stage does not carry the cleanup's own leg
  // edits (carry_cleanup off), so with no constraint active it shows exactly the same poses.
  const Skeleton& sk = s.character->skeleton();
  FootCleanup plain = FootCleanup::create(sk, FootCleanup::find_legs(sk).value()).value();
  alone.character.set_constraint(&plain);
  float apart = 0.0f;
  REQUIRE(cleanup.leg_count() == 2);
  const auto world = [](const Rig& r, int j) {
    return glm::vec3(r.character.world_matrix() * r.character.model_matrices()[size_t(j)][3]);
  };
  // The knee's signed bend about its hinge (local X on the humanoid) from the local rotation.
  const auto bend = [](const Rig& r, int knee) {
    const glm::quat q = r.character.local_pose()[size_t(knee)].rotation;
    return 2.0f * std::atan2(q.x, q.w);
  };
  double slide = 0.0, raw = 0.0;
  int frames = 0;
  float sign = 0.0f, worst_bend = 0.0f, least_bend = 10.0f;
  std::array<glm::vec3, 2> last{}, last_raw{};
  std::array<bool, 2> was{};
  for (int f = 0; f < 600; ++f) {
    a.step(f, 1.0f / 60.0f);
    free.step(f, 1.0f / 60.0f);
    alone.step(f, 1.0f / 60.0f);
    for (int j = 0; j < sk.joint_count(); ++j) apart = std::max(apart, glm::length(world(a, j) - world(alone, j)));
    for (int leg = 0; leg < 2; ++leg) {
      const int toe = cleanup.leg(leg).toe, knee = cleanup.leg(leg).knee;
      const glm::vec3 p = world(a, toe), q = world(free, toe);
      const bool locked = cleanup.contact(leg, 1).locked;
      if (locked && was[size_t(leg)]) {
        slide += glm::length(glm::vec2(p.x - last[size_t(leg)].x, p.z - last[size_t(leg)].z));
        raw += glm::length(glm::vec2(q.x - last_raw[size_t(leg)].x, q.z - last_raw[size_t(leg)].z));
        ++frames;
      }
      was[size_t(leg)] = locked, last[size_t(leg)] = p, last_raw[size_t(leg)] = q;
      if (sign == 0.0f && std::fabs(bend(free, knee)) > 0.3f) sign = bend(free, knee) > 0.0f ? 1.0f : -1.0f;
      if (sign != 0.0f) {
        worst_bend = std::max(worst_bend, sign * bend(a, knee));
        least_bend = std::min(least_bend, sign * bend(a, knee));
      }
    }
  }
  const double cm = 100.0 * slide / std::max(frames, 1), raw_cm = 100.0 * raw / std::max(frames, 1);
  MESSAGE("controller walk at 60 Hz, toe slide per locked frame: " << raw_cm << " cm raw, " << cm
          << " cm with the stage (" << frames << " frames); knee bend " << least_bend << ".." << worst_bend << " rad");
  MESSAGE("stage vs FootCleanup alone: largest joint gap " << 1000.0f * apart << " mm");
  CHECK(apart < 1e-3f);  // the carry's pose-vector round trip rounds (0.15 mm); carry_cleanup: 343 mm
  CHECK(frames > 200);
  CHECK(cm < 0.02);   // pinned (the lock holds x and z; the goal is 0.2 cm)
  CHECK(raw_cm > 5.0 * cm);
  REQUIRE(sign != 0.0f);
  CHECK(least_bend > -0.01f);  // never hyperextended
  CHECK(worst_bend < cleanup.params().max_knee_bend + 0.01f);
}

TEST_CASE("constraint stage on a latent controller: the displayed pose returns to the controller's after a release") {
  const Setup& s = setup();
  for (float floor_gain : {0.0f, 0.85f}) {
    for (float dt : {1.0f / 30.0f, 1.0f / 60.0f}) {
      CAPTURE(floor_gain);
      CAPTURE(dt);
      Rig constrained(s), free(s, false);
      constrained.stage.cleanup_on = false;
      constrained.stage.min_gain = floor_gain;
      const int on = int(0.5f / dt), off = int(1.5f / dt), end = int(3.5f / dt);
      std::vector<float> gap;  // largest joint distance between the two characters, per frame
      for (int f = 0; f < end; ++f) {
        constrained.hands(f >= on && f < off);
        constrained.step(f, dt);
        free.step(f, dt);
        float g = 0.0f;
        for (size_t j = 0; j < free.character.model_matrices().size(); ++j) {
          g = std::max(g, glm::length(constrained.joint(int(j)) - free.joint(int(j))));
        }
        gap.push_back(g);
      }
      const size_t held = size_t(off - 1), tenth = size_t(off + int(0.1f / dt));
      MESSAGE("min_gain " << floor_gain << ", dt " << dt << ": gap held " << gap[held] << " m, released +1 frame "
                          << gap[held + 1] << ", +0.1 s " << gap[tenth] << ", +2 s " << gap.back());
      // Before the constraint the stage shows the controller's pose (within float rounding).
      CHECK(gap[size_t(on - 1)] < 1e-4f);
      // Held: the hands are far from the controller's.
      CHECK(gap[held] > 0.1f);
      // Released: the deviation only decays (never overshoots) and is gone two seconds later.
      CHECK(gap[held + 1] <= gap[held] + 1e-4f);
      CHECK(gap.back() < 0.02f * gap[held]);
      // With the floor the return is gradual: more than a third of the gap is left after 0.1 s.
      if (floor_gain > 0.0f) CHECK(gap[tenth] > 0.33f * gap[held]);
    }
  }
}

TEST_CASE("constraint stage on a latent controller: pose jerk at onset and release with and without the conditional mean") {
  const Setup& s = setup();
  constexpr float dt = 1.0f / 30.0f;  // the controller's rate: one latent step per frame
  const int onset = 30, release = 75, end = 110;
  const auto run = [&](bool conditional, float floor_gain) {
    Rig r(s);
    r.stage.cleanup_on = false;
    r.stage.conditional = conditional;
    r.stage.min_gain = floor_gain;
    std::vector<std::vector<glm::vec3>> out;
    for (int f = 0; f < end; ++f) {
      r.hands(f >= onset && f < release);
      r.step(f, dt);
      out.emplace_back();
      for (const glm::mat4& m : r.character.model_matrices()) out.back().emplace_back(m[3]);
    }
    return out;
  };
  // Largest |third difference| / dt³ of any joint over frames [from, to).
  const auto jerk = [&](const std::vector<std::vector<glm::vec3>>& p, int from, int to) {
    float worst = 0.0f;
    for (int f = std::max(from, 3); f < to; ++f) {
      for (size_t j = 0; j < p[size_t(f)].size(); ++j) {
        const glm::vec3 d = p[size_t(f)][j] - 3.0f * p[size_t(f - 1)][j] + 3.0f * p[size_t(f - 2)][j] -
                            p[size_t(f - 3)][j];
        worst = std::max(worst, glm::length(d) / (dt * dt * dt));
      }
    }
    return worst;
  };
  const auto plain = run(false, 0.0f), cond = run(true, 0.0f), floored = run(true, 0.85f);
  const auto report = [&](const char* what, const std::vector<std::vector<glm::vec3>>& p) {
    MESSAGE("controller walk, hands on hips, pose jerk (m/s^3, max joint), " << std::string(what) << ": onset "
            << jerk(p, onset, onset + 4) << ", release " << jerk(p, release, release + 4) << ", held "
            << jerk(p, onset + 8, release - 4));
  };
  report("clip-pose metric (no conditional mean)", plain);
  report("conditional mean (paper gain)", cond);
  report("conditional mean, min_gain 0.85", floored);
  const float plain_off = jerk(plain, release, release + 4), floored_off = jerk(floored, release, release + 4);
  // Release: without the conditional mean the hands snap back to the controller's pose in one
  // frame; with the floored gain they return over several.
  CHECK(floored_off < 0.5f * plain_off);
}
