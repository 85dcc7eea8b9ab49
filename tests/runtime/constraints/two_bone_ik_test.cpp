// Two-bone IK: reachable targets met within 1 mm, bend limits and bone lengths kept, the bend
// never flips, unreachable and degenerate input gives reached = false and a finite pose.
#define ANIMA_ALLOC_COUNTER_DEFINE
#include "../../alloc_counter.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "anima/constraints/two_bone_ik.h"
#include "anima/core/pose.h"
#include "anima/core/skeleton.h"

using namespace anima;
using namespace anima::constraints;

namespace {

constexpr float kPi = 3.14159265f;

// root -> hip -> knee -> ankle, a leg hanging along -Y, thigh 0.45 m, shin 0.42 m; the knee's hinge
// is +X (a positive rotation swings the shin backwards, so the knee points forward, +Z).
struct Leg {
  Skeleton skeleton;
  std::vector<Transform> local, model;
  Leg(float thigh = 0.45f, float shin = 0.42f) {
    std::vector<Transform> rest(4);
    rest[0].translation = {0.0f, 1.0f, 0.0f};
    rest[1].translation = {0.1f, -0.05f, 0.0f};
    rest[2].translation = {0.0f, -thigh, 0.0f};
    rest[3].translation = {0.0f, -shin, 0.0f};
    skeleton = Skeleton::create({"root", "hip", "knee", "ankle"}, {-1, 0, 1, 2}, rest).value();
    local = rest;
    model.resize(4);
    fk();
  }
  void fk() { fk_transforms(skeleton, local, model); }
  TwoBoneIKInput input(const glm::vec3& target) const {
    TwoBoneIKInput in;
    in.start = model[1];
    in.mid = model[2];
    in.end = model[3];
    in.target = target;
    in.mid_axis = {1.0f, 0.0f, 0.0f};
    return in;
  }
  // Signed bend of the knee about its model-space hinge (positive = the allowed way).
  float signed_bend() const {
    const glm::vec3 u = glm::normalize(model[2].translation - model[1].translation);
    const glm::vec3 l = glm::normalize(model[3].translation - model[2].translation);
    const glm::vec3 h = model[2].rotation * glm::vec3(1.0f, 0.0f, 0.0f);
    return std::atan2(glm::dot(glm::cross(u, l), h), glm::dot(u, l));
  }
};

bool finite_pose(const std::vector<Transform>& pose) {
  for (const Transform& t : pose) {
    if (!std::isfinite(t.translation.x + t.translation.y + t.translation.z + t.rotation.x +
                       t.rotation.y + t.rotation.z + t.rotation.w)) {
      return false;
    }
  }
  return true;
}

glm::quat random_rotation(std::mt19937& rng, float max_angle) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  glm::vec3 axis(u(rng), u(rng), u(rng));
  if (glm::length(axis) < 1e-3f) axis = {0.0f, 0.0f, 1.0f};
  return glm::angleAxis(max_angle * u(rng), glm::normalize(axis));
}

}  // namespace

TEST_CASE("two-bone IK: reachable targets are met within 1 mm; bone lengths and limits are kept") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int tried = 0;
  for (int trial = 0; trial < 500; ++trial) {
    Leg leg;
    leg.local[1].rotation = random_rotation(rng, 1.2f);
    leg.local[2].rotation = glm::angleAxis(0.8f * u(rng), glm::vec3(1.0f, 0.0f, 0.0f));  // +-46 deg
    leg.fk();
    // A target at a reachable distance in a random direction from the hip.
    // Reach with the bend in [0, 2.8]: from 0.147 m to 0.87 m.
    const float dist = 0.16f + 0.7f * (0.5f + 0.5f * u(rng));
    glm::vec3 dir(u(rng), u(rng), u(rng));
    if (glm::length(dir) < 1e-2f) continue;
    const glm::vec3 target = leg.model[1].translation + dist * glm::normalize(dir);
    TwoBoneIKInput in = leg.input(target);
    in.pole = {0.0f, 0.0f, 1.0f};
    in.max_bend = 2.8f;
    const TwoBoneIKResult r = solve_two_bone_ik(in);
    REQUIRE(r.valid);
    CHECK(r.reached);
    apply_two_bone_ik(r, 1, 2, leg.local);
    leg.fk();
    CHECK(glm::length(leg.model[3].translation - target) < 1e-3f);
    CHECK(glm::length(r.end_position - leg.model[3].translation) < 1e-4f);
    CHECK(glm::length(leg.model[2].translation - leg.model[1].translation) == doctest::Approx(0.45f).epsilon(1e-4));
    CHECK(glm::length(leg.model[3].translation - leg.model[2].translation) == doctest::Approx(0.42f).epsilon(1e-4));
    const float bend = leg.signed_bend();
    CHECK(bend >= -1e-3f);
    CHECK(bend <= 2.8f + 1e-3f);
    CHECK(bend == doctest::Approx(r.bend).epsilon(1e-2));
    ++tried;
  }
  CHECK(tried > 450);
}

