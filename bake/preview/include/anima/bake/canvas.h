// Canvas: the preview's software rasterizer. RGB colour plus a depth buffer; depth-tested flat
// triangles, anti-aliasing-free thick lines and dots, and a 5x7 bitmap font. Every primitive is
// clipped to a rectangle (the panel it belongs to), so nothing writes outside the image.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "anima/core/transform.h"

namespace anima::bake::preview {

using Rgb = glm::vec3;  // 0..1

struct Rect {
  int x = 0, y = 0, w = 0, h = 0;
};

class Canvas {
 public:
  Canvas(int width, int height, const Rgb& background);

  int width() const { return w_; }
  int height() const { return h_; }
  const std::vector<uint8_t>& rgb() const { return rgb_; }

  void fill(const Rect& r, const Rgb& c);
  void clear_depth(const Rect& r);
  // Screen-space triangle: x, y in pixels, z depth (smaller is nearer); depth-tested.
  void triangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const Rgb& color,
                const Rect& clip);
  // Lines and dots ignore depth and draw on top.
  void line(glm::vec2 a, glm::vec2 b, const Rgb& color, float width, const Rect& clip);
  void dot(glm::vec2 p, float radius, const Rgb& color, const Rect& clip);
  // Upper-case 5x7 glyphs (lower case is drawn upper case), `scale` pixels per font pixel.
  void text(int x, int y, std::string_view s, const Rgb& color, int scale, const Rect& clip);
  static int text_width(std::string_view s, int scale) { return static_cast<int>(s.size()) * 6 * scale; }

 private:
  void put(int x, int y, const Rgb& c);
  int w_, h_;
  std::vector<uint8_t> rgb_;
  std::vector<float> depth_;
};

}  // namespace anima::bake::preview
