#include <doctest/doctest.h>

#include <cmath>
#include <initializer_list>

#include "anima/core/transform.h"

using namespace anima;

TEST_CASE("quat_slerp takes the shortest arc and stays unit length") {
  const glm::quat a = quat_from_yaw(0.1f);
  const glm::quat b = -quat_from_yaw(0.5f);  // same rotation, opposite sign
  const glm::quat m = quat_slerp(a, b, 0.5f);
  CHECK(glm::length(m) == doctest::Approx(1.0f).epsilon(1e-6));
  CHECK(quat_heading(m) == doctest::Approx(0.3f).epsilon(1e-5));
}

TEST_CASE("quat_heading reads yaw about +Y from the +Z forward axis") {
  for (float yaw : {-3.0f, -1.0f, 0.0f, 0.7f, 2.5f}) {
    CHECK(quat_heading(quat_from_yaw(yaw)) == doctest::Approx(yaw).epsilon(1e-5));
  }
}

TEST_CASE("transform_inverse undoes transform_mul") {
  Transform t;
  t.translation = {1.0f, -2.0f, 0.5f};
  t.rotation = glm::normalize(glm::quat(0.9f, 0.1f, -0.3f, 0.2f));
  t.scale = glm::vec3(2.0f);
  const Transform id = transform_mul(transform_inverse(t), t);
  CHECK(glm::length(id.translation) < 1e-5f);
  CHECK(quat_angle_between(id.rotation, glm::quat(1, 0, 0, 0)) < 1e-3f);
  const glm::vec3 p(0.3f, 0.4f, -0.5f);
  const glm::vec3 q = transform_point(transform_inverse(t), transform_point(t, p));
  CHECK(glm::length(q - p) < 1e-5f);
}

TEST_CASE("quat_angle_between resolves small angles and ignores the sign") {
  for (float a : {1e-5f, 1e-4f, 1e-3f, 0.5f, 3.0f}) {
    const glm::quat q = glm::angleAxis(a, glm::normalize(glm::vec3(1.0f, -2.0f, 0.5f)));
    const glm::quat p = quat_from_yaw(0.7f);
    CHECK(quat_angle_between(p, p * q) == doctest::Approx(a).epsilon(1e-3));
    CHECK(quat_angle_between(p, -(p * q)) == doctest::Approx(a).epsilon(1e-3));
  }
  CHECK(quat_angle_between(quat_from_yaw(0.2f), quat_from_yaw(0.2f)) == 0.0f);
}

TEST_CASE("quat_slerp interpolates small steps accurately") {
  const glm::quat a = quat_from_yaw(1.0f);
  const glm::quat b = quat_from_yaw(1.0f + 2e-3f);
  CHECK(quat_heading(quat_slerp(a, b, 0.25f)) == doctest::Approx(1.0005f).epsilon(1e-6));
}
