// Internal pieces shared by the planner's translation units.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "anima/planner/planner.h"

namespace anima::planner {

using Angles = std::array<float, kLinkCount>;  // world angle of each link

struct RootFrame {
  glm::vec2 point{0.0f};
  float angle = 0.0f;
};

Angles link_angles(const FigureModel& m, const Pose& p);
const std::array<std::array<int, 2>, kLinkCount>& link_points();
int distal_link(int limb);
int proximal_link(int limb);
int base_joint(int limb);
int middle_joint(int limb);
// root -1: the pelvis (canonical); else a Limb.
RootFrame root_frame(const FigureModel& m, const Pose& p, int root);
void from_root_frame(const FigureModel& m, Pose& p, int root, const RootFrame& r);
float wrap_angle(float a);
float normalise_joint(const FigureModel& m, int joint, float a);
bool within_limits(const FigureModel& m, int joint, float a);
// Analytic 2-link IK (shoulder-elbow-hand or hip-knee-foot) within joint limits; only that limb's
// two joints change. False when out of reach or outside the limits.
bool solve_limb_ik(const FigureModel& m, Pose& p, int limb, glm::vec2 target);
// Full-chain IK (beyond the thesis; Params::full_ik): damped least squares over the chain from the
// root extremity to `limb` (root link angle, the root limb's and `limb`'s joints, so the pelvis and
// trunk move), then the 2-link IK exact on `target` and on every other held grasp (held[l] >= 0 at
// hold_at[l]). The root extremity stays put. False when no pose within the limits is found.
bool solve_chain_ik(const FigureModel& m, Pose& p, int root, int limb, glm::vec2 target,
                    const std::array<int16_t, kLimbCount>& held, const glm::vec2* hold_at, int iterations,
                    float damping);
// Mirror image about the vertical through `about` (turn-around).
void mirror_pose(const FigureModel& m, Pose& p, glm::vec2 about);

// The world: occupancy bitmap (> 0.5 coverage) and the BFS distance map.
class WorldMap {
 public:
  void build(const Scenario& s, float cell);
  // 4-connected BFS from the cell holding `goal`; false when that cell is occupied.
  bool build_distance(glm::vec2 goal);
  bool occupied_cell(int ix, int iy) const {
    if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return true;
    return occ_[size_t(iy) * size_t(nx_) + size_t(ix)] != 0;
  }
  bool occupied(glm::vec2 p) const { return occupied_cell(cell_x(p.x), cell_y(p.y)); }
  int cell_x(float x) const { return int(std::floor((x - origin_.x) / cell_)); }
  int cell_y(float y) const { return int(std::floor((y - origin_.y) / cell_)); }
  // Bilinear lookup between cell centres; unreachable corners take the largest reachable corner
  // value + 1; all four unreachable: kFar.
  float potential(glm::vec2 p) const;
  // Smallest reachable distance among the 3x3 cells around p (grasp points sit on surfaces).
  float cell_distance(glm::vec2 p) const;
  float distance_at(int ix, int iy) const {
    if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return kFar;
    return dist_[size_t(iy) * size_t(nx_) + size_t(ix)];
  }
  float cell() const { return cell_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  static constexpr float kFar = 1e9f;

 private:
  float cell_ = 0.1f;
  glm::vec2 origin_{0.0f};
  int nx_ = 0, ny_ = 0;
  std::vector<uint8_t> occ_;
  std::vector<float> dist_;
  std::vector<int> queue_;
};

bool point_in_polygon(const std::vector<glm::vec2>& poly, glm::vec2 p);
// Link-versus-bitmap collision: points every half cell along each link (the trunk from the
// pelvis, other links past their proximal end) in an occupied cell, except within 1.5 cells of one
// of the `n_held` grasped points.
bool figure_collides(const WorldMap& w, const Points& pts, const glm::vec2* held, int n_held);
// The geometric checks of validate() (everything but the figure and the distance map).
Result<void> validate_geometry(const Scenario& s);

// Grasp surfaces (surfaces.cpp).
inline constexpr float kMinSurfaceLength = 0.01f;   // m
inline constexpr float kSurfaceTolerance = 0.05f;   // m from an obstacle's boundary
inline constexpr float kSurfaceResolution = 0.01f;  // m: surface points are interned on this grid
// The parameter in [0, 1] of the point of segment ab nearest p.
float nearest_on_segment(glm::vec2 a, glm::vec2 b, glm::vec2 p);
// Scenario::surfaces: inside the bounds, at least 1 cm long, every 5 cm within 5 cm of an
// obstacle's boundary, the free side (surface_normal) not inside an obstacle.
Result<void> validate_surfaces(const Scenario& s);
// The points surface `g` offers a limb whose reach is the disk (base, radius): the ends of the
// stretch within it, the point nearest `tip`, and points every `spacing` between the ends, as
// sorted distinct keys (multiples of kSurfaceResolution along the surface from `from`).
void surface_offers(const GraspSurface& g, glm::vec2 base, float radius, glm::vec2 tip, float spacing,
                    std::vector<int>& keys);
glm::vec2 surface_point(const GraspSurface& g, int key);
// The key of the grid point of `g` nearest p.
int nearest_key(const GraspSurface& g, glm::vec2 p);

}  // namespace anima::planner
