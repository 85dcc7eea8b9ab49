// bake/preview on its own: the canvas's primitives (fill, depth-tested triangles, dots, lines,
// text, clipping), PNG encoding decoded back with stb_image, and the clip and library sheets
// checked for content: panel layout, limb colours by side, ground line, root path, labels.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "../../png_test_util.h"
#include "../../test_util.h"
#include "../latent/latent_fixtures.h"
#include "anima/bake/canvas.h"
#include "anima/bake/preview.h"

using namespace anima;
using bake::preview::Canvas;
using bake::preview::Rect;
using bake::preview::Rgb;
using test::PixelRect;
using test::PngImage;
using test::Rgb8;

namespace {

PngImage as_png(int w, int h, const std::vector<uint8_t>& rgb) {
  PngImage p;
  p.width = w;
  p.height = h;
  p.rgb = rgb;
  return p;
}
PngImage as_png(const Canvas& c) { return as_png(c.width(), c.height(), c.rgb()); }
PngImage as_png(const bake::Image& i) { return as_png(i.width, i.height, i.rgb); }

const Rgb8 kRed{255, 0, 0}, kGreen{0, 255, 0}, kBlue{0, 0, 255}, kBlack{0, 0, 0};
// The sheet's palette (bake/preview/src/sheet.cpp), as 8-bit colours.
const Rgb8 kBackground = test::to_rgb8(0.11f, 0.12f, 0.15f);
const Rgb8 kPanel = test::to_rgb8(0.16f, 0.17f, 0.21f);
const Rgb8 kGround = test::to_rgb8(0.55f, 0.55f, 0.50f);
const Rgb8 kLeft = test::to_rgb8(0.35f, 0.60f, 1.00f);
const Rgb8 kRight = test::to_rgb8(1.00f, 0.52f, 0.22f);
const Rgb8 kRootPath = test::to_rgb8(0.95f, 0.85f, 0.30f);
const Rgb8 kText = test::to_rgb8(0.85f, 0.86f, 0.88f);

}  // namespace

TEST_CASE("canvas: fills and primitives stay inside their clip rectangle") {
  Canvas c(64, 48, Rgb(0.0f));
  const PixelRect whole{0, 0, 64, 48};
  c.fill({10, 5, 20, 10}, Rgb(1, 0, 0));
  CHECK(test::count_colour(as_png(c), whole, kRed, 0) == 200);
  c.fill({50, 40, 100, 100}, Rgb(0, 1, 0));  // runs off the image: clipped
  CHECK(test::count_colour(as_png(c), whole, kGreen, 0) == 14 * 8);
  // A dot, a thick line and text clipped to a rectangle leave everything outside it alone.
  const Rect clip{20, 20, 10, 10};
  const std::vector<uint8_t> before = c.rgb();
  c.dot({25.0f, 25.0f}, 8.0f, Rgb(0, 0, 1), clip);
  c.line({0.0f, 0.0f}, {63.0f, 47.0f}, Rgb(0, 0, 1), 5.0f, clip);
  c.text(0, 22, "WWWWWWWWWW", Rgb(0, 0, 1), 2, clip);
  const PngImage after = as_png(c);
  int changed_outside = 0, blue_inside = 0;
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      const size_t i = (size_t(y) * 64 + x) * 3;
      const bool inside = x >= 20 && x < 30 && y >= 20 && y < 30;
      const bool changed = after.rgb[i] != before[i] || after.rgb[i + 1] != before[i + 1] ||
                           after.rgb[i + 2] != before[i + 2];
      if (!inside) changed_outside += changed;
      if (inside) blue_inside += after.at(x, y) == kBlue;
    }
  }
  CHECK(changed_outside == 0);
  CHECK(blue_inside == 100);  // the radius-8 dot covers the whole 10 x 10 clip
}

