#include "anima/bake/latent/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "anima/bake/canvas.h"
#include "anima/latent/predict.h"

namespace anima::bake::latent {

namespace {

using preview::Canvas;
using preview::Rect;
using preview::Rgb;

// Low variance warm (yellow -> red), high variance cool (blue -> near black), t in [0, 1].
Rgb variance_color(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const Rgb stops[5] = {{1.00f, 0.93f, 0.55f}, {0.97f, 0.55f, 0.25f}, {0.75f, 0.25f, 0.35f},
                        {0.25f, 0.22f, 0.50f}, {0.06f, 0.07f, 0.16f}};
  const double s = t * 4.0;
  const int i = std::min(3, static_cast<int>(s));
  const float f = static_cast<float>(s - i);
  return stops[i] * (1.0f - f) + stops[i + 1] * f;
}

Rgb clip_color(int k) {
  // Distinct hues around the wheel, saturated enough to read on the background.
  const float h = std::fmod(0.61803398875f * static_cast<float>(k), 1.0f) * 6.0f;
  const int i = static_cast<int>(h);
  const float f = h - static_cast<float>(i);
  const float v = 0.95f, s = 0.75f;
  const float p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i % 6) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

struct Panel {
  int a = 0, b = 1;  // latent dimensions; b < 0: frame index on the vertical axis
  Rect rect;
};

}  // namespace

Result<Image> render_latent_plot(const anima::latent::LatentModel& model,
                                 const PlotOptions& options) {
  namespace al = anima::latent;
  if (options.panel_size < 64 || options.panel_size > 4096 || options.cells < 4 ||
      options.cells > options.panel_size) {
    return make_error("latent plot: panel_size must be in [64, 4096] and cells in [4, panel_size]");
  }
  const int q = model.latent_dim(), n = model.frame_count();
  const auto& d = model.desc();
  std::vector<Panel> panels;
  if (q == 1) {
    panels.push_back({0, -1, {}});
  } else {
    panels.push_back({0, 1, {}});
    if (q >= 4) panels.push_back({2, 3, {}});
    if (q == 3) panels.push_back({1, 2, {}});
  }
  const int P = options.panel_size, margin = 16, header = 30;
  const int legend_rows = static_cast<int>(std::min<size_t>(d.clips.size(), 24));
  const int legend_h = 14 + ((legend_rows + 2) / 3) * 14;
  const int width = margin + static_cast<int>(panels.size()) * (P + margin);
  const int height = header + P + margin + legend_h;
  Canvas canvas(width, height, Rgb(0.97f, 0.97f, 0.95f));
  const Rect all{0, 0, width, height};
  for (size_t k = 0; k < panels.size(); ++k) {
    panels[k].rect = {margin + static_cast<int>(k) * (P + margin), header, P, P};
  }
  if (!options.title.empty()) canvas.text(margin, 8, options.title, Rgb(0.1f), 2, all);

  al::LatentWorkspace ws(model);
  std::vector<float> x(static_cast<size_t>(q));
  for (const Panel& p : panels) {
    // Square view over the data's extent in the two dimensions, 8% padding.
    auto coord = [&](int frame, int dim) {
      return dim < 0 ? static_cast<double>(frame) : d.x[static_cast<size_t>(frame * q + dim)];
    };
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (int f = 0; f < n; ++f) {
      const double v[2] = {coord(f, p.a), coord(f, p.b)};
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], v[k]);
        hi[k] = std::max(hi[k], v[k]);
      }
    }
    double span = 0.0;
    for (int k = 0; k < 2; ++k) span = std::max(span, hi[k] - lo[k]);
    if (p.b < 0) span = std::max(hi[0] - lo[0], 1e-9);
    span = std::max(span, 1e-9) * 1.16;
    double center[2] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])};
    double span_y = p.b < 0 ? (hi[1] - lo[1]) * 1.16 + 1.0 : span;
    const Rect& r = p.rect;
    auto to_px = [&](double u, double v) {
      return glm::vec2(static_cast<float>(r.x + (u - center[0]) / span * r.w + r.w * 0.5),
                       static_cast<float>(r.y + r.h * 0.5 - (v - center[1]) / span_y * r.h));
    };

    // Background: log variance on a cells x cells grid.
    const int cells = options.cells;
    std::vector<double> logv(static_cast<size_t>(cells * cells));
    double vmin = 1e300;
    const double vmax = std::log(d.alpha[0]);
    for (int cy = 0; cy < cells; ++cy) {
      for (int cx = 0; cx < cells; ++cx) {
        const double u = center[0] + ((cx + 0.5) / cells - 0.5) * span;
        const double v = center[1] - ((cy + 0.5) / cells - 0.5) * span_y;
        int best = 0;
        double bd = 1e300;
        for (int f = 0; f < n; ++f) {
          const double du = coord(f, p.a) - u, dv = coord(f, p.b) - v;
          const double dd = du * du + (p.b < 0 ? 0.0 : dv * dv);
          if (p.b < 0 && static_cast<int>(std::lround(v)) == f) {
            best = f;
            break;
          }
          if (dd < bd) {
            bd = dd;
            best = f;
          }
        }
        for (int k = 0; k < q; ++k) x[size_t(k)] = static_cast<float>(d.x[size_t(best * q + k)]);
        x[size_t(p.a)] = static_cast<float>(u);
        if (p.b >= 0) x[size_t(p.b)] = static_cast<float>(v);
        const double s2 = al::latent_pose_variance(model, x, ws);
        const double lv = std::log(std::max(s2, 1e-12 * d.alpha[0]));
        logv[size_t(cy * cells + cx)] = lv;
        vmin = std::min(vmin, lv);
      }
    }
    for (int cy = 0; cy < cells; ++cy) {
      for (int cx = 0; cx < cells; ++cx) {
        const double t = vmax > vmin ? (logv[size_t(cy * cells + cx)] - vmin) / (vmax - vmin) : 0;
        const Rect cell{r.x + cx * r.w / cells, r.y + cy * r.h / cells,
                        (cx + 1) * r.w / cells - cx * r.w / cells,
                        (cy + 1) * r.h / cells - cy * r.h / cells};
        canvas.fill(cell, variance_color(t));
      }
    }
    // Trajectories, then points.
    for (size_t k = 0; k < d.clips.size(); ++k) {
      const auto& c = d.clips[k];
      const Rgb col = clip_color(static_cast<int>(k));
      for (int f = c.start + 1; f < c.start + c.count; ++f) {
        canvas.line(to_px(coord(f - 1, p.a), coord(f - 1, p.b)), to_px(coord(f, p.a), coord(f, p.b)),
                    col * 0.8f, 1.5f, r);
      }
      for (int f = c.start; f < c.start + c.count; ++f) {
        const glm::vec2 px = to_px(coord(f, p.a), coord(f, p.b));
        canvas.dot(px, 3.0f, Rgb(0.05f), r);
        canvas.dot(px, 2.0f, col, r);
      }
    }
    char label[64];
    if (p.b < 0) {
      std::snprintf(label, sizeof label, "X%d / FRAME", p.a);
    } else {
      std::snprintf(label, sizeof label, "X%d / X%d", p.a, p.b);
    }
    canvas.fill({r.x + 4, r.y + 4, Canvas::text_width(label, 2) + 6, 20}, Rgb(0.97f, 0.97f, 0.95f));
    canvas.text(r.x + 7, r.y + 7, label, Rgb(0.1f), 2, r);
  }
  // Legend: three columns of clip names.
  const int ly = header + P + margin;
  const int col_w = (width - 2 * margin) / 3;
  for (int k = 0; k < legend_rows; ++k) {
    const int lx = margin + (k % 3) * col_w;
    const int yy = ly + (k / 3) * 14;
    canvas.fill({lx, yy + 1, 10, 8}, clip_color(k));
    std::string name = d.clips[size_t(k)].name;
    if (name.size() > 28) name = name.substr(0, 28);
    canvas.text(lx + 14, yy, name, Rgb(0.1f), 1, all);
  }
  if (d.clips.size() > 24) {
    canvas.text(margin, ly + ((legend_rows + 2) / 3) * 14, "...", Rgb(0.1f), 1, all);
  }
  Image img;
  img.width = canvas.width();
  img.height = canvas.height();
  img.rgb = canvas.rgb();
  return img;
}

}  // namespace anima::bake::latent
