#include "anima/core/skeleton.h"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core_test_util.h"

using namespace anima;
using anima::test::make_transform;

namespace {

struct Parts {
  std::vector<std::string> names;
  std::vector<int16_t> parents;
  std::vector<Transform> rest;
  std::vector<int16_t> mirror;
};

// Hips -> Spine -> Head, Spine -> LeftArm, Spine -> RightArm: valid as given.
Parts valid_parts() {
  Parts p;
  p.names = {"Hips", "Spine", "Head", "LeftArm", "RightArm"};
  p.parents = {-1, 0, 1, 1, 1};
  p.rest = std::vector<Transform>(5, Transform::identity());
  return p;
}

std::string create_error(Parts p) {
  Result<Skeleton> s = Skeleton::create(std::move(p.names), std::move(p.parents), std::move(p.rest),
                                        std::move(p.mirror));
  return s.ok() ? std::string() : s.error().message;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::vector<int16_t> derived(std::vector<std::string> names) {
  return mirror_map_from_names(names);
}

}  // namespace

TEST_CASE("Skeleton::create accepts a valid skeleton and keeps its arrays") {
  Parts p = valid_parts();
  p.rest[2] = make_transform({0, 0.3f, 0}, glm::quat(2.0f, 0, 0, 0) * 0.5f);
  Result<Skeleton> s = Skeleton::create(p.names, p.parents, p.rest);
  REQUIRE(s.ok());
  CHECK(s->joint_count() == 5);
  CHECK(s->names()[3] == "LeftArm");
  CHECK(s->parents()[4] == 1);
  CHECK(s->rest_pose()[2].translation.y == doctest::Approx(0.3f));
  CHECK(s->find("Head") == 2);
  CHECK(s->find("RightArm") == 4);
  CHECK(s->find("head") == -1);  // exact match only
  CHECK(s->find("") == -1);
  CHECK(s->mirror()[3] == 4);
  CHECK(s->mirror()[4] == 3);
  CHECK(s->mirror()[1] == 1);
}

TEST_CASE("Skeleton::create rejects an empty or oversized skeleton and mismatched arrays") {
  CHECK(contains(create_error({}), "no joints"));

  Parts big;
  for (int i = 0; i <= Skeleton::kMaxJoints; ++i) {
    big.names.push_back(std::to_string(i));
    big.parents.push_back(static_cast<int16_t>(i - 1));
    big.rest.push_back(Transform::identity());
  }
  CHECK(contains(create_error(big), "1025 joints"));
  big.names.pop_back();
  big.parents.pop_back();
  big.rest.pop_back();
  CHECK(create_error(big).empty());  // exactly kMaxJoints is fine

  Parts p = valid_parts();
  p.names.pop_back();
  CHECK(contains(create_error(p), "4 names"));
  p = valid_parts();
  p.rest.push_back(Transform::identity());
  CHECK(contains(create_error(p), "6 rest transforms"));
}

TEST_CASE("Skeleton::create rejects bad names, naming the joint") {
  Parts p = valid_parts();
  p.names[2] = "";
  CHECK(contains(create_error(p), "joint 2 has an empty name"));

  p = valid_parts();
  p.names[3] = std::string(Skeleton::kMaxNameLength + 1, 'x');
  CHECK(contains(create_error(p), "joint 3 name is longer than 255"));
  p.names[3] = std::string(Skeleton::kMaxNameLength, 'x');
  CHECK(create_error(p).empty());

  p = valid_parts();
  p.names[4] = "Spine";
  const std::string e = create_error(p);
  CHECK(contains(e, "'Spine'"));
  CHECK(contains(e, "joints 1 and 4"));
}

TEST_CASE("Skeleton::create rejects a root that is not first and non-depth-first parents") {
  Parts p = valid_parts();
  p.parents[0] = 1;
  CHECK(contains(create_error(p), "joint 0 'Hips' must be the root"));

  // A second root.
  p = valid_parts();
  p.parents[3] = -1;
  CHECK(contains(create_error(p), "joint 3 'LeftArm' has parent -1"));

  // Parent after the child.
  p = valid_parts();
  p.parents[2] = 3;
  CHECK(contains(create_error(p), "joint 2 'Head' has parent 3"));

  // Parent out of range.
  p = valid_parts();
  p.parents[4] = 99;
  CHECK(contains(create_error(p), "joint 4 'RightArm' has parent 99"));

  // Earlier joint, but not on the current depth-first path: Head (2) is a finished subtree when
  // the chain under LeftArm (3) runs, so joint 4 may not return to it.
  p = valid_parts();
  p.parents = {-1, 0, 1, 1, 2};
  CHECK(contains(create_error(p), "joint 4 'RightArm' has parent 2"));
  p.parents = {-1, 0, 1, 1, 3};  // LeftArm's child: on the path, fine
  CHECK(create_error(p).empty());
}

TEST_CASE("Skeleton::create rejects non-finite and non-unit rest transforms, naming the joint") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  Parts p = valid_parts();
  p.rest[1].translation.z = nan;
  CHECK(contains(create_error(p), "joint 'Spine' rest transform is not finite"));
  p = valid_parts();
  p.rest[2].scale.y = inf;
  CHECK(contains(create_error(p), "joint 'Head' rest transform is not finite"));
  p = valid_parts();
  p.rest[3].rotation.w = nan;
  CHECK(contains(create_error(p), "joint 'LeftArm' rest transform is not finite"));
  p = valid_parts();
  p.rest[4].rotation = glm::quat(1.1f, 0, 0, 0);
  CHECK(contains(create_error(p), "joint 'RightArm' rest rotation is not a unit quaternion"));
  p = valid_parts();
  p.rest[4].rotation = glm::quat(0, 0, 0, 0);
  CHECK(contains(create_error(p), "'RightArm' rest rotation"));