TEST_CASE("two-bone IK: the bend points toward the pole vector") {
  for (const glm::vec3 pole : {glm::vec3(0, 0, 1), glm::vec3(1, 0, 0), glm::vec3(-1, 0, 1)}) {
    Leg leg;
    leg.local[2].rotation = glm::angleAxis(0.3f, glm::vec3(1.0f, 0.0f, 0.0f));
    leg.fk();
    const glm::vec3 target = leg.model[1].translation + glm::vec3(0.0f, -0.6f, 0.0f);
    TwoBoneIKInput in = leg.input(target);
    in.pole = pole;
    const TwoBoneIKResult r = solve_two_bone_ik(in);
    REQUIRE(r.reached);
    apply_two_bone_ik(r, 1, 2, leg.local);
    leg.fk();
    // The knee's offset from the hip-target line, across it: along the pole's horizontal part.
    const glm::vec3 knee = leg.model[2].translation - leg.model[1].translation;
    const glm::vec3 off = glm::normalize(glm::vec3(knee.x, 0.0f, knee.z));
    CHECK(glm::dot(off, glm::normalize(glm::vec3(pole.x, 0.0f, pole.z))) > 0.999f);
  }
}

TEST_CASE("two-bone IK: a hyperextended input knee is bent the allowed way, never flipped") {
  Leg leg;
  leg.local[2].rotation = glm::angleAxis(-0.6f, glm::vec3(1.0f, 0.0f, 0.0f));  // bent backwards
  leg.fk();
  CHECK(leg.signed_bend() < -0.5f);
  const glm::vec3 target = leg.model[1].translation + glm::vec3(0.0f, -0.7f, 0.05f);
  const TwoBoneIKResult r = solve_two_bone_ik(leg.input(target));
  REQUIRE(r.reached);
  apply_two_bone_ik(r, 1, 2, leg.local);
  leg.fk();
  CHECK(leg.signed_bend() > 0.3f);
  CHECK(glm::length(leg.model[3].translation - target) < 1e-3f);
}

TEST_CASE("two-bone IK: out-of-reach targets give the nearest pose inside the limits, reached = false") {
  Leg leg;
  leg.local[2].rotation = glm::angleAxis(0.5f, glm::vec3(1.0f, 0.0f, 0.0f));
  leg.fk();
  const glm::vec3 hip = leg.model[1].translation;
  SUBCASE("too far: straight (min_bend) toward the target") {
    TwoBoneIKInput in = leg.input(hip + glm::vec3(0.0f, -2.0f, 1.0f));
    in.min_bend = 0.05f;
    const TwoBoneIKResult r = solve_two_bone_ik(in);
    CHECK(r.valid);
    CHECK_FALSE(r.reached);
    CHECK(r.bend == doctest::Approx(0.05f).epsilon(1e-3));
    apply_two_bone_ik(r, 1, 2, leg.local);
    leg.fk();
    const glm::vec3 reach = leg.model[3].translation - hip;
    CHECK(glm::dot(glm::normalize(reach), glm::normalize(glm::vec3(0.0f, -2.0f, 1.0f))) > 0.9999f);
    CHECK(leg.signed_bend() == doctest::Approx(0.05f).epsilon(1e-2));
  }
  SUBCASE("too close for the bend limit") {
    TwoBoneIKInput in = leg.input(hip + glm::vec3(0.0f, -0.1f, 0.0f));
    in.max_bend = 2.0f;
    const TwoBoneIKResult r = solve_two_bone_ik(in);
    CHECK_FALSE(r.reached);
    CHECK(r.bend == doctest::Approx(2.0f).epsilon(1e-3));
    apply_two_bone_ik(r, 1, 2, leg.local);
    leg.fk();
    CHECK(finite_pose(leg.local));
    CHECK(leg.signed_bend() == doctest::Approx(2.0f).epsilon(1e-2));
  }
  SUBCASE("soften eases the last stretch: short of a target at 99% reach") {
    TwoBoneIKInput in = leg.input(hip + glm::vec3(0.0f, -0.87f * 0.99f, 0.0f));
    in.soften = 0.9f;
    const TwoBoneIKResult r = solve_two_bone_ik(in);
    CHECK_FALSE(r.reached);
    CHECK(r.bend > 0.1f);
    const float got = glm::length(r.end_position - hip);
    CHECK(got < 0.87f * 0.99f - 0.005f);
    CHECK(got > 0.87f * 0.9f);
    in.soften = 1.0f;
    CHECK(solve_two_bone_ik(in).reached);
  }
}

