// The world bitmap (cells more than half covered by obstacles are occupied), the 4-connected
// breadth-first distance map with bilinear lookup, scenario validation and grasp generation.
#include <cmath>
#include <cstdio>
#include <string>

#include "figure_internal.h"

namespace anima::planner {

bool point_in_polygon(const std::vector<glm::vec2>& poly, glm::vec2 p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const glm::vec2 a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

void WorldMap::build(const Scenario& s, float cell) {
  cell_ = cell;
  origin_ = {s.bounds.x, s.bounds.y};
  nx_ = std::max(1, int(std::ceil((s.bounds.z - s.bounds.x) / cell)));
  ny_ = std::max(1, int(std::ceil((s.bounds.w - s.bounds.y) / cell)));
  occ_.assign(size_t(nx_) * size_t(ny_), 0);
  dist_.assign(occ_.size(), kFar);
  constexpr int kSub = 4;  // 4x4 samples per cell: occupied when more than 8 fall inside
  for (const auto& poly : s.obstacles) {
    glm::vec2 lo(1e30f), hi(-1e30f);
    for (const glm::vec2& v : poly) lo = glm::min(lo, v), hi = glm::max(hi, v);
    const int x0 = std::max(0, cell_x(lo.x)), x1 = std::min(nx_ - 1, cell_x(hi.x));
    const int y0 = std::max(0, cell_y(lo.y)), y1 = std::min(ny_ - 1, cell_y(hi.y));
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        uint8_t& o = occ_[size_t(iy) * size_t(nx_) + size_t(ix)];
        if (o) continue;
        int inside = 0;
        for (int sy = 0; sy < kSub; ++sy) {
          for (int sx = 0; sx < kSub; ++sx) {
            const glm::vec2 p = origin_ + glm::vec2((float(ix) + (float(sx) + 0.5f) / kSub) * cell,
                                                    (float(iy) + (float(sy) + 0.5f) / kSub) * cell);
            inside += point_in_polygon(poly, p) ? 1 : 0;
          }
        }
        if (inside * 2 > kSub * kSub) o = 1;
      }
    }
  }
}

bool WorldMap::build_distance(glm::vec2 goal) {
  std::fill(dist_.begin(), dist_.end(), kFar);
  const int gx = cell_x(goal.x), gy = cell_y(goal.y);
  if (occupied_cell(gx, gy)) return false;
  queue_.clear();
  queue_.reserve(dist_.size());
  dist_[size_t(gy) * size_t(nx_) + size_t(gx)] = 0;
  queue_.push_back(gy * nx_ + gx);
  for (size_t head = 0; head < queue_.size(); ++head) {
    const int c = queue_[head];
    const int cx = c % nx_, cy = c / nx_;
    const float d = dist_[size_t(c)] + 1;
    const int nb[4][2] = {{cx + 1, cy}, {cx - 1, cy}, {cx, cy + 1}, {cx, cy - 1}};
    for (const auto& n : nb) {
      if (occupied_cell(n[0], n[1])) continue;
      float& v = dist_[size_t(n[1]) * size_t(nx_) + size_t(n[0])];
      if (v <= d) continue;
      v = d;
      queue_.push_back(n[1] * nx_ + n[0]);
    }
  }
  return true;
}

float WorldMap::potential(glm::vec2 p) const {
  const float fx = (p.x - origin_.x) / cell_ - 0.5f, fy = (p.y - origin_.y) / cell_ - 0.5f;
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const float tx = fx - float(x0), ty = fy - float(y0);
  float v[4] = {distance_at(x0, y0), distance_at(x0 + 1, y0), distance_at(x0, y0 + 1),
                distance_at(x0 + 1, y0 + 1)};
  float worst = -1;
  for (float x : v) {
    if (x < kFar) worst = std::max(worst, x);
  }
  if (worst < 0) return kFar;
  for (float& x : v) {
    if (x >= kFar) x = worst + 1;
  }
  return (v[0] * (1 - tx) + v[1] * tx) * (1 - ty) + (v[2] * (1 - tx) + v[3] * tx) * ty;
}

float WorldMap::cell_distance(glm::vec2 p) const {
  const int cx = cell_x(p.x), cy = cell_y(p.y);
  float best = kFar;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) best = std::min(best, distance_at(cx + dx, cy + dy));
  }
  return best;
}

