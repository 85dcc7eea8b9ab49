#include "anima/bake/canvas.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace anima::bake::preview {
namespace {

// 5x7 glyphs, one byte per row, bit 4 = leftmost column.
struct Glyph {
  char c;
  uint8_t rows[7];
};
// clang-format off
constexpr Glyph kFont[] = {
  {'A', {0x0E,0x11,0x11,0x1F,0x11,0x11,0x11}}, {'B', {0x1E,0x11,0x11,0x1E,0x11,0x11,0x1E}},
  {'C', {0x0E,0x11,0x10,0x10,0x10,0x11,0x0E}}, {'D', {0x1C,0x12,0x11,0x11,0x11,0x12,0x1C}},
  {'E', {0x1F,0x10,0x10,0x1E,0x10,0x10,0x1F}}, {'F', {0x1F,0x10,0x10,0x1E,0x10,0x10,0x10}},
  {'G', {0x0E,0x11,0x10,0x17,0x11,0x11,0x0F}}, {'H', {0x11,0x11,0x11,0x1F,0x11,0x11,0x11}},
  {'I', {0x0E,0x04,0x04,0x04,0x04,0x04,0x0E}}, {'J', {0x07,0x02,0x02,0x02,0x02,0x12,0x0C}},
  {'K', {0x11,0x12,0x14,0x18,0x14,0x12,0x11}}, {'L', {0x10,0x10,0x10,0x10,0x10,0x10,0x1F}},
  {'M', {0x11,0x1B,0x15,0x15,0x11,0x11,0x11}}, {'N', {0x11,0x11,0x19,0x15,0x13,0x11,0x11}},
  {'O', {0x0E,0x11,0x11,0x11,0x11,0x11,0x0E}}, {'P', {0x1E,0x11,0x11,0x1E,0x10,0x10,0x10}},
  {'Q', {0x0E,0x11,0x11,0x11,0x15,0x12,0x0D}}, {'R', {0x1E,0x11,0x11,0x1E,0x14,0x12,0x11}},
  {'S', {0x0F,0x10,0x10,0x0E,0x01,0x01,0x1E}}, {'T', {0x1F,0x04,0x04,0x04,0x04,0x04,0x04}},
  {'U', {0x11,0x11,0x11,0x11,0x11,0x11,0x0E}}, {'V', {0x11,0x11,0x11,0x11,0x11,0x0A,0x04}},
  {'W', {0x11,0x11,0x11,0x15,0x15,0x15,0x0A}}, {'X', {0x11,0x11,0x0A,0x04,0x0A,0x11,0x11}},
  {'Y', {0x11,0x11,0x11,0x0A,0x04,0x04,0x04}}, {'Z', {0x1F,0x01,0x02,0x04,0x08,0x10,0x1F}},
  {'0', {0x0E,0x11,0x13,0x15,0x19,0x11,0x0E}}, {'1', {0x04,0x0C,0x04,0x04,0x04,0x04,0x0E}},
  {'2', {0x0E,0x11,0x01,0x02,0x04,0x08,0x1F}}, {'3', {0x1F,0x02,0x04,0x02,0x01,0x11,0x0E}},
  {'4', {0x02,0x06,0x0A,0x12,0x1F,0x02,0x02}}, {'5', {0x1F,0x10,0x1E,0x01,0x01,0x11,0x0E}},
  {'6', {0x06,0x08,0x10,0x1E,0x11,0x11,0x0E}}, {'7', {0x1F,0x01,0x02,0x04,0x08,0x08,0x08}},
  {'8', {0x0E,0x11,0x11,0x0E,0x11,0x11,0x0E}}, {'9', {0x0E,0x11,0x11,0x0F,0x01,0x02,0x0C}},
  {'_', {0x00,0x00,0x00,0x00,0x00,0x00,0x1F}}, {'-', {0x00,0x00,0x00,0x1F,0x00,0x00,0x00}},
  {'.', {0x00,0x00,0x00,0x00,0x00,0x0C,0x0C}}, {':', {0x00,0x0C,0x0C,0x00,0x0C,0x0C,0x00}},
  {'/', {0x00,0x01,0x02,0x04,0x08,0x10,0x00}}, {'(', {0x02,0x04,0x08,0x08,0x08,0x04,0x02}},
  {')', {0x08,0x04,0x02,0x02,0x02,0x04,0x08}}, {'=', {0x00,0x00,0x1F,0x00,0x1F,0x00,0x00}},
  {'+', {0x00,0x04,0x04,0x1F,0x04,0x04,0x00}}, {',', {0x00,0x00,0x00,0x00,0x0C,0x04,0x08}},
  {'%', {0x18,0x19,0x02,0x04,0x08,0x13,0x03}}, {'\'', {0x04,0x04,0x08,0x00,0x00,0x00,0x00}},
};
// clang-format on

const Glyph* find_glyph(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const Glyph& g : kFont) {
    if (g.c == c) return &g;
  }
  return nullptr;
}

