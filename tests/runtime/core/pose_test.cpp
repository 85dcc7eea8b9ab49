#include "anima/core/pose.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <string>

#include "core_test_util.h"

using namespace anima;
using anima::test::angle;
using anima::test::distance;
using anima::test::make_transform;

namespace {

constexpr float kHalfPi = std::numbers::pi_v<float> / 2.0f;

// root -> a -> b, plus c under root: a simple chain with known answers.
Skeleton chain_skeleton() {
  Result<Skeleton> s = Skeleton::create({"root", "a", "b", "c"}, {-1, 0, 1, 0},
                                        std::vector<Transform>(4, Transform::identity()));
  REQUIRE(s.ok());
  return std::move(s).value();
}

glm::vec3 mat_translation(const glm::mat4& m) { return glm::vec3(m[3]); }

}  // namespace

TEST_CASE("fk_transforms gives known positions on a chain") {
  const Skeleton s = chain_skeleton();
  // Root at (0, 1, 0) turned +90 degrees about +Y, so its +Z points along world +X.
  std::vector<Transform> local = {
      make_transform({0, 1, 0}, quat_from_yaw(kHalfPi)),
      make_transform({0, 0, 1}, glm::angleAxis(kHalfPi, glm::vec3(1, 0, 0))),
      make_transform({0, 0, 2}),
      make_transform({1, 0, 0}),
  };
  std::vector<Transform> model(4);
  fk_transforms(s, local, model);
  CHECK(distance(model[0].translation, {0, 1, 0}) < 1e-6f);
  CHECK(distance(model[1].translation, {1, 1, 0}) < 1e-6f);
  // a is pitched +90 degrees about its x, so its +Z now points down (-Y) in the root frame.
  CHECK(distance(model[2].translation, {1, -1, 0}) < 1e-6f);
  // The root's +X maps to world -Z under +90 degrees of yaw.
  CHECK(distance(model[3].translation, {0, 1, -1}) < 1e-6f);
  const glm::quat expected = quat_from_yaw(kHalfPi) * glm::angleAxis(kHalfPi, glm::vec3(1, 0, 0));
  CHECK(angle(model[2].rotation, expected) < 1e-6f);
}

TEST_CASE("fk_transforms applies parent scale to child offsets") {
  const Skeleton s = chain_skeleton();
  std::vector<Transform> local = {
      make_transform({0, 0, 0}, glm::quat(1, 0, 0, 0), glm::vec3(2.0f)),
      make_transform({0, 1, 0}),
      make_transform({0, 1, 0}, glm::quat(1, 0, 0, 0), glm::vec3(0.5f)),
      make_transform({1, 0, 0}),
  };
  std::vector<Transform> model(4);
  fk_transforms(s, local, model);
  CHECK(distance(model[1].translation, {0, 2, 0}) < 1e-6f);
  CHECK(distance(model[2].translation, {0, 4, 0}) < 1e-6f);
  CHECK(model[2].scale.x == doctest::Approx(1.0f));
  CHECK(distance(model[3].translation, {2, 0, 0}) < 1e-6f);
}

TEST_CASE("fk_matrices matches fk_transforms under uniform scale") {
  const Skeleton s = anima::test::symmetric_skeleton();
  anima::test::Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Transform> local(s.joint_count());
    for (auto& t : local) {
      t = make_transform(rng.vec3(1.0f), rng.quat(), glm::vec3(rng.uniform(0.5f, 1.5f)));
    }
    std::vector<Transform> model(s.joint_count());
    std::vector<glm::mat4> mats(s.joint_count());
    fk_transforms(s, local, model);
    fk_matrices(s, local, mats);
    for (int j = 0; j < s.joint_count(); ++j) {
      const glm::mat4 expected = transform_to_mat4(model[j]);
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) CHECK(std::fabs(mats[j][c][r] - expected[c][r]) < 1e-4f);
      }
    }
  }
}