TEST_CASE("canvas: dots and lines cover the area they should") {
  Canvas c(80, 80, Rgb(0.0f));
  const PixelRect whole{0, 0, 80, 80};
  c.dot({20.0f, 20.0f}, 5.0f, Rgb(1, 0, 0), {0, 0, 80, 80});
  const int dot = test::count_colour(as_png(c), whole, kRed, 0);
  CHECK(std::abs(dot - 78.5) < 10.0);  // π r²
  const test::Centroid cd = test::colour_centroid(as_png(c), whole, kRed, 0);
  CHECK(std::abs(cd.x + 0.5 - 20.0) < 0.5);
  CHECK(std::abs(cd.y + 0.5 - 20.0) < 0.5);
  // A horizontal 3-pixel line 40 pixels long: about 40 x 3 pixels plus round caps.
  c.line({30.0f, 60.5f}, {70.0f, 60.5f}, Rgb(0, 1, 0), 3.0f, {0, 0, 80, 80});
  const int line = test::count_colour(as_png(c), whole, kGreen, 0);
  CHECK(line >= 40 * 3);
  CHECK(line <= 41 * 3 + 10);
  int rows = 0;
  for (int y = 0; y < 80; ++y) rows += test::count_colour(as_png(c), {0, y, 80, 1}, kGreen, 0) > 0;
  CHECK(rows == 3);
  // Non-finite end points draw nothing.
  const std::vector<uint8_t> before = c.rgb();
  c.line({NAN, 1.0f}, {5.0f, 5.0f}, Rgb(1), 2.0f, {0, 0, 80, 80});
  c.dot({INFINITY, 3.0f}, 2.0f, Rgb(1), {0, 0, 80, 80});
  CHECK(c.rgb() == before);
}

TEST_CASE("canvas: triangles are depth tested and fill their area in either winding") {
  Canvas c(100, 100, Rgb(0.0f));
  const Rect all{0, 0, 100, 100};
  const PixelRect whole{0, 0, 100, 100};
  // Right triangle with legs of 60 pixels: 1800 pixels, counter-clockwise, depth 1.
  c.triangle({10, 10, 1.0f}, {70, 10, 1.0f}, {10, 70, 1.0f}, Rgb(1, 0, 0), all);
  const int red = test::count_colour(as_png(c), whole, kRed, 0);
  CHECK(std::abs(red - 1800) < 70);
  // A farther green square (two triangles, clockwise) over the same place: hidden where red is.
  c.triangle({5, 5, 2.0f}, {5, 95, 2.0f}, {95, 95, 2.0f}, Rgb(0, 1, 0), all);
  c.triangle({5, 5, 2.0f}, {95, 95, 2.0f}, {95, 5, 2.0f}, Rgb(0, 1, 0), all);
  CHECK(test::count_colour(as_png(c), whole, kRed, 0) == red);
  CHECK(std::abs(test::count_colour(as_png(c), whole, kGreen, 0) - (8100 - red)) < 100);
  // A nearer blue one covers both.
  c.triangle({0, 0, 0.5f}, {0, 100, 0.5f}, {100, 0, 0.5f}, Rgb(0, 0, 1), all);
  CHECK(test::count_colour(as_png(c), whole, kRed, 0) == 0);
  CHECK(as_png(c).at(20, 20) == kBlue);
  CHECK(as_png(c).at(90, 90) == kGreen);
  // clear_depth lets a far triangle draw again inside the cleared rectangle only.
  c.clear_depth({0, 0, 50, 100});
  c.triangle({0, 0, 3.0f}, {0, 100, 3.0f}, {100, 0, 3.0f}, Rgb(1, 0, 0), all);
  CHECK(as_png(c).at(20, 20) == kRed);
  CHECK(as_png(c).at(60, 20) == kBlue);
  // Degenerate triangles draw nothing.
  const std::vector<uint8_t> before = c.rgb();
  c.triangle({10, 10, 0.0f}, {20, 20, 0.0f}, {30, 30, 0.0f}, Rgb(1), all);
  CHECK(c.rgb() == before);
}

TEST_CASE("canvas: text draws 5x7 glyphs at its scale, lower case as upper case") {
  Canvas a(200, 40, Rgb(0.0f)), b(200, 40, Rgb(0.0f));
  a.text(2, 2, "ANIMA 42", Rgb(1), 2, {0, 0, 200, 40});
  b.text(2, 2, "anima 42", Rgb(1), 2, {0, 0, 200, 40});
  CHECK(a.rgb() == b.rgb());
  const PngImage img = as_png(a);
  const Rgb8 white{255, 255, 255};
  const int lit = test::count_colour(img, {0, 0, 200, 40}, white, 0);
  CHECK(lit > 7 * 20 * 4 / 4);  // 7 glyphs of a dozen or more font pixels, 4 pixels each
  CHECK(lit % 4 == 0);          // scale 2: every font pixel is a 2 x 2 block
  // Everything lies within text_width x 14 pixels of the origin.
  CHECK(test::count_colour(img, {2, 2, Canvas::text_width("ANIMA 42", 2), 14}, white, 0) == lit);
  CHECK(Canvas::text_width("ANIMA 42", 2) == 8 * 12);
  // Different letters, different pixels.
  Canvas c(200, 40, Rgb(0.0f));
  c.text(2, 2, "ANIMB 42", Rgb(1), 2, {0, 0, 200, 40});
  CHECK(c.rgb() != a.rgb());
}

