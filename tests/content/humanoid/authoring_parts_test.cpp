// The authoring machinery on its own: keyed curves, foot roll pivots, the two-bone IK's limits.
#include <doctest/doctest.h>

#include <cmath>

#include "../../../content/humanoid/src/authoring_math.h"
#include "../../../content/humanoid/src/curve.h"
#include "../../../content/humanoid/src/foot.h"
#include "../../../content/humanoid/src/rig.h"
#include "anima/core/pose.h"

namespace anima::content {
namespace {

TEST_CASE("Curve: passes through its keys, holds flat runs, never overshoots, C1") {
  const Curve c({{0.0f, 0.0f}, {1.0f, 1.0f}, {2.0f, 1.0f}, {3.0f, 4.0f}, {4.0f, 0.0f}});
  const float keys[][2] = {{0, 0}, {1, 1}, {2, 1}, {3, 4}, {4, 0}};
  for (const auto& k : keys) CHECK(c(k[0]) == doctest::Approx(k[1]));
  // The hold between t = 1 and 2 stays exactly at 1; the peak at t = 3 is not exceeded.
  for (float t = 1.0f; t <= 2.0f; t += 0.05f) CHECK(c(t) == doctest::Approx(1.0f).epsilon(1e-6));
  for (float t = 0.0f; t <= 4.0f; t += 0.01f) {
    CHECK(c(t) <= 4.0f + 1e-5f);
    CHECK(c(t) >= -1e-5f);
  }
  // Slope is continuous across keys and matches finite differences.
  for (float t : {0.5f, 1.0f, 2.5f, 3.0f, 3.5f}) {
    const float e = 1e-3f;
    CHECK(c.slope(t) == doctest::Approx((c(t + e) - c(t - e)) / (2 * e)).epsilon(0.02));
  }
  // Open ends hold; explicit slopes are honoured.
  CHECK(c(-1.0f) == 0.0f);
  CHECK(c(9.0f) == doctest::Approx(0.0f));
  const Curve s({{0.0f, 0.0f, 2.0f}, {1.0f, 1.0f}});
  CHECK(s.slope(0.0f) == doctest::Approx(2.0f));
}

TEST_CASE("Curve: C2, the acceleration does not jump at a key") {
  // One-sided second differences just before and just after each interior key agree to their
  // own truncation and rounding error (a C1 cubic Hermite's jumps by 6-11 here: the knee jerk
  // spikes of docs/content.md).
  const Curve c({{0.0f, 0.0f}, {1.0f, 1.0f}, {2.0f, 3.0f}, {3.0f, 2.5f}, {4.0f, 0.0f}});
  const float h = 0.003f;
  for (const float t : {1.0f, 2.0f, 3.0f}) {
    CAPTURE(t);
    const float before = (c(t) - 2.0f * c(t - h) + c(t - 2.0f * h)) / (h * h);
    const float after = (c(t + 2.0f * h) - 2.0f * c(t + h) + c(t)) / (h * h);
    CHECK(std::fabs(before - after) < 0.5f);
  }
  // An end key with a slope leaves with its segment's acceleration, not 0: no undershoot below
  // the hold before it (the quintic with zero end acceleration dipped to -2.9 here).
  const Curve toe({{0.0f, 0.0f}, {0.05f, 0.0f}, {1.0f, 30.0f, 120.0f}});
  for (float t = 0.0f; t <= 1.0f; t += 0.01f) CHECK(toe(t) >= -0.1f);
}

TEST_CASE("Curve: periodic curves wrap with a continuous slope") {
  const Curve c({{0.0f, 0.0f}, {0.25f, 1.0f}, {0.5f, 0.0f}, {0.75f, -1.0f}}, 1.0f);
  CHECK(c(1.25f) == doctest::Approx(c(0.25f)));
  CHECK(c(-0.75f) == doctest::Approx(c(0.25f)));
  CHECK(c(0.999f) == doctest::Approx(c(-0.001f)).epsilon(1e-4));
  CHECK(c.slope(0.9999f) == doctest::Approx(c.slope(0.0001f)).epsilon(0.01));
  CHECK(c.slope(0.0f) > 0.0f);
}

TEST_CASE("foot roll: the carrying point stays put through heel, ball and toe rockers") {
  const Plant plant{{0.3f, 0.0f, 1.2f}, deg(20.0f)};
  auto heel = [](const FootState& s) { return s.heel; };
  auto toe_joint = [](const FootState& s) {
    const FootPose p = foot_pose(s);
    return p.ankle + p.rotation * glm::vec3(0.0f, kBallHeight - dims::kAnkleHeight, dims::kBallForward);
  };
  auto toe_tip = [&](const FootState& s) {
    const FootPose p = foot_pose(s);
    return toe_joint(s) + p.rotation * rot_x(p.toe_bend) * glm::vec3(0.0f, -kBallHeight, dims::kToeLength);
  };
  const FootState flat = foot_on_ground(plant, 0.0f);
  CHECK(glm::length(flat.heel - plant.heel) < 1e-6f);
  CHECK(toe_joint(flat).y == doctest::Approx(kBallHeight));
  CHECK(toe_tip(flat).y == doctest::Approx(0.0f).epsilon(1e-6));
  for (float a : {-20.0f, -10.0f, -2.0f}) {  // heel strike: toes up, heel fixed
    CHECK(glm::length(heel(foot_on_ground(plant, deg(a))) - plant.heel) < 1e-6f);
    CHECK(toe_joint(foot_on_ground(plant, deg(a))).y > kBallHeight);
  }
  for (float a : {5.0f, 25.0f, 45.0f}) {  // heel off: heel up, the toes' hinge fixed, toes flat
    const FootState s = foot_on_ground(plant, deg(a));
    CHECK(glm::length(toe_joint(s) - toe_joint(flat)) < 1e-5f);
    CHECK(s.heel.y > 0.0f);
    CHECK(s.toe_bend == doctest::Approx(-deg(a)));
    CHECK(glm::length(toe_tip(s) - toe_tip(flat)) < 1e-5f);
  }
  for (float q : {5.0f, 15.0f}) {  // toe off: the toe tip fixed
    const FootState s = foot_on_ground(plant, deg(45.0f), deg(q));
    CHECK(glm::length(toe_tip(s) - toe_tip(flat)) < 1e-5f);
    CHECK(toe_joint(s).y > kBallHeight);
  }
}

TEST_CASE("rig: an over-far leg target is softened, never straightened past the soft limit") {
  const Skeleton skeleton = humanoid_skeleton();
  std::vector<Transform> local(skeleton.joint_count()), model(skeleton.joint_count());
  BodyGoal g;
  g.pelvis_position = glm::vec3(0.0f, 1.0f, 0.0f);
  for (float reach : {0.80f, 0.86f, 0.87f, 0.9f, 1.2f}) {
    CAPTURE(reach);
    for (int side = 0; side < 2; ++side) {
      const glm::vec3 hip = rig_hip_position(g.pelvis_position, g.pelvis_rotation, side);
      g.legs[side].foot.ankle = hip + glm::vec3(0.0f, -reach, 0.05f);
    }
    const RigReport r = rig_solve(skeleton, g, local);
    fk_transforms(skeleton, local, model);
    glm::quat knee = local[kLeftLowerLeg].rotation;
    if (knee.w < 0.0f) knee = -knee;
    const float flexion = 2.0f * std::atan2(knee.x, knee.w);
    CHECK(flexion > 0.0f);  // bends forward, never backward
    const float d = glm::length(model[kLeftFoot].translation - model[kLeftUpperLeg].translation);
    CHECK(d <= kMaxReach * dims::kLegLength + 1e-5f);
    if (std::hypot(reach, 0.05f) < kSoftReach * dims::kLegLength) CHECK(r.limb_shortfall[2] < 1e-4f);
  }
}

}  // namespace
}  // namespace anima::content