TEST_CASE("fk_matrices is exact under non-uniform scale where TRS composition is not") {
  // A parent scaled (2, 1, 1) and a child rotated 90 degrees about Z: the matrix product shears,
  // and a child point at (1, 0, 0) must land where the matrices say.
  Result<Skeleton> s =
      Skeleton::create({"p", "c"}, {-1, 0}, std::vector<Transform>(2, Transform::identity()));
  REQUIRE(s.ok());
  std::vector<Transform> local = {
      make_transform({0, 0, 0}, glm::quat(1, 0, 0, 0), {2, 1, 1}),
      make_transform({1, 0, 0}, glm::angleAxis(kHalfPi, glm::vec3(0, 0, 1))),
  };
  std::vector<glm::mat4> mats(2);
  fk_matrices(*s, local, mats);
  CHECK(distance(mat_translation(mats[1]), {2, 0, 0}) < 1e-6f);
  // Child +X axis -> parent +Y (rotation), which the parent's scale leaves alone.
  const glm::vec3 px = glm::vec3(mats[1] * glm::vec4(1, 0, 0, 1));
  CHECK(distance(px, {2, 1, 0}) < 1e-6f);
  // Child +Y axis -> parent -X, stretched by the parent's x scale: (0, 2, 0) -> (-1, 0, 0) in the
  // unscaled parent, (-2, 0, 0) after it.
  const glm::vec3 py = glm::vec3(mats[1] * glm::vec4(0, 2, 0, 1));
  CHECK(distance(py, {-2, 0, 0}) < 1e-6f);
  // The TRS product (no shear) puts the same point elsewhere, which is why fk_matrices exists.
  std::vector<Transform> model(2);
  fk_transforms(*s, local, model);
  CHECK(distance(transform_point(model[1], {0, 2, 0}), {-2, 0, 0}) > 1.0f);
}

TEST_CASE("model_to_local inverts fk_transforms") {
  const Skeleton s = anima::test::symmetric_skeleton();
  anima::test::Rng rng(11);
  std::vector<Transform> local(s.joint_count());
  for (auto& t : local) t = make_transform(rng.vec3(2.0f), rng.quat(), glm::vec3(1.3f));
  std::vector<Transform> model(s.joint_count()), back(s.joint_count());
  fk_transforms(s, local, model);
  model_to_local(s, model, back);
  for (int j = 0; j < s.joint_count(); ++j) {
    CHECK(distance(back[j].translation, local[j].translation) < 1e-5f);
    CHECK(angle(back[j].rotation, local[j].rotation) < 1e-5f);
    CHECK(distance(back[j].scale, local[j].scale) < 1e-5f);
  }
}

TEST_CASE("skinning_matrices multiplies model by inverse bind") {
  const glm::mat4 model = transform_to_mat4(make_transform({1, 2, 3}, quat_from_yaw(0.3f)));
  const glm::mat4 bind = glm::inverse(model);
  std::vector<glm::mat4> m = {model, model}, ib = {bind, glm::mat4(1.0f)}, out(2);
  skinning_matrices(m, ib, out);
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      CHECK(out[0][c][r] == doctest::Approx(c == r ? 1.0f : 0.0f).epsilon(1e-5));
      CHECK(out[1][c][r] == model[c][r]);
    }
  }
}

TEST_CASE("pose_blend lerps translation and scale and slerps rotation on the short arc") {
  std::vector<Transform> a = {make_transform({0, 0, 0}, quat_from_yaw(0.2f), glm::vec3(1.0f))};
  std::vector<Transform> b = {make_transform({2, 4, -2}, -quat_from_yaw(1.0f), glm::vec3(3.0f))};
  std::vector<Transform> out(1);
  pose_blend(a, b, 0.25f, out);
  CHECK(distance(out[0].translation, {0.5f, 1.0f, -0.5f}) < 1e-6f);
  CHECK(distance(out[0].scale, glm::vec3(1.5f)) < 1e-6f);
  CHECK(angle(out[0].rotation, quat_from_yaw(0.4f)) < 1e-5f);
  pose_blend(a, b, 0.0f, out);
  CHECK(angle(out[0].rotation, a[0].rotation) < 1e-6f);
  pose_blend(a, b, 1.0f, out);
  CHECK(angle(out[0].rotation, b[0].rotation) < 1e-6f);
}