TEST_CASE("two-bone IK: degenerate and non-finite input gives reached = false and identity") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  Leg leg;
  leg.local[2].rotation = glm::angleAxis(0.4f, glm::vec3(1.0f, 0.0f, 0.0f));
  leg.fk();
  const glm::vec3 hip = leg.model[1].translation;
  std::vector<TwoBoneIKInput> bad;
  bad.push_back(leg.input(glm::vec3(nan, 0.0f, 0.0f)));
  bad.push_back(leg.input(glm::vec3(0.0f, inf, 0.0f)));
  bad.push_back(leg.input(hip));  // the target at the start joint
  TwoBoneIKInput in = leg.input(hip + glm::vec3(0.0f, -0.5f, 0.0f));
  in.start.rotation.x = nan;
  bad.push_back(in);
  in = leg.input(hip + glm::vec3(0.0f, -0.5f, 0.0f));
  in.mid.translation = in.start.translation;  // zero-length thigh
  bad.push_back(in);
  in = leg.input(hip + glm::vec3(0.0f, -0.5f, 0.0f));
  in.end.translation = in.mid.translation;  // zero-length shin
  bad.push_back(in);
  in = leg.input(hip + glm::vec3(0.0f, -0.5f, 0.0f));
  in.mid_axis = glm::vec3(0.0f);
  bad.push_back(in);
  in = leg.input(hip + glm::vec3(0.0f, -0.5f, 0.0f));
  in.mid_axis = glm::vec3(0.0f, 1.0f, 0.0f);  // the hinge along the shin: it cannot bend
  bad.push_back(in);
  in = leg.input(hip + glm::vec3(0.0f, -0.5f, 0.0f));
  in.weight = nan;
  in.max_bend = nan;
  bad.push_back(in);
  for (const TwoBoneIKInput& b : bad) {
    const TwoBoneIKResult r = solve_two_bone_ik(b);
    CHECK_FALSE(r.reached);
    CHECK_FALSE(r.valid);
    CHECK(r.start_correction == glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    CHECK(r.mid_correction == glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    std::vector<Transform> pose = leg.local;
    apply_two_bone_ik(r, 1, 2, pose);
    CHECK(finite_pose(pose));
  }
  // A NaN weight alone counts as 0: a valid solve that changes nothing.
  in = leg.input(hip + glm::vec3(0.0f, -0.5f, 0.2f));
  in.weight = nan;
  const TwoBoneIKResult r = solve_two_bone_ik(in);
  CHECK(r.valid);
  CHECK(r.start_correction == glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
}

TEST_CASE("two-bone IK: weight blends from the input pose; deterministic; allocation-free") {
  Leg leg;
  leg.local[2].rotation = glm::angleAxis(0.4f, glm::vec3(1.0f, 0.0f, 0.0f));
  leg.fk();
  TwoBoneIKInput in = leg.input(leg.model[1].translation + glm::vec3(0.2f, -0.6f, 0.1f));
  const TwoBoneIKResult full = solve_two_bone_ik(in);
  in.weight = 0.0f;
  const TwoBoneIKResult none = solve_two_bone_ik(in);
  CHECK(quat_angle_between(none.start_correction, glm::quat(1, 0, 0, 0)) < 1e-6f);
  CHECK(quat_angle_between(none.mid_correction, glm::quat(1, 0, 0, 0)) < 1e-6f);
  in.weight = 0.5f;
  const TwoBoneIKResult half = solve_two_bone_ik(in);
  CHECK(quat_angle_between(half.mid_correction, glm::quat(1, 0, 0, 0)) ==
        doctest::Approx(0.5f * quat_angle_between(full.mid_correction, glm::quat(1, 0, 0, 0))).epsilon(1e-3));
  CHECK(half.reached == full.reached);  // reached describes the full-weight solution

  in.weight = 1.0f;
  const long before = anima::test::allocation_count();
  TwoBoneIKResult again{};
  for (int i = 0; i < 100; ++i) again = solve_two_bone_ik(in);
  const long after = anima::test::allocation_count();
  CHECK(anima::test::allocation_counter_works());
  CHECK(after == before);
  CHECK(std::memcmp(&again, &full, sizeof(full)) == 0);
}
