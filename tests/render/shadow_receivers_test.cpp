// The ground's shadow receivers (samples/game/shadow_receivers.h): where the renderer runs the
// shadow lookup. A wrong cover shows as shadows cut off at a rectangle's edge (too small) or as
// ground pixels shaded twice (overlap), so both are checked exactly on grids of sample points.
#include "shadow_receivers.h"

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace {

bool inside(const glm::vec4& r, glm::vec2 p) {
  return p.x >= r.x && p.x < r.z && p.y >= r.y && p.y < r.w;
}

// Every sample point inside the union lies in exactly one rectangle of the cover, every point
// outside in none.
void check_cover(const std::vector<glm::vec4>& in, std::span<const glm::vec4> out) {
  for (float x = -6.05f; x < 6.0f; x += 0.1f) {
    for (float z = -6.05f; z < 6.0f; z += 0.1f) {
      const glm::vec2 p(x, z);
      bool covered = false;
      for (const glm::vec4& r : in) covered = covered || inside(r, p);
      int hits = 0;
      for (const glm::vec4& r : out) hits += inside(r, p) ? 1 : 0;
      INFO("point (" << x << ", " << z << ")");
      REQUIRE(hits == (covered ? 1 : 0));
    }
  }
}

}  // namespace

TEST_CASE("shadow receivers: overlapping rectangles get a disjoint cover of their union") {
  game::RectCover cover;
  std::array<glm::vec4, 64> out;
  const std::vector<glm::vec4> in = {
      {-2, -2, 1, 1}, {0, 0, 3, 2}, {-1, -1, 0.5f, 0.5f}, {2.5f, -4, 4, 5}, {-5, 3, -4, 4}};
  const int n = cover.cover(in, out);
  REQUIRE(n > 0);
  check_cover(in, std::span(out.data(), size_t(n)));
  // The three overlapping ones need no more pieces than their grid has rows and runs.
  CHECK(n <= 9);
}

TEST_CASE("shadow receivers: empty input, empty rectangles and too many rectangles") {
  game::RectCover cover;
  std::array<glm::vec4, 8> out;
  CHECK(cover.cover({}, out) == 0);
  const std::vector<glm::vec4> degenerate = {{1, 1, 1, 2}, {3, 3, 2, 4}};
  CHECK(cover.cover(degenerate, out) == 0);
  // A checkerboard of 16 separate cells needs 16 rectangles: more than `out` holds.
  std::vector<glm::vec4> cells;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) cells.push_back({2 * i, 2 * j, 2 * i + 1, 2 * j + 1});
  CHECK(cover.cover(cells, out) == -1);
  std::array<glm::vec4, 16> enough;
  const int n = cover.cover(cells, enough);
  CHECK(n == 16);
  std::vector<glm::vec4> many(game::RectCover::kMaxInput + 1, glm::vec4(0, 0, 1, 1));
  std::array<glm::vec4, 256> big;
  CHECK(cover.cover(many, big) == -1);
  many.pop_back();
  CHECK(cover.cover(many, big) == 1);  // the same square 128 times is one square
}

TEST_CASE("shadow receivers: a caster's shadow is swept away from the sun") {
  // Sun straight overhead: the shadow is the box itself.
  glm::vec4 s = game::shadow_on_ground({-0.5f, -0.5f}, {0.5f, 0.5f}, 2.0f, {0.0f, 1.0f, 0.0f});
  CHECK(s.x == doctest::Approx(-0.5f));
  CHECK(s.z == doctest::Approx(0.5f));
  CHECK(s.y == doctest::Approx(-0.5f));
  CHECK(s.w == doctest::Approx(0.5f));
  // Sun at 45 degrees towards +x: a 2 m tall box's shadow reaches 2 m further along -x.
  const glm::vec3 sun = glm::normalize(glm::vec3(1.0f, 1.0f, 0.0f));
  s = game::shadow_on_ground({-0.5f, -0.5f}, {0.5f, 0.5f}, 2.0f, sun);
  CHECK(s.x == doctest::Approx(-2.5f));
  CHECK(s.z == doctest::Approx(0.5f));
  CHECK(s.y == doctest::Approx(-0.5f));
  CHECK(s.w == doctest::Approx(0.5f));
  // Below the ground nothing is cast: a buried box keeps its own footprint.
  s = game::shadow_on_ground({-0.5f, -0.5f}, {0.5f, 0.5f}, -1.0f, sun);
  CHECK(s.x == doctest::Approx(-0.5f));
}
