#include "shadow_receivers.h"

#include <algorithm>

namespace game {

glm::vec4 shadow_on_ground(glm::vec2 lo, glm::vec2 hi, float top, const glm::vec3& to_sun) {
  // A point at height y lands y / to_sun.y along -to_sun.xz; the points between the ground and
  // `top` fill the segment from 0 to the top's offset.
  const glm::vec2 s = -glm::vec2(to_sun.x, to_sun.z) * (std::max(top, 0.0f) / to_sun.y);
  return {lo + glm::min(s, glm::vec2(0.0f)), hi + glm::max(s, glm::vec2(0.0f))};
}

int RectCover::cover(std::span<const glm::vec4> rects, std::span<glm::vec4> out) {
  if (rects.size() > kMaxInput) return -1;
  // The distinct edges cut the plane into a grid whose cells are wholly inside or outside
  // every rectangle.
  size_t nx = 0, nz = 0;
  for (const glm::vec4& r : rects) {
    if (!(r.x < r.z && r.y < r.w)) continue;
    xs_[nx++] = r.x, xs_[nx++] = r.z;
    zs_[nz++] = r.y, zs_[nz++] = r.w;
  }
  if (nx == 0) return 0;
  std::sort(xs_.begin(), xs_.begin() + nx);
  std::sort(zs_.begin(), zs_.begin() + nz);
  nx = size_t(std::unique(xs_.begin(), xs_.begin() + nx) - xs_.begin()) - 1;  // cells per row
  nz = size_t(std::unique(zs_.begin(), zs_.begin() + nz) - zs_.begin()) - 1;
  std::fill(cells_.begin(), cells_.begin() + nx * nz, uint8_t(0));
  auto index = [](const std::array<float, 2 * kMaxInput>& e, size_t n, float v) {
    return size_t(std::lower_bound(e.begin(), e.begin() + n + 1, v) - e.begin());
  };
  for (const glm::vec4& r : rects) {
    if (!(r.x < r.z && r.y < r.w)) continue;
    const size_t i0 = index(xs_, nx, r.x), i1 = index(xs_, nx, r.z);
    const size_t j0 = index(zs_, nz, r.y), j1 = index(zs_, nz, r.w);
    for (size_t j = j0; j < j1; ++j) std::fill_n(cells_.begin() + j * nx + i0, i1 - i0, 1);
  }
  // Greedy: each row's runs of covered cells, grown down over the rows that cover the whole run;
  // the cells taken are cleared, so the rectangles are disjoint.
  int count = 0;
  for (size_t j = 0; j < nz; ++j) {
    uint8_t* row = cells_.data() + j * nx;
    for (size_t i = 0; i < nx;) {
      if (!row[i]) {
        ++i;
        continue;
      }
      size_t b = i;
      while (b < nx && row[b]) ++b;
      size_t k = j + 1;
      while (k < nz && std::all_of(cells_.begin() + k * nx + i, cells_.begin() + k * nx + b,
                                   [](uint8_t c) { return c != 0; })) {
        ++k;
      }
      for (size_t jj = j; jj < k; ++jj) std::fill_n(cells_.begin() + jj * nx + i, b - i, 0);
      if (size_t(count) == out.size()) return -1;
      out[size_t(count++)] = glm::vec4(xs_[i], zs_[j], xs_[b], zs_[k]);
      i = b;
    }
  }
  return count;
}

}  // namespace game