TEST_CASE("encode_png and write_png: the file decodes to the exact image") {
  Canvas c(37, 23, Rgb(0.2f, 0.4f, 0.6f));
  c.triangle({0, 0, 0}, {36, 5, 0}, {10, 22, 0}, Rgb(0.9f, 0.1f, 0.3f), {0, 0, 37, 23});
  c.text(1, 1, "PNG", Rgb(1, 1, 0), 1, {0, 0, 37, 23});
  const bake::Image image{c.width(), c.height(), c.rgb()};
  const auto dir = test::scratch_dir("preview_png");
  const auto path = dir / "c.png";
  REQUIRE(bake::write_png(path.string(), image).ok());
  const PngImage back = test::load_png_file(path);
  CHECK(back.width == 37);
  CHECK(back.height == 23);
  CHECK(back.rgb == image.rgb);
  auto bytes = bake::encode_png(image);
  REQUIRE(bytes.ok());
  CHECK(bytes->size() == std::filesystem::file_size(path));
  // Nothing but the PNG is left in the folder (the write is atomic).
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  CHECK(files == 1);
  CHECK_FALSE(bake::write_png((dir / "no-such-dir" / "x.png").string(), bake::Image{}).ok());
}

TEST_CASE("clip sheet: frame panels show left limbs blue and right limbs orange over the ground") {
  const Skeleton s = test::latent_test_skeleton();  // LeftLeg/LeftFoot at +X, Right* at -X
  // The fixture walks 2.5 m forward; its root track carries that motion.
  const Clip walk = clip_extract_root_motion(test::latent_test_clip(s, "walk", 64, 0.0f, 1.2f, 0.0f));
  REQUIRE(walk.has_root_motion());
  bake::PreviewOptions o;
  o.frames = 4;
  auto sheet = bake::render_clip_sheet(s, walk, nullptr, o);
  REQUIRE_MESSAGE(sheet.ok(), sheet.error().message);
  const PngImage img = as_png(*sheet);
  // Layout: a title line, a row of 4 frame panels (170 x 230), a side strip (240 high) and a top
  // strip (300 high), 8-pixel margins.
  REQUIRE(img.width == std::max(4 * 170, 680) + 16);
  REQUIRE(img.height == 26 + 230 + 240 + 300 + 32);
  CHECK(test::count_colour(img, {0, 0, img.width, 26}, kText, 0) > 50);  // the title
  int left = 0, right = 0;
  for (int i = 0; i < 4; ++i) {
    CAPTURE(i);
    const PixelRect panel{8 + i * 170, 34, 166, 230};
    CHECK(test::count_colour(img, panel, kPanel, 0) > 0.7 * 166 * 230);
    // Two left and two right leg bones, 2 px wide (in a side view one leg may hide the other).
    const int l = test::count_colour(img, panel, kLeft, 0), r = test::count_colour(img, panel, kRight, 0);
    CHECK(l + r > 120);
    left += l, right += r;
    CHECK(test::count_colour(img, panel, kGround, 0) > 100);  // the ground line across
    // The fixture's feet are 0.42 to 0.48 m above the ground (hips at 1 m +- 0.03, legs of
    // 0.1 + 0.45 m); a panel shows 2.05 m (-0.1 .. 1.95) in 230 pixels, so the lowest limb pixel
    // is 47 to 54 pixels above the ground line.
    int ground_y = -1, lowest_limb = -1;
    for (int y = panel.y; y < panel.y + panel.h; ++y) {
      if (test::count_colour(img, {panel.x, y, panel.w, 1}, kGround, 0) > panel.w / 2) ground_y = y;
      if (test::count_colour(img, {panel.x, y, panel.w, 1}, kLeft, 0) +
              test::count_colour(img, {panel.x, y, panel.w, 1}, kRight, 0) > 0) {
        lowest_limb = y;
      }
    }
    REQUIRE(ground_y > 0);
    REQUIRE(lowest_limb > 0);
    CHECK(ground_y - lowest_limb >= 44);
    CHECK(ground_y - lowest_limb <= 57);
  }
  CHECK(left > 4 * 60);
  CHECK(right > 4 * 60);
  // Panels show different frames: the legs swing.
  const auto panel_pixels = [&](int i) {
    std::vector<uint8_t> px;
    test::for_each_pixel(img, {8 + i * 170, 34, 166, 200}, [&](int, int, Rgb8 c) {
      px.push_back(uint8_t(c.r)), px.push_back(uint8_t(c.g)), px.push_back(uint8_t(c.b));
    });
    return px;
  };
  CHECK(panel_pixels(0) != panel_pixels(1));
  // Side strip: the ground and the skeleton ghosts (dimmed limb colours).
  const PixelRect side{8, 34 + 230 + 8, 680, 240};
  CHECK(test::count_colour(img, side, kGround, 0) > 300);
  CHECK(test::non_background_fraction(img, side, kPanel, 2) > 0.01);
  // Top strip: the root's path, for a clip that walks 2.5 m.
  const PixelRect top{8, 34 + 230 + 8 + 240 + 8, 680, 300};
  const int path = test::count_colour(img, top, kRootPath, 0);
  CHECK(path > 50);
  // Everything outside the panels is background or text.
  CHECK(test::count_colour(img, {0, img.height - 8, img.width, 8}, kBackground, 0) == img.width * 8);

  // A clip standing still draws no root path.
  const Clip still = clip_from_rest_pose(s, "still", 30, 30.0f);
  auto still_sheet = bake::render_clip_sheet(s, still, nullptr, o);
  REQUIRE(still_sheet.ok());
  CHECK(test::count_colour(as_png(*still_sheet), top, kRootPath, 0) < path / 4);
}

