// ConstraintStage on the default punch controller's output (build/packs/punch_policy.anpk, the
// strikes model's strike policy: `anima-bake build content -o build/packs`), the paper's Fig. 8a
// and 8b: a StrikeTask aims the controller's right fist at a cylinder, and the stage's
// non-penetration constraint keeps the fist outside it (depth with and without the constraint);
// the left hand holds a pole while the controller punches beside it, switched on and off, with and
// without the conditional mean of the strikes model (pose jerk at onset and release). Without the
// default packs the case is skipped (a failure under CI=true, like the render tests).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "anima/character/character.h"
#include "anima/constraints/constraint_stage.h"
#include "anima/control/controller.h"
#include "anima/control/policy.h"
#include "anima/core/pack.h"
#include "../../test_util.h"
#include "policy_packs.h"

namespace fs = std::filesystem;
using namespace anima;
using namespace anima::constraints;

namespace {

using Packs = test::PolicyPacks;

constexpr float kCylinderRadius = 0.15f, kFistRadius = 0.04f;
const glm::vec3 kCylinder(0.0f, 0.0f, 0.55f);                            // axis base, 0.55 m ahead
const glm::vec3 kPole(0.3f, 0.0f, 0.4f), kGrip(0.27f, 1.05f, 0.4f);      // on the left, its side
const glm::vec3 kBesidePole(-0.1f, 0.0f, 0.6f);                          // the punch's target

struct Run {
  std::vector<std::vector<glm::vec3>> joints;  // world positions per frame
  float depth = 0.0f;                          // deepest fist (hand joint + kFistRadius), m
  float grip_miss = 0.0f;                      // worst left-hand miss while held, m
  int strikes = 0;                             // frames the fist was within 5 cm of the surface
};

// The punch controller at `dt` for `frames`, with the stage on its output. cylinder: the fist
// aims at the cylinder, which the non-penetration constraint (when `constrained`) keeps it out
// of; else it punches beside the pole while the left hand holds the pole in [on, off).
Run punch(const Packs& s, bool cylinder, bool constrained, bool conditional, float dt, int frames,
          int on = 0, int off = 1 << 30, float min_gain = 0.0f) {
  const Skeleton& sk = s.character->skeleton();
  auto controller = control::make_latent_controller(sk, *s.policy.policy).value();
  ConstraintStage stage = ConstraintStage::create(sk).value();
  REQUIRE(stage.set_controller(controller.get()).ok());
  stage.conditional = conditional;
  stage.min_gain = min_gain;
  Character character(*s.character, std::move(controller));
  character.set_constraint(&stage);
  const int lhand = sk.find("LeftHand"), rhand = sk.find("RightHand"), rforearm = sk.find("RightLowerArm");
  REQUIRE(lhand >= 0);
  REQUIRE(rhand >= 0);
  REQUIRE(rforearm >= 0);
  Constraint& c = stage.constraints()[0];
  if (cylinder) {
    c.kind = ConstraintKind::kNonPenetration;
    c.joint = rforearm;
    c.child = rhand;
    c.samples = 3;
    c.radius = kFistRadius;
    c.shape.kind = ShapeKind::kCylinder;
    c.shape.a = kCylinder;
    c.shape.b = kCylinder + glm::vec3(0.0f, 2.0f, 0.0f);
    c.shape.radius = kCylinderRadius;
  } else {
    c.kind = ConstraintKind::kPosition;
    c.joint = lhand;
    c.target = kGrip;
  }
  StrikeTask strike{Action::kPunch, cylinder ? kCylinder : kBesidePole, true};
  Run out;
  for (int f = 0; f < frames; ++f) {
    c.enabled = constrained && f >= on && f < off;
    stage.set_count(1);
    REQUIRE(character.update(dt, Task(strike)).ok());
    out.joints.emplace_back();
    const glm::mat4 world = character.world_matrix();
    for (const glm::mat4& m : character.model_matrices()) out.joints.back().emplace_back(world * m[3]);
    const glm::vec3 fist = out.joints.back()[size_t(rhand)];
    const float gap = glm::length(glm::vec2(fist.x - kCylinder.x, fist.z - kCylinder.z)) -
                      (kCylinderRadius + kFistRadius);
    out.depth = std::max(out.depth, -gap);
    out.strikes += gap < 0.05f;
    if (c.enabled) out.grip_miss = std::max(out.grip_miss, glm::length(out.joints.back()[size_t(lhand)] - kGrip));
  }
  return out;
}

// Largest |third difference| / dt³ of any joint over frames [from, to).
float jerk(const Run& r, float dt, int from, int to) {
  float worst = 0.0f;
  const auto& p = r.joints;
  for (int f = std::max(from, 3); f < to && f < int(p.size()); ++f) {
    for (size_t j = 0; j < p[size_t(f)].size(); ++j) {
      const glm::vec3 d = p[size_t(f)][j] - 3.0f * p[size_t(f - 1)][j] + 3.0f * p[size_t(f - 2)][j] - p[size_t(f - 3)][j];
      worst = std::max(worst, glm::length(d) / (dt * dt * dt));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("constraint stage on the punch controller: the fist stays out of the cylinder (penetration with and without)") {
  const Packs* s = test::policy_packs("punch_policy.anpk");
  if (!s) ANIMA_SKIP("build/packs/punch_policy.anpk or humanoid.anpk is not baked (anima-bake build content -o build/packs)");
  constexpr float dt = 1.0f / 60.0f;  // the game's rate
  const Run free = punch(*s, true, false, true, dt, 360), held = punch(*s, true, true, true, dt, 360);
  MESSAGE("punch controller at the cylinder, 6 s at 60 Hz: deepest fist " << 100.0f * free.depth
          << " cm without the constraint, " << 100.0f * held.depth << " cm with it; frames within 5 cm "
          << free.strikes << " / " << held.strikes);
  // The controller does strike the cylinder (its target is the axis), deep inside without the
  // constraint; with it the fist stops at the surface.
  CHECK(free.depth > 0.08f);
  CHECK(held.depth < 0.002f);
  CHECK(held.strikes > 10);
}

TEST_CASE("constraint stage on the punch controller: left hand on a pole, jerk at onset and release with and without the conditional mean") {
  const Packs* s = test::policy_packs("punch_policy.anpk");
  if (!s) ANIMA_SKIP("build/packs/punch_policy.anpk or humanoid.anpk is not baked (anima-bake build content -o build/packs)");
  constexpr float dt = 1.0f / 30.0f;  // the controller's rate: one latent step per frame
  const int on = 30, off = 120, end = 160;
  const Run plain = punch(*s, false, true, false, dt, end, on, off);
  const Run cond = punch(*s, false, true, true, dt, end, on, off);
  const Run floored = punch(*s, false, true, true, dt, end, on, off, 0.85f);
  const Run none = punch(*s, false, false, true, dt, end, on, off);
  const auto report = [&](const char* what, const Run& r) {
    MESSAGE("punch controller, left hand on the pole, pose jerk (m/s^3, max joint), " << std::string(what) << ": onset "
            << jerk(r, dt, on, on + 4) << ", release " << jerk(r, dt, off, off + 4) << ", held "
            << jerk(r, dt, on + 8, off - 4) << "; grip miss " << 1000.0f * r.grip_miss << " mm");
  };
  report("no constraint", none);
  report("clip-pose metric (no conditional mean)", plain);
  report("conditional mean (paper gain)", cond);
  report("conditional mean, min_gain 0.85", floored);
  // The hand holds the pole on every frame while the controller punches.
  CHECK(plain.grip_miss < 1e-3f);
  CHECK(cond.grip_miss < 1e-3f);
  CHECK(floored.grip_miss < 1e-3f);
  // The floored conditional mean releases the hand over several frames instead of one.
  CHECK(jerk(floored, dt, off, off + 4) < 0.5f * jerk(plain, dt, off, off + 4));
}
