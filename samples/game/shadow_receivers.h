// Where shadows can fall on the ground: rectangles (x0, z0, x1, z1) on the plane y = 0, so that
// the renderer runs the ground's shadow lookup only there (a CPU rasterizer pays for it per pixel).
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <span>

namespace game {

// The shadow on y = 0 of a solid inside the x/z box [lo, hi] and below height `top`, cast by a
// sun in direction `to_sun` (unit, pointing up): the box swept from the ground to `top` along
// the light, as (x0, z0, x1, z1). The solid's part below the ground casts nothing.
glm::vec4 shadow_on_ground(glm::vec2 lo, glm::vec2 hi, float top, const glm::vec3& to_sun);

// Covers the union of up to kMaxInput rectangles with disjoint ones, so that no ground pixel is
// shaded twice. Fixed-size scratch, no allocation: one instance lives in the renderer.
class RectCover {
 public:
  static constexpr uint32_t kMaxInput = 128;
  // Writes the cover to `out` and returns how many rectangles it has; -1 when `rects` holds more
  // than kMaxInput or the cover does not fit in `out` (the caller then falls back to one
  // rectangle around everything). Empty rectangles (x0 >= x1 or z0 >= z1) are ignored.
  int cover(std::span<const glm::vec4> rects, std::span<glm::vec4> out);

 private:
  std::array<float, 2 * kMaxInput> xs_{}, zs_{};
  std::array<uint8_t, 4 * kMaxInput * kMaxInput> cells_{};
};

}  // namespace game