  // Nearly unit rotations are accepted and renormalized.
  p = valid_parts();
  p.rest[4].rotation = glm::quat(1.0005f, 0, 0, 0);
  Result<Skeleton> s = Skeleton::create(p.names, p.parents, p.rest);
  REQUIRE(s.ok());
  CHECK(glm::length(s->rest_pose()[4].rotation) == doctest::Approx(1.0f).epsilon(1e-6));
}

TEST_CASE("Skeleton::create rejects a bad explicit mirror map") {
  Parts p = valid_parts();
  p.mirror = {0, 1, 2, 4};
  CHECK(contains(create_error(p), "mirror map has 4 entries for 5 joints"));

  p.mirror = {0, 1, 2, 4, 5};
  CHECK(contains(create_error(p), "mirror map entry 4 is out of range"));
  p.mirror = {0, 1, 2, -1, 3};
  CHECK(contains(create_error(p), "mirror map entry 3 is out of range"));

  // Not an involution: LeftArm -> RightArm but RightArm -> itself.
  p.mirror = {0, 1, 2, 4, 4};
  CHECK(contains(create_error(p), "pairs joint 'LeftArm' with 'RightArm', which is not mutual"));

  // Mutual, but Head (child of Spine) paired with Spine (child of Hips) breaks structure.
  p.mirror = {0, 2, 1, 3, 4};
  CHECK(contains(create_error(p), "which is not structurally symmetric"));

  // The root may only map to itself.
  p.mirror = {1, 0, 2, 3, 4};
  CHECK(contains(create_error(p), "'Hips'"));

  // A centre joint may hang below a pair: only pairs must be structurally symmetric.
  Parts q = valid_parts();
  q.names.push_back("RightHandEnd");
  q.parents.push_back(4);
  q.rest.push_back(Transform::identity());
  q.mirror = {0, 1, 2, 4, 3, 5};
  Result<Skeleton> with_end = Skeleton::create(q.names, q.parents, q.rest, q.mirror);
  REQUIRE(with_end.ok());
  CHECK(with_end->mirror()[3] == 4);
  CHECK(with_end->mirror()[5] == 5);

  // A valid explicit map is kept even against the names (here: no pairing at all).
  p.mirror = {0, 1, 2, 3, 4};
  Result<Skeleton> s = Skeleton::create(p.names, p.parents, p.rest, p.mirror);
  REQUIRE(s.ok());
  CHECK(s->mirror()[3] == 3);
}

