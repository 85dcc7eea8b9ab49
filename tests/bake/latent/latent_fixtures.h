// Synthetic motion for the latent-model tests: a small chain skeleton walking forward while its
// joints swing periodically, so every channel of Y and Ẏ has structure a GP can learn.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/skeleton.h"

namespace anima::test {

inline Skeleton latent_test_skeleton() {
  std::vector<std::string> names = {"Hips", "Spine", "LeftLeg", "LeftFoot", "RightLeg", "RightFoot"};
  std::vector<int16_t> parents = {-1, 0, 0, 2, 0, 4};
  std::vector<Transform> rest(6);
  rest[0].translation = {0.0f, 1.0f, 0.0f};
  rest[1].translation = {0.0f, 0.2f, 0.0f};
  rest[2].translation = {0.1f, -0.1f, 0.0f};
  rest[3].translation = {0.0f, -0.45f, 0.0f};
  rest[4].translation = {-0.1f, -0.1f, 0.0f};
  rest[5].translation = {0.0f, -0.45f, 0.0f};
  return std::move(Skeleton::create(names, parents, rest).value());
}

// A gait-like clip: `frames` frames at 30 Hz, phase offset `phase` (radians), forward speed
// `speed` m/s and turn rate `turn` rad/s. Root height bobs, legs swing in counter-phase with a
// stride that grows with speed, and the body leans into turns, so clips with different root
// motion also differ in pose (as real ones do).
inline Clip latent_test_clip(const Skeleton& s, const std::string& name, int frames, float phase,
                             float speed = 1.2f, float turn = 0.0f) {
  const int j = s.joint_count();
  std::vector<Transform> f(static_cast<size_t>(frames * j));
  const float rate = 30.0f;
  float yaw = 0.0f;
  glm::vec2 pos(0.0f);
  for (int t = 0; t < frames; ++t) {
    const float a = phase + 6.2831853f * t / 32.0f;
    for (int k = 0; k < j; ++k) f[size_t(t * j + k)] = s.rest_pose()[size_t(k)];
    Transform& root = f[size_t(t * j)];
    root.translation = {pos.x, 1.0f + 0.03f * std::cos(2.0f * a), pos.y};
    const float stride = 0.5f * speed / 1.2f;
    root.rotation = quat_from_yaw(yaw) *
                    glm::angleAxis(0.05f * std::sin(a) - 0.4f * turn, glm::vec3(0, 0, 1));
    f[size_t(t * j + 1)].rotation =
        glm::angleAxis(0.1f * std::sin(a + 0.5f) + 0.6f * turn, glm::vec3(0, 1, 0));
    f[size_t(t * j + 2)].rotation = glm::angleAxis(stride * std::sin(a), glm::vec3(1, 0, 0));
    f[size_t(t * j + 3)].rotation =
        glm::angleAxis(0.4f * std::max(0.0f, std::sin(a + 1.0f)), glm::vec3(1, 0, 0));
    f[size_t(t * j + 4)].rotation = glm::angleAxis(-stride * std::sin(a), glm::vec3(1, 0, 0));
    f[size_t(t * j + 5)].rotation =
        glm::angleAxis(0.4f * std::max(0.0f, -std::sin(a + 1.0f)), glm::vec3(1, 0, 0));
    // Advance along the heading.
    pos += glm::vec2(std::sin(yaw), std::cos(yaw)) * (speed / rate);
    yaw += turn / rate;
  }
  return std::move(Clip::create(name, rate, j, std::move(f)).value());
}

}  // namespace anima::test
