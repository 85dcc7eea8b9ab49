// Shared by the character suites: the three-joint skeleton (hips 1 m up, spine 0.5 m above,
// head 0.3 m above that) their synthetic clips animate.
#pragma once

#include <doctest/doctest.h>

#include <vector>

#include "anima/core/skeleton.h"

namespace anima::test {

inline Skeleton three_joint_skeleton() {
  std::vector<Transform> rest(3);
  rest[0].translation = {0.0f, 1.0f, 0.0f};
  rest[1].translation = {0.0f, 0.5f, 0.0f};
  rest[2].translation = {0.0f, 0.3f, 0.0f};
  auto s = Skeleton::create({"hips", "spine", "head"}, {-1, 0, 1}, rest);
  REQUIRE(s.ok());
  return std::move(s).value();
}

}  // namespace anima::test