TEST_CASE("mirror_map_from_names pairs common naming styles") {
  SUBCASE("Left/Right words") {
    const auto m = derived({"Hips", "LeftArm", "RightArm", "LeftHandIndex1", "RightHandIndex1"});
    CHECK(m == std::vector<int16_t>{0, 2, 1, 4, 3});
  }
  SUBCASE("lower-case words") {
    const auto m = derived({"head", "leftEye", "rightEye"});
    CHECK(m == std::vector<int16_t>{0, 2, 1});
  }
  SUBCASE("l/r prefix before a capital") {
    const auto m = derived({"hip", "lShldr", "rShldr", "lThigh", "rThigh"});
    CHECK(m == std::vector<int16_t>{0, 2, 1, 4, 3});
  }
  SUBCASE("L/R prefix before a capital (CMU)") {
    const auto m = derived({"Hips", "LHipJoint", "RHipJoint", "LThumb", "RThumb", "LowerBack"});
    CHECK(m == std::vector<int16_t>{0, 2, 1, 4, 3, 5});
  }
  SUBCASE("_l/_r and _L/_R suffixes") {
    const auto m = derived({"pelvis", "hand_l", "hand_r", "Shoulder_L", "Shoulder_R"});
    CHECK(m == std::vector<int16_t>{0, 2, 1, 4, 3});
  }
  SUBCASE("Mixamo namespace prefix") {
    const auto m =
        derived({"mixamorig:Hips", "mixamorig:LeftHand", "mixamorig:RightHand", "mixamorig:Spine"});
    CHECK(m == std::vector<int16_t>{0, 2, 1, 3});
  }
  SUBCASE(".L/.R suffixes (Blender)") {
    const auto m = derived({"root", "Hand.L", "Hand.R", "thigh.l", "thigh.r"});
    CHECK(m == std::vector<int16_t>{0, 2, 1, 4, 3});
  }
  SUBCASE("names that only look sided stay centred") {
    const auto m = derived({"Root", "LowerBack", "Ball", "Spinal", "Rib", "Lid", "LeftOnly"});
    CHECK(m == std::vector<int16_t>{0, 1, 2, 3, 4, 5, 6});
  }
}

TEST_CASE("A derived mirror map drops pairs that are not structurally symmetric") {
  // LeftHand hangs off LeftArm, RightHand off Spine: the hands cannot mirror each other, while the
  // arms still can.
  std::vector<std::string> names = {"Hips",     "Spine",    "LeftArm",
                                    "LeftHand", "RightArm", "RightHand"};
  std::vector<int16_t> parents = {-1, 0, 1, 2, 1, 1};
  Result<Skeleton> s =
      Skeleton::create(names, parents, std::vector<Transform>(6, Transform::identity()));
  REQUIRE(s.ok());
  CHECK(s->mirror()[2] == 4);
  CHECK(s->mirror()[4] == 2);
  CHECK(s->mirror()[3] == 3);
  CHECK(s->mirror()[5] == 5);

  // Arms under different parents: the arms unpair, and so must the hands below them.
  names = {"Hips", "Spine", "LeftArm", "LeftHand", "RightArm", "RightHand"};
  parents = {-1, 0, 1, 2, 0, 4};
  s = Skeleton::create(names, parents, std::vector<Transform>(6, Transform::identity()));
  REQUIRE(s.ok());
  for (int i = 0; i < 6; ++i) CHECK(s->mirror()[i] == i);
}

TEST_CASE("The test skeleton is symmetric with the map the names give") {
  const Skeleton s = anima::test::symmetric_skeleton();
  CHECK(std::vector<int16_t>(s.mirror().begin(), s.mirror().end()) ==
        std::vector<int16_t>{0, 1, 2, 5, 6, 3, 4, 8, 7});
}
