// Helpers for the core runtime tests: a small left/right-symmetric skeleton, deterministic random
// transforms and tolerant comparisons.
#pragma once

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/skeleton.h"
#include "anima/core/transform.h"

namespace anima::test {

// Deterministic across standard libraries (std:: distributions are not).
class Rng {
 public:
  explicit Rng(uint64_t seed) : s_(seed * 0x9E3779B97F4A7C15ull + 1) {}
  // Uniform in [lo, hi).
  float uniform(float lo, float hi) {
    s_ = s_ * 6364136223846793005ull + 1442695040888963407ull;
    const double u = static_cast<double>(s_ >> 11) / static_cast<double>(1ull << 53);
    return static_cast<float>(lo + (hi - lo) * u);
  }
  glm::vec3 vec3(float r) { return {uniform(-r, r), uniform(-r, r), uniform(-r, r)}; }
  glm::quat quat() {
    for (;;) {
      const glm::quat q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      const float l = glm::length(q);
      if (l > 0.1f && l <= 1.0f) return q / l;
    }
  }
  // A rotation within `angle` radians of identity.
  glm::quat small_quat(float angle) {
    const glm::vec3 axis = glm::normalize(vec3(1.0f) + glm::vec3(1e-3f, 0, 0));
    return glm::angleAxis(uniform(-angle, angle), axis);
  }

 private:
  uint64_t s_;
};

inline Transform make_transform(glm::vec3 t, glm::quat r = glm::quat(1, 0, 0, 0),
                                glm::vec3 s = glm::vec3(1.0f)) {
  Transform x;
  x.translation = t;
  x.rotation = r;
  x.scale = s;
  return x;
}

// Reflection through the YZ plane of a point, and the matching conjugation of a rotation.
inline glm::vec3 reflect_x(const glm::vec3& p) { return {-p.x, p.y, p.z}; }
inline glm::quat reflect_x(const glm::quat& q) { return glm::quat(q.w, q.x, -q.y, -q.z); }

// A left/right-symmetric humanoid stub: paired joints' rest offsets and rotations are mirror
// images, centre joints lie on the YZ plane.
//   0 Hips, 1 Spine, 2 Head, 3 LeftArm, 4 LeftHand, 5 RightArm, 6 RightHand, 7 LeftLeg, 8 RightLeg
inline Skeleton symmetric_skeleton() {
  const glm::quat arm = glm::angleAxis(0.4f, glm::normalize(glm::vec3(0.2f, 0.5f, 1.0f)));
  const glm::quat leg = glm::angleAxis(-0.2f, glm::normalize(glm::vec3(1.0f, 0.3f, -0.1f)));
  std::vector<std::string> names = {"Hips",     "Spine",     "Head",    "LeftArm", "LeftHand",
                                    "RightArm", "RightHand", "LeftLeg", "RightLeg"};
  std::vector<int16_t> parents = {-1, 0, 1, 1, 3, 1, 5, 0, 0};
  std::vector<Transform> rest = {
      make_transform({0.0f, 1.0f, 0.0f}),
      make_transform({0.0f, 0.2f, 0.05f}, glm::angleAxis(0.1f, glm::vec3(1, 0, 0))),
      make_transform({0.0f, 0.3f, 0.0f}),
      make_transform({0.2f, 0.1f, 0.0f}, arm),
      make_transform({0.3f, 0.0f, 0.02f}),
      make_transform({-0.2f, 0.1f, 0.0f}, reflect_x(arm)),
      make_transform({-0.3f, 0.0f, 0.02f}),
      make_transform({0.1f, -0.1f, 0.0f}, leg),
      make_transform({-0.1f, -0.1f, 0.0f}, reflect_x(leg)),
  };
  Result<Skeleton> s = Skeleton::create(std::move(names), std::move(parents), std::move(rest));
  REQUIRE_MESSAGE(s.ok(), (s.ok() ? std::string() : s.error().message));
  return std::move(s).value();
}

inline Clip make_clip(std::string name, float rate, int joints, std::vector<Transform> frames,
                      std::vector<RootSample> root = {}, bool looping = false) {
  Result<Clip> c =
      Clip::create(std::move(name), rate, joints, std::move(frames), std::move(root), looping);
  REQUIRE_MESSAGE(c.ok(), (c.ok() ? std::string() : c.error().message));
  return std::move(c).value();
}

inline float distance(const glm::vec3& a, const glm::vec3& b) { return glm::length(a - b); }
inline float distance(const glm::vec2& a, const glm::vec2& b) { return glm::length(a - b); }
inline float angle(const glm::quat& a, const glm::quat& b) { return quat_angle_between(a, b); }

}  // namespace anima::test
