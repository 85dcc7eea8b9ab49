// Helpers shared by the tests of `anima-bake build` (content/build_test.cpp, latent/embed_build_test.cpp).
#pragma once

#include <vector>

#include "anima/bake/content_build.h"

namespace anima::test {

// The state of every step of a build, in plan order.
inline std::vector<bake::StepState> step_states(const bake::BuildReport& r) {
  std::vector<bake::StepState> s;
  for (const auto& o : r.steps) s.push_back(o.state);
  return s;
}

}  // namespace anima::test