uint8_t to_byte(float v) {
  return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

bool inside(const Rect& r, int x, int y) {
  return x >= r.x && y >= r.y && x < r.x + r.w && y < r.y + r.h;
}

}  // namespace

Canvas::Canvas(int width, int height, const Rgb& background)
    : w_(width), h_(height), rgb_(static_cast<size_t>(width) * height * 3),
      depth_(static_cast<size_t>(width) * height, std::numeric_limits<float>::infinity()) {
  fill({0, 0, width, height}, background);
}

void Canvas::put(int x, int y, const Rgb& c) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  uint8_t* p = &rgb_[(static_cast<size_t>(y) * w_ + x) * 3];
  p[0] = to_byte(c.x);
  p[1] = to_byte(c.y);
  p[2] = to_byte(c.z);
}

void Canvas::fill(const Rect& r, const Rgb& c) {
  for (int y = std::max(r.y, 0); y < std::min(r.y + r.h, h_); ++y) {
    for (int x = std::max(r.x, 0); x < std::min(r.x + r.w, w_); ++x) put(x, y, c);
  }
}

void Canvas::clear_depth(const Rect& r) {
  for (int y = std::max(r.y, 0); y < std::min(r.y + r.h, h_); ++y) {
    for (int x = std::max(r.x, 0); x < std::min(r.x + r.w, w_); ++x) {
      depth_[static_cast<size_t>(y) * w_ + x] = std::numeric_limits<float>::infinity();
    }
  }
}

void Canvas::triangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
                      const Rgb& color, const Rect& clip) {
  const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (!std::isfinite(area) || std::fabs(area) < 1e-8f) return;
  const int x0 = std::max({clip.x, 0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x})))});
  const int x1 = std::min({clip.x + clip.w - 1, w_ - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x})))});
  const int y0 = std::max({clip.y, 0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y})))});
  const int y1 = std::min({clip.y + clip.h - 1, h_ - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y})))});
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const float px = x + 0.5f, py = y + 0.5f;
      // Barycentric weights; the sign of `area` makes either winding fill.
      const float w0 = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
      const float w1 = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
      const float w2 = 1.0f - w0 - w1;
      if (w0 < 0.0f || w1 < 0.0f || w2 < 0.0f) continue;
      const float z = w0 * a.z + w1 * b.z + w2 * c.z;
      float& d = depth_[static_cast<size_t>(y) * w_ + x];
      if (z >= d) continue;
      d = z;
      put(x, y, color);
    }
  }
}

void Canvas::dot(glm::vec2 p, float radius, const Rgb& color, const Rect& clip) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;
  const int r = static_cast<int>(std::ceil(radius));
  const int cx = static_cast<int>(std::floor(p.x)), cy = static_cast<int>(std::floor(p.y));
  for (int y = cy - r; y <= cy + r; ++y) {
    for (int x = cx - r; x <= cx + r; ++x) {
      const float dx = x + 0.5f - p.x, dy = y + 0.5f - p.y;
      if (dx * dx + dy * dy <= radius * radius && inside(clip, x, y)) put(x, y, color);
    }
  }
}

void Canvas::line(glm::vec2 a, glm::vec2 b, const Rgb& color, float width, const Rect& clip) {
  if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y)) {
    return;
  }
  const float len = glm::length(b - a);
  // Bound the work for lines that run far outside the image.
  const int steps = std::min(static_cast<int>(std::ceil(len * 2.0f)) + 1, 8192);
  const float radius = std::max(0.5f * width, 0.5f);
  for (int i = 0; i <= steps; ++i) {
    const glm::vec2 p = glm::mix(a, b, static_cast<float>(i) / static_cast<float>(steps));
    if (radius <= 0.75f) {
      const int x = static_cast<int>(std::floor(p.x)), y = static_cast<int>(std::floor(p.y));
      if (inside(clip, x, y)) put(x, y, color);
    } else {
      dot(p, radius, color, clip);
    }
  }
}

void Canvas::text(int x, int y, std::string_view s, const Rgb& color, int scale,
                  const Rect& clip) {
  for (char ch : s) {
    if (const Glyph* g = find_glyph(ch)) {
      for (int row = 0; row < 7; ++row) {
        for (int col = 0; col < 5; ++col) {
          if (!(g->rows[row] & (0x10 >> col))) continue;
          for (int sy = 0; sy < scale; ++sy) {
            for (int sx = 0; sx < scale; ++sx) {
              const int px = x + col * scale + sx, py = y + row * scale + sy;
              if (inside(clip, px, py)) put(px, py, color);
            }
          }
        }
      }
    }
    x += 6 * scale;
  }
}

}  // namespace anima::bake::preview