namespace {

bool finite(glm::vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

// Proper or touching intersection of segments ab and cd.
bool segments_cross(glm::vec2 a, glm::vec2 b, glm::vec2 c, glm::vec2 d) {
  auto orient = [](glm::vec2 p, glm::vec2 q, glm::vec2 r) {
    const float v = (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
    return v > 1e-9f ? 1 : (v < -1e-9f ? -1 : 0);
  };
  auto on = [](glm::vec2 p, glm::vec2 q, glm::vec2 r) {
    return std::min(p.x, q.x) - 1e-7f <= r.x && r.x <= std::max(p.x, q.x) + 1e-7f &&
           std::min(p.y, q.y) - 1e-7f <= r.y && r.y <= std::max(p.y, q.y) + 1e-7f;
  };
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on(a, b, c)) return true;
  if (o2 == 0 && on(a, b, d)) return true;
  if (o3 == 0 && on(c, d, a)) return true;
  if (o4 == 0 && on(c, d, b)) return true;
  return false;
}

std::string fmt(glm::vec2 p) {
  char b[64];
  std::snprintf(b, sizeof b, "[%g, %g]", double(p.x), double(p.y));
  return b;
}

}  // namespace

Result<void> validate_geometry(const Scenario& s) {
  const glm::vec4 b = s.bounds;
  if (!std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.z) || !std::isfinite(b.w) ||
      b.z <= b.x || b.w <= b.y) {
    return make_error("bounds must be finite [xmin, ymin, xmax, ymax] with xmax > xmin, ymax > ymin");
  }
  if ((b.z - b.x) * (b.w - b.y) > 1e4f) return make_error("bounds larger than 10000 m^2");
  auto inside_bounds = [&](glm::vec2 p) {
    return p.x >= b.x && p.x <= b.z && p.y >= b.y && p.y <= b.w;
  };
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    const auto& poly = s.obstacles[i];
    const std::string name = "obstacle " + std::to_string(i);
    if (poly.size() < 3) return make_error(name + ": a polygon needs at least 3 vertices");
    if (poly.size() > 4096) return make_error(name + ": more than 4096 vertices");
    for (const glm::vec2& v : poly) {
      if (!finite(v)) return make_error(name + ": a vertex is not a finite number");
    }
    const size_t n = poly.size();
    for (size_t e = 0; e < n; ++e) {
      if (poly[e] == poly[(e + 1) % n]) return make_error(name + ": repeated vertex " + fmt(poly[e]));
      for (size_t f = e + 1; f < n; ++f) {
        if (f == e + 1 || (e == 0 && f == n - 1)) continue;  // adjacent edges share a vertex
        if (segments_cross(poly[e], poly[(e + 1) % n], poly[f], poly[(f + 1) % n])) {
          return make_error(name + ": self-intersecting polygon (edges " + std::to_string(e) +
                            " and " + std::to_string(f) + ")");
        }
      }
    }
  }
  if (auto r = validate_surfaces(s); !r) return r;
  for (size_t i = 0; i < s.grasps.size(); ++i) {
    if (!finite(s.grasps[i].at) || !inside_bounds(s.grasps[i].at)) {
      return make_error("grasp " + std::to_string(i) + " " + fmt(s.grasps[i].at) +
                        " is not inside the bounds");
    }
  }
  if (!finite(s.start) || !inside_bounds(s.start)) {
    return make_error("start " + fmt(s.start) + " is not inside the bounds");
  }
  if (!finite(s.goal) || !inside_bounds(s.goal)) {
    return make_error("goal " + fmt(s.goal) + " is not inside the bounds");
  }
  if (!(s.goal_radius > 0.0f) || !std::isfinite(s.goal_radius)) {
    return make_error("goal radius must be a positive number");
  }
  for (const glm::vec2& m : s.milestones) {
    if (!finite(m) || !inside_bounds(m)) return make_error("milestone " + fmt(m) + " is not inside the bounds");
  }
  // The contact point sits on a surface: probe just above the feet (below the hands).
  const glm::vec2 probe = s.start + glm::vec2(0.0f, s.start_mode == Mode::kSwinging ? -0.03f : 0.03f);
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    if (point_in_polygon(s.obstacles[i], probe)) {
      return make_error("start " + fmt(s.start) + " is inside obstacle " + std::to_string(i));
    }
  }
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    if (point_in_polygon(s.obstacles[i], s.goal)) {
      return make_error("goal " + fmt(s.goal) + " is inside obstacle " + std::to_string(i));
    }
  }
  return {};
}

float signed_area2(const std::vector<glm::vec2>& poly) {
  float area = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const glm::vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    area += a.x * b.y - b.x * a.y;
  }
  return area;
}

std::vector<GraspPoint> generate_grasps(const Scenario& s, float spacing) {
  std::vector<GraspPoint> out;
  if (!(spacing > 0)) return out;
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    const auto& poly = s.obstacles[i];
    // Orientation: positive area is counter-clockwise, outward normal to the right of each edge.
    const float sign = signed_area2(poly) >= 0 ? 1.0f : -1.0f;
    for (size_t e = 0; e < poly.size(); ++e) {
      const glm::vec2 a = poly[e], b = poly[(e + 1) % poly.size()];
      const float len = glm::length(b - a);
      if (len < 1e-6f) continue;
      const glm::vec2 t = (b - a) / len;
      const glm::vec2 n = sign * glm::vec2(t.y, -t.x);
      const GraspType type = type_from_normal(n);
      const int count = std::max(1, int(std::floor(len / spacing)));
      const float gap = len / float(count);
      for (int c = 0; c < count; ++c) {
        const glm::vec2 p = a + t * (gap * (float(c) + 0.5f));
        const glm::vec2 probe = p + n * 0.02f;
        if (probe.x < s.bounds.x || probe.x > s.bounds.z || probe.y < s.bounds.y || probe.y > s.bounds.w)
          continue;
        bool buried = false;
        for (size_t j = 0; j < s.obstacles.size() && !buried; ++j) buried = point_in_polygon(s.obstacles[j], probe);
        if (!buried) out.push_back({p, type});
      }
    }
  }
  return out;
}

bool figure_collides(const WorldMap& w, const Points& pts, const glm::vec2* held, int n_held) {
  const float c = w.cell();
  const float exempt2 = (1.5f * c) * (1.5f * c);
  const auto& lp = link_points();
  for (int l = 0; l < kLinkCount; ++l) {
    const glm::vec2 a = pts[size_t(lp[size_t(l)][0])], b = pts[size_t(lp[size_t(l)][1])];
    const int n = 1 + int(glm::length(b - a) / (0.5f * c));
    for (int i = (l == kTrunk ? 0 : 1); i <= n; ++i) {
      const glm::vec2 p = a + (b - a) * (float(i) / float(n));
      if (!w.occupied(p)) continue;
      bool ok = false;
      for (int h = 0; h < n_held && !ok; ++h) {
        const glm::vec2 d = p - held[h];
        ok = glm::dot(d, d) <= exempt2;
      }
      if (!ok) return true;
    }
  }
  return false;
}

}  // namespace anima::planner