// ---- Fast paths (pose.cpp: four-joint SoA local matrices, affine composition, SSE products) ----

namespace {

// A depth-first tree of `n` joints (prefixes of this parent list are valid skeletons).
Skeleton tree_skeleton(int n) {
  const std::vector<int16_t> all = {-1, 0, 1, 2, 1, 4, 5, 0, 7, 8, 0, 10, 11, 12, 13, 11, 15};
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) names.push_back("j" + std::to_string(i));
  Result<Skeleton> s = Skeleton::create(std::move(names), {all.begin(), all.begin() + n},
                                        std::vector<Transform>(n, Transform::identity()));
  REQUIRE(s.ok());
  return std::move(s).value();
}

}  // namespace

TEST_CASE("fk_matrices equals the 4x4 products of transform_to_mat4 under non-uniform scale") {
  test::Rng rng(11);
  for (int n = 1; n <= 17; ++n) {
    const Skeleton skeleton = tree_skeleton(n);
    for (int round = 0; round < 20; ++round) {
      std::vector<Transform> local(n);
      for (Transform& t : local) {
        t = make_transform(rng.vec3(1.0f), rng.quat(),
                           round % 2 ? glm::vec3(1.0f)
                                     : glm::vec3(rng.uniform(0.5f, 2.0f), rng.uniform(0.5f, 2.0f),
                                                 rng.uniform(0.5f, 2.0f)));
      }
      std::vector<glm::mat4> mats(n), expected(n);
      fk_matrices(skeleton, local, mats);
      for (int i = 0; i < n; ++i) {
        const glm::mat4 m = transform_to_mat4(local[i]);
        const int p = skeleton.parents()[i];
        expected[i] = p < 0 ? m : expected[p] * m;
      }
      for (int i = 0; i < n; ++i) {
        for (int c = 0; c < 4; ++c) {
          for (int r = 0; r < 4; ++r) {
            // Same operations in the same order: equal up to the sign of a zero.
            CHECK(mats[i][c][r] == expected[i][c][r]);
          }
        }
      }
    }
  }
}

TEST_CASE("skinning_matrices equals glm's 4x4 product bit for bit") {
  test::Rng rng(12);
  std::vector<glm::mat4> model(7), inverse_bind(7), out(7);
  for (int i = 0; i < 7; ++i) {
    for (int c = 0; c < 4; ++c) {
      model[i][c] = glm::vec4(rng.vec3(3.0f), rng.uniform(-1, 1));
      inverse_bind[i][c] = glm::vec4(rng.vec3(3.0f), rng.uniform(-1, 1));
    }
  }
  skinning_matrices(model, inverse_bind, out);
  for (int i = 0; i < 7; ++i) {
    const glm::mat4 e = model[i] * inverse_bind[i];
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) CHECK(out[i][c][r] == e[c][r]);
    }
  }
}

#ifdef NDEBUG
TEST_CASE("fk_matrices and skinning_matrices with wrong span sizes stay in bounds (release)") {
  const Skeleton skeleton = tree_skeleton(6);
  std::vector<Transform> local(6, make_transform({0.0f, 1.0f, 0.0f}));
  const glm::mat4 marker(7.0f);
  std::vector<glm::mat4> model(9, marker);
  fk_matrices(skeleton, local, model);  // longer output: the extra matrices are not touched
  CHECK(distance(mat_translation(model[3]), {0, 4, 0}) < 1e-6f);
  CHECK(model[6] == marker);
  std::vector<glm::mat4> shorter(2);
  fk_matrices(skeleton, local, shorter);  // shorter output: its prefix
  CHECK(distance(mat_translation(shorter[1]), {0, 2, 0}) < 1e-6f);
  fk_matrices(skeleton, std::span<const Transform>(local).first(3), model);
  std::vector<glm::mat4> out(1);
  skinning_matrices(model, std::span<const glm::mat4>(model).first(1), out);
  CHECK(out[0] == model[0] * model[0]);
}
#endif