TEST_CASE("library sheet: one labelled row per clip, frames and a top view each") {
  const Skeleton s = test::latent_test_skeleton();
  const std::vector<Clip> clips = {clip_extract_root_motion(test::latent_test_clip(s, "walk", 40, 0.0f)),
                                   test::latent_test_clip(s, "turn", 40, 1.0f, 1.0f, 0.8f),
                                   clip_from_rest_pose(s, "rest", 10, 30.0f)};
  bake::PreviewOptions o;
  o.frames = 3;
  auto sheet = bake::render_library_sheet(s, clips, nullptr, o);
  REQUIRE_MESSAGE(sheet.ok(), sheet.error().message);
  const PngImage img = as_png(*sheet);
  const int row = 18 + 160 + 6;
  REQUIRE(img.width == 3 * 120 + 260 + 12);
  REQUIRE(img.height == 3 * row + 6);
  for (int i = 0; i < 3; ++i) {
    CAPTURE(i);
    const int y = 6 + i * row;
    CHECK(test::count_colour(img, {0, y, img.width, 18}, kText, 0) > 30);  // the row's label
    for (int k = 0; k < 3; ++k) {
      const PixelRect panel{6 + k * 120, y + 18, 117, 160};
      CHECK(test::count_colour(img, panel, kLeft, 0) + test::count_colour(img, panel, kRight, 0) > 40);
    }
    const PixelRect frames{6, y + 18, 3 * 120, 160};
    // Walking legs swing apart and show both colours; in the rest pose the right leg (drawn
    // last) hides the left one exactly in a side view.
    if (i < 2) CHECK(test::count_colour(img, frames, kLeft, 0) > 60);
    CHECK(test::count_colour(img, frames, kRight, 0) > 60);
    // The top view: the walk's root path; the rest pose stands still.
    const int path = test::count_colour(img, {6 + 3 * 120, y + 18, 260, 160}, kRootPath, 0);
    if (i == 0) CHECK(path > 30);
    if (i == 2) CHECK(path < 10);
  }
  // Rows differ: the labels name different clips.
  std::vector<uint8_t> a, b;
  test::for_each_pixel(img, {0, 6, img.width, 18}, [&](int, int, Rgb8 c) { a.push_back(uint8_t(c.r)); });
  test::for_each_pixel(img, {0, 6 + row, img.width, 18}, [&](int, int, Rgb8 c) { b.push_back(uint8_t(c.r)); });
  CHECK(a != b);
  // Bad input is refused with a message.
  CHECK_FALSE(bake::render_library_sheet(s, {}, nullptr, o).ok());
  o.frames = 0;
  CHECK_FALSE(bake::render_library_sheet(s, clips, nullptr, o).ok());
  CHECK_FALSE(bake::render_clip_sheet(s, clips[0], nullptr, o).ok());
}
