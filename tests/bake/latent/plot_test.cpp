// The latent plot (render_latent_plot, `anima-bake plot`) checked for content: panel layout, a
// variance background that is warm near the data and cool away from it, and each clip's points
// drawn where its latent points are, in a colour of its own. The command's PNG decodes to exactly
// the library's image.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <sys/wait.h>

#include "../../png_test_util.h"
#include "../../test_util.h"
#include "anima/bake/latent/embed.h"
#include "anima/bake/latent/plot.h"
#include "anima/bake/pack_writer.h"
#include "anima/latent/model.h"
#include "latent_fixtures.h"

using namespace anima;
using namespace anima::bake::latent;
namespace al = anima::latent;
namespace fs = std::filesystem;
using test::PixelRect;
using test::PngImage;
using test::Rgb8;

namespace {

// Three clips with different root motion, so they occupy different parts of the latent space.
const al::LatentModel& plot_model() {
  static const al::LatentModel m = [] {
    const Skeleton s = test::latent_test_skeleton();
    const std::vector<Clip> clips = {test::latent_test_clip(s, "walk", 40, 0.0f),
                                     test::latent_test_clip(s, "turn", 30, 2.0f, 1.0f, 0.9f),
                                     test::latent_test_clip(s, "fast", 30, 1.0f, 2.4f, -0.5f)};
    EmbedOptions o;
    o.objective.latent_dim = 3;
    o.train.max_iterations = 40;
    o.dataset.mirror = false;
    o.sparse_points = 0;
    auto e = embed(s, "plot", clips, o);
    REQUIRE_MESSAGE(e.ok(), e.error().message);
    return std::move(al::LatentModel::create(e->model).value());
  }();
  return m;
}

PngImage as_png(const bake::Image& im) {
  PngImage p;
  p.width = im.width;
  p.height = im.height;
  p.rgb = im.rgb;
  return p;
}

constexpr int kMargin = 16, kHeader = 30;  // plot.cpp's layout: panels in a row under a title

PixelRect panel_rect(int k, int size) { return {kMargin + k * (size + kMargin), kHeader, size, size}; }

// Pixel position of frame f in the panel of dimensions (a, b): the documented square view over
// the data's extent in those dimensions with 8% padding on each side.
struct View {
  double cu = 0, cv = 0, span = 1;
  PixelRect r;
  int a = 0, b = 1;
  std::pair<int, int> px(const al::LatentModel& m, int f) const {
    const auto p = m.latent_point(f);
    return {int(std::floor(r.x + (p[size_t(a)] - cu) / span * r.w + r.w * 0.5)),
            int(std::floor(r.y + r.h * 0.5 - (p[size_t(b)] - cv) / span * r.h))};
  }
};
View view_of(const al::LatentModel& m, int a, int b, PixelRect r) {
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (int f = 0; f < m.frame_count(); ++f) {
    const auto p = m.latent_point(f);
    const double v[2] = {p[size_t(a)], p[size_t(b)]};
    for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
  }
  View w;
  w.a = a, w.b = b, w.r = r;
  w.span = std::max(hi[0] - lo[0], hi[1] - lo[1]) * 1.16;
  w.cu = 0.5 * (lo[0] + hi[0]);
  w.cv = 0.5 * (lo[1] + hi[1]);
  return w;
}

uint32_t key(Rgb8 c) { return uint32_t(c.r) << 16 | uint32_t(c.g) << 8 | uint32_t(c.b); }
int warmth(Rgb8 c) { return c.r - c.b; }

int median(std::vector<int> v) {
  REQUIRE(!v.empty());
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Checks one rendered plot of plot_model() with panels of `size` pixels.
void check_plot(const PngImage& img, int size) {
  const al::LatentModel& m = plot_model();
  REQUIRE(img.width == kMargin + 2 * (size + kMargin));  // q = 3: panels (0, 1) and (1, 2)
  REQUIRE(img.height > kHeader + size + kMargin);
  const int dims[2][2] = {{0, 1}, {1, 2}};
  std::vector<Rgb8> clip_colour[2];
  for (int k = 0; k < 2; ++k) {
    CAPTURE(k);
    const PixelRect r = panel_rect(k, size);
    const View v = view_of(m, dims[k][0], dims[k][1], r);
    // The background is a variance map, not a flat fill.
    CHECK(test::distinct_colours(img, r) > 40);
    // Each clip's points: the colour at their centres is one colour per clip (dots of later
    // frames may cover a few), and the pixels of that colour sit where the points are.
    for (size_t c = 0; c < m.desc().clips.size(); ++c) {
      CAPTURE(c);
      const auto& clip = m.desc().clips[c];
      std::map<uint32_t, int> votes;
      std::map<uint32_t, Rgb8> colour_of;
      double mx = 0.0, my = 0.0;
      for (int f = clip.start; f < clip.start + clip.count; ++f) {
        const auto [x, y] = v.px(m, f);
        const Rgb8 col = img.at(x, y);
        ++votes[key(col)];
        colour_of[key(col)] = col;
        mx += x, my += y;
      }
      mx /= clip.count, my /= clip.count;
      const auto best = std::max_element(votes.begin(), votes.end(),
                                         [](auto& a, auto& b) { return a.second < b.second; });
      CHECK(best->second >= clip.count / 2);
      const Rgb8 col = colour_of[best->first];
      clip_colour[k].push_back(col);
      const test::Centroid cen = test::colour_centroid(img, r, col, 0);
      CHECK(cen.count >= 3 * clip.count);  // dots of radius 2, not single stray pixels
      CHECK(std::hypot(cen.x - mx, cen.y - my) < 0.05 * size);
    }
    // Low variance (warm) around the data, high variance (cool) towards the panel's edges.
    std::vector<int> ring, edge;
    for (int f = 0; f < m.frame_count(); ++f) {
      const auto [x, y] = v.px(m, f);
      for (const auto [dx, dy] : {std::pair{7, 0}, std::pair{-7, 0}, std::pair{0, 7}, std::pair{0, -7}}) {
        if (x + dx > r.x && x + dx < r.x + r.w && y + dy > r.y && y + dy < r.y + r.h) {
          ring.push_back(warmth(img.at(x + dx, y + dy)));
        }
      }
    }
    for (int t = 30; t < size - 2; t += 3) {  // right and bottom borders, away from the label
      edge.push_back(warmth(img.at(r.x + r.w - 2, r.y + t)));
      edge.push_back(warmth(img.at(r.x + t, r.y + r.h - 2)));
    }
    MESSAGE("panel " << k << ": median R-B near the data " << median(ring) << ", at the edges "
                     << median(edge));
    CHECK(median(ring) > median(edge) + 60);
  }
  // Different clips, different colours (in both panels, the same one per clip).
  for (size_t a = 0; a < clip_colour[0].size(); ++a) {
    CHECK(clip_colour[0][a] == clip_colour[1][a]);
    for (size_t b = a + 1; b < clip_colour[0].size(); ++b) {
      const Rgb8 p = clip_colour[0][a], q = clip_colour[0][b];
      CAPTURE(a);
      CAPTURE(b);
      CHECK(std::max({std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b)}) > 40);
    }
  }
  // The legend and title below and above the panels hold text.
  CHECK(test::non_background_fraction(img, {0, kHeader + size + kMargin, img.width, img.height},
                                      img.at(1, img.height - 1), 10) > 0.01);
}

}  // namespace

