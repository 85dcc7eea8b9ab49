// Grasp surfaces (beyond the thesis, docs/planner.md "Grasp surfaces"): segments any point of
// which can be grasped. Here: the normal and type conventions, the surfaces made from obstacle
// edges, their validation, and the points a surface offers a limb (the planner interns them).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "figure_internal.h"

namespace anima::planner {

namespace {

bool finite(glm::vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

std::string fmt(glm::vec2 p) {
  char b[64];
  std::snprintf(b, sizeof b, "[%g, %g]", double(p.x), double(p.y));
  return b;
}

float distance_to_segment(glm::vec2 a, glm::vec2 b, glm::vec2 p) {
  return glm::length(a + (b - a) * nearest_on_segment(a, b, p) - p);
}

bool buried(const Scenario& s, glm::vec2 p, size_t* which = nullptr) {
  for (size_t j = 0; j < s.obstacles.size(); ++j) {
    if (point_in_polygon(s.obstacles[j], p)) {
      if (which) *which = j;
      return true;
    }
  }
  return false;
}

}  // namespace

float nearest_on_segment(glm::vec2 a, glm::vec2 b, glm::vec2 p) {
  const glm::vec2 d = b - a;
  const float l2 = glm::dot(d, d);
  if (!(l2 > 0.0f)) return 0.0f;
  return std::clamp(glm::dot(p - a, d) / l2, 0.0f, 1.0f);
}

glm::vec2 surface_normal(const GraspSurface& g) {
  const glm::vec2 d = g.to - g.from;
  const float len = glm::length(d);
  if (!(len > 0.0f)) return {0.0f, 1.0f};
  return glm::vec2(-d.y, d.x) / len;
}

GraspType type_from_normal(glm::vec2 n) {
  const float k = 1.0f / std::sqrt(2.0f);
  return n.y > k ? GraspType::kLoad : (n.y < -k ? GraspType::kPendent : GraspType::kHybrid);
}

std::vector<GraspSurface> generate_surfaces(const Scenario& s) {
  std::vector<GraspSurface> out;
  constexpr float kProbeStep = 0.02f;
  for (const auto& poly : s.obstacles) {
    const bool ccw = signed_area2(poly) >= 0;
    for (size_t e = 0; e < poly.size(); ++e) {
      glm::vec2 a = poly[e], b = poly[(e + 1) % poly.size()];
      if (ccw) std::swap(a, b);  // the outward normal to the left of from -> to
      const float len = glm::length(b - a);
      if (len < 1e-6f) continue;
      const GraspSurface edge{a, b, type_from_normal(surface_normal({a, b}))};
      const glm::vec2 n = surface_normal(edge);
      const int count = std::max(1, int(std::ceil(len / kProbeStep)));
      int run = -1;  // first sample of the current free stretch
      for (int c = 0; c <= count + 1; ++c) {
        bool free = false;
        if (c <= count) {
          const glm::vec2 probe = a + (b - a) * (float(c) / float(count)) + n * 0.02f;
          free = probe.x >= s.bounds.x && probe.x <= s.bounds.z && probe.y >= s.bounds.y &&
                 probe.y <= s.bounds.w && !buried(s, probe);
        }
        if (free && run < 0) run = c;
        if (!free && run >= 0) {
          if (c - 1 > run) {
            out.push_back({a + (b - a) * (float(run) / float(count)), a + (b - a) * (float(c - 1) / float(count)),
                           edge.type});
          }
          run = -1;
        }
      }
    }
  }
  return out;
}

std::vector<GraspSurface> scenario_surfaces(const Scenario& s) {
  std::vector<GraspSurface> out = s.surfaces;
  if (s.edge_surfaces) {
    const auto edges = generate_surfaces(s);
    out.insert(out.end(), edges.begin(), edges.end());
  }
  return out;
}

std::vector<GraspPoint> surface_grasp_points(const std::vector<GraspSurface>& surfaces, float spacing) {
  std::vector<GraspPoint> out;
  if (!(spacing > 0)) return out;
  for (const GraspSurface& g : surfaces) {
    const float len = glm::length(g.to - g.from);
    const int count = std::max(1, int(std::floor(len / spacing)));
    for (int c = 0; c < count; ++c) out.push_back({g.from + (g.to - g.from) * ((float(c) + 0.5f) / float(count)), g.type});
  }
  return out;
}

Result<void> validate_surfaces(const Scenario& s) {
  const glm::vec4 b = s.bounds;
  auto inside_bounds = [&](glm::vec2 p) { return p.x >= b.x && p.x <= b.z && p.y >= b.y && p.y <= b.w; };
  for (size_t i = 0; i < s.surfaces.size(); ++i) {
    const GraspSurface& g = s.surfaces[i];
    const std::string name = "grasp surface " + std::to_string(i);
    for (glm::vec2 p : {g.from, g.to}) {
      if (!finite(p) || !inside_bounds(p)) return make_error(name + ": " + fmt(p) + " is not inside the bounds");
    }
    const float len = glm::length(g.to - g.from);
    if (!(len >= kMinSurfaceLength)) return make_error(name + ": zero length (from and to closer than 1 cm)");
    const glm::vec2 n = surface_normal(g);
    const int count = std::max(2, int(std::ceil(len / 0.05f)));
    for (int c = 0; c <= count; ++c) {
      const glm::vec2 p = g.from + (g.to - g.from) * (float(c) / float(count));
      float d = 1e30f;
      for (const auto& poly : s.obstacles) {
        for (size_t e = 0; e < poly.size(); ++e) d = std::min(d, distance_to_segment(poly[e], poly[(e + 1) % poly.size()], p));
      }
      if (!(d <= kSurfaceTolerance)) {
        char m[64];
        std::snprintf(m, sizeof m, "%.2f", double(d));
        return make_error(name + ": " + fmt(p) + " is " + (d < 1e29f ? std::string(m) + " m from every obstacle" : "not near any obstacle") +
                          " (a surface lies on an obstacle's boundary, within 5 cm)");
      }
      size_t j = 0;
      if (c > 0 && c < count && buried(s, p + n * 0.02f, &j)) {
        return make_error(name + ": its free side (left of from -> to) at " + fmt(p) + " is inside obstacle " +
                          std::to_string(j) + " (swap from and to?)");
      }
    }
  }
  return {};
}

void surface_offers(const GraspSurface& g, glm::vec2 base, float radius, glm::vec2 tip, float spacing,
                    std::vector<int>& keys) {
  keys.clear();
  const glm::vec2 d = g.to - g.from;
  const float len = glm::length(d);
  if (!(len > 0.0f) || !(radius > 0.0f)) return;
  const glm::vec2 u = d / len;
  const float along = glm::dot(base - g.from, u);
  const glm::vec2 rel = base - g.from;
  const float h2 = glm::dot(rel, rel) - along * along;
  if (h2 > radius * radius) return;
  const float half = std::sqrt(std::max(0.0f, radius * radius - h2));
  const float s0 = std::max(0.0f, along - half), s1 = std::min(len, along + half);
  if (s0 > s1) return;
  // Keys in units of kSurfaceResolution along the surface, kept inside [s0, s1].
  const int k0 = int(std::ceil(s0 / kSurfaceResolution)), k1 = int(std::floor(s1 / kSurfaceResolution));
  if (k0 > k1) return;
  auto key = [&](float s) { return std::clamp(int(std::lround(s / kSurfaceResolution)), k0, k1); };
  keys.push_back(k0);
  keys.push_back(k1);
  keys.push_back(std::clamp(nearest_key(g, tip), k0, k1));
  if (spacing > 0.0f) {
    for (float s = s0 + spacing; s < s1 && keys.size() < 1000; s += spacing) keys.push_back(key(s));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
}

int nearest_key(const GraspSurface& g, glm::vec2 p) {
  const float len = glm::length(g.to - g.from);
  return std::min(int(std::lround(nearest_on_segment(g.from, g.to, p) * len / kSurfaceResolution)),
                  int(std::floor(len / kSurfaceResolution)));
}

glm::vec2 nearest_surface_point(const GraspSurface& g, glm::vec2 p) { return surface_point(g, nearest_key(g, p)); }

glm::vec2 surface_point(const GraspSurface& g, int key) {
  const float len = glm::length(g.to - g.from);
  const float s = std::min(len, float(key) * kSurfaceResolution);
  return g.from + (g.to - g.from) * (len > 0.0f ? s / len : 0.0f);
}

}  // namespace anima::planner
