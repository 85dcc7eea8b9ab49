// PNG decoding (stb_image, pkg-config stb) and pixel statistics for the image-content tests:
// preview sheets, latent plots. Colours are 8-bit RGB; rectangles are clipped to the image.
#pragma once

#include <doctest/doctest.h>
#include <stb/stb_image.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace anima::test {

struct Rgb8 {
  int r = 0, g = 0, b = 0;
  bool operator==(const Rgb8&) const = default;
};

struct PngImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, top row first
  Rgb8 at(int x, int y) const {
    const size_t i = (static_cast<size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// Decodes a PNG file to RGB; REQUIREs that it decodes.
inline PngImage load_png_file(const std::filesystem::path& path) {
  PngImage img;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &img.width, &img.height, &channels, 3);
  REQUIRE_MESSAGE(data != nullptr, path.string() << " does not decode as an image: "
                                                 << (stbi_failure_reason() ? stbi_failure_reason() : "?"));
  img.rgb.assign(data, data + static_cast<size_t>(img.width) * img.height * 3);
  stbi_image_free(data);
  return img;
}

struct PixelRect {
  int x = 0, y = 0, w = 0, h = 0;
};

template <class F>
void for_each_pixel(const PngImage& img, PixelRect r, F&& f) {
  const int x0 = std::max(r.x, 0), y0 = std::max(r.y, 0);
  const int x1 = std::min(r.x + r.w, img.width), y1 = std::min(r.y + r.h, img.height);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) f(x, y, img.at(x, y));
  }
}

inline bool near_colour(Rgb8 a, Rgb8 b, int tolerance) {
  return std::abs(a.r - b.r) <= tolerance && std::abs(a.g - b.g) <= tolerance &&
         std::abs(a.b - b.b) <= tolerance;
}

inline size_t distinct_colours(const PngImage& img, PixelRect r) {
  std::set<uint32_t> seen;
  for_each_pixel(img, r, [&](int, int, Rgb8 c) { seen.insert(uint32_t(c.r) << 16 | uint32_t(c.g) << 8 | uint32_t(c.b)); });
  return seen.size();
}

// Pixels in r within `tolerance` (per channel) of c.
inline int count_colour(const PngImage& img, PixelRect r, Rgb8 c, int tolerance) {
  int n = 0;
  for_each_pixel(img, r, [&](int, int, Rgb8 p) { n += near_colour(p, c, tolerance); });
  return n;
}

// Fraction of the pixels in r farther than `tolerance` from the background colour.
inline double non_background_fraction(const PngImage& img, PixelRect r, Rgb8 background,
                                      int tolerance) {
  int n = 0, hit = 0;
  for_each_pixel(img, r, [&](int, int, Rgb8 p) {
    ++n;
    hit += !near_colour(p, background, tolerance);
  });
  return n ? double(hit) / n : 0.0;
}

// Mean position of the pixels in r within `tolerance` of c; count 0 when none.
struct Centroid {
  double x = 0.0, y = 0.0;
  int count = 0;
};
inline Centroid colour_centroid(const PngImage& img, PixelRect r, Rgb8 c, int tolerance) {
  Centroid m;
  for_each_pixel(img, r, [&](int x, int y, Rgb8 p) {
    if (near_colour(p, c, tolerance)) m.x += x, m.y += y, ++m.count;
  });
  if (m.count) m.x /= m.count, m.y /= m.count;
  return m;
}

// 8-bit colour of a 0..1 float colour as the bake's canvas stores it (rounded).
inline Rgb8 to_rgb8(float r, float g, float b) {
  auto q = [](float v) { return int(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); };
  return {q(r), q(g), q(b)};
}

}  // namespace anima::test