TEST_CASE("latent plot: variance background, clip-coloured points where the latent points are") {
  PlotOptions o;
  o.panel_size = 240;
  o.cells = 48;
  o.title = "plot test";
  auto img = render_latent_plot(plot_model(), o);
  REQUIRE_MESSAGE(img.ok(), img.error().message);
  check_plot(as_png(*img), o.panel_size);
}

TEST_CASE("anima-bake plot: the PNG decodes to the library's plot, with its content") {
  const fs::path dir = test::scratch_dir("latent_plot_cli");
  bake::PackWriter w;
  REQUIRE(add_latent_model(w, "gait", plot_model().desc()).ok());
  const fs::path pack = dir / "model.anpk", png = dir / "plot.png";
  REQUIRE(w.write_file(pack.string()).ok());
  const std::string tool = test::bin_dir() + "/anima-bake";
  const std::string cmd = tool + " plot " + pack.string() + " -o " + png.string() +
                          " --size 240 --cells 48 >" + (dir / "out.txt").string() + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const PngImage decoded = test::load_png_file(png);
  PlotOptions o;
  o.panel_size = 240;
  o.cells = 48;
  o.title = "gait: " + std::to_string(plot_model().frame_count()) + " frames, q=3";
  auto img = render_latent_plot(plot_model(), o);
  REQUIRE(img.ok());
  REQUIRE(decoded.width == img->width);
  REQUIRE(decoded.height == img->height);
  CHECK(decoded.rgb == img->rgb);
  check_plot(decoded, 240);
  // A pack without a latent model fails with exit 1 and writes nothing.
  bake::PackWriter empty;
  REQUIRE(empty.write_file((dir / "empty.anpk").string()).ok());
  const std::string bad = tool + " plot " + (dir / "empty.anpk").string() + " -o " +
                          (dir / "bad.png").string() + " >/dev/null 2>&1";
  const int rc = std::system(bad.c_str());
  CHECK(WIFEXITED(rc));
  CHECK(WEXITSTATUS(rc) == 1);
  CHECK_FALSE(fs::exists(dir / "bad.png"));
}
