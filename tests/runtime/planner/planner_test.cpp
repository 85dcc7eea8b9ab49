// The grasp-based planner (runtime/planner) on scenarios built in code: the figure's proportions
// and mass model, the heuristics' printed formulas, scenario validation, grasp generation, and
// plans that keep their grasps, stay out of obstacles, respect joint limits, reach the goal and
// repeat bit for bit with the same seed; a hopeless scenario ends unsuccessfully within its
// budget and a cancelled plan stops.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <set>
#include <vector>

#include "anima/planner/planner.h"

using namespace anima::planner;

namespace {

constexpr float kDeg = 3.14159265358979f / 180.0f;

std::vector<glm::vec2> box(float x0, float y0, float x1, float y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

Scenario flat_walk(float length) {
  Scenario s;
  s.name = "flat";
  s.bounds = {-0.5f, -0.3f, length + 0.5f, 2.6f};
  s.obstacles.push_back(box(-0.5f, -0.3f, length + 0.5f, 0.0f));
  for (float x = 0; x <= length + 1e-4f; x += 0.25f) s.grasps.push_back({{x, 0.0f}, GraspType::kLoad});
  s.start = {0.0f, 0.0f};
  s.goal = {length - 0.4f, 0.95f};
  s.goal_radius = 0.15f;
  return s;
}

Scenario bars(int count) {
  Scenario s;
  s.name = "bars";
  s.bounds = {-1.0f, -0.3f, 0.4f * float(count) + 0.5f, 3.2f};
  s.obstacles.push_back(box(-1.0f, -0.3f, s.bounds.z, 0.0f));
  for (int i = 0; i < count; ++i) {
    const float x = 0.4f * float(i);
    s.obstacles.push_back(box(x - 0.03f, 2.57f, x + 0.03f, 2.63f));
    s.grasps.push_back({{x, 2.57f}, GraspType::kPendent});
  }
  s.start = {0.0f, 2.57f};
  s.start_mode = Mode::kSwinging;
  s.goal = {0.4f * float(count - 2), 1.5f};
  s.goal_radius = 0.2f;
  return s;
}

Params quick(uint32_t seed) {
  Params p;
  p.seed = seed;
  p.budget_seconds = 20.0;  // generous: the tests check behaviour, not speed
  return p;
}

bool inside_any(const Scenario& s, glm::vec2 p) {
  for (const auto& poly : s.obstacles) {
    bool in = false;
    for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      if ((poly[i].y > p.y) != (poly[j].y > p.y) &&
          p.x < (poly[j].x - poly[i].x) * (p.y - poly[i].y) / (poly[j].y - poly[i].y) + poly[i].x)
        in = !in;
    }
    if (in) return true;
  }
  return false;
}

// Every state: grasping extremities on their points, joints within limits, no link point deeper
// than `depth` inside an obstacle (the > 0.5 rule allows shallow contact), the root grasping.
void check_plan(const Scenario& s, const Params& p, const Plan& plan) {
  const FigureModel m = thesis_figure(p.figure_scale);
  REQUIRE(!plan.states.empty());
  const float depth = 1.5f * p.cell;
  const int links[10][2] = {{kNeckPt, kHeadTop}, {kPelvis, kNeckPt}, {kNeckPt, kElbowAPt},
                            {kElbowAPt, kHandAPt}, {kNeckPt, kElbowBPt}, {kElbowBPt, kHandBPt},
                            {kPelvis, kKneeAPt}, {kKneeAPt, kFootAPt}, {kPelvis, kKneeBPt},
                            {kKneeBPt, kFootBPt}};
  for (size_t i = 0; i < plan.states.size(); ++i) {
    const PlanState& st = plan.states[i];
    const Points pts = figure_points(m, st.pose);
    int held = 0;
    for (int l = 0; l < kLimbCount; ++l) {
      const int g = st.grasp[size_t(l)];
      if (g < 0) continue;
      ++held;
      REQUIRE(size_t(g) < plan.grasps.size());
      CHECK(glm::length(pts[size_t(limb_tip(l))] - plan.grasps[size_t(g)].at) < 2e-3f);
    }
    REQUIRE(held > 0);
    REQUIRE(st.root >= 0);
    CHECK(st.grasp[size_t(st.root)] >= 0);
    for (int j = 0; j < kJointCount; ++j) {
      CHECK(st.pose.q[size_t(3 + j)] >= m.min[size_t(j)] - 1e-3f);
      CHECK(st.pose.q[size_t(3 + j)] <= m.max[size_t(j)] + 1e-3f);
    }
    for (const auto& l : links) {
      const glm::vec2 a = pts[size_t(l[0])], b = pts[size_t(l[1])];
      for (int k = 1; k <= 8; ++k) {
        const glm::vec2 q = a + (b - a) * (float(k) / 8.0f);
        // Deep inside: the point and all four neighbours at `depth` are inside.
        const bool deep = inside_any(s, q) && inside_any(s, q + glm::vec2(depth, 0)) &&
                          inside_any(s, q - glm::vec2(depth, 0)) && inside_any(s, q + glm::vec2(0, depth)) &&
                          inside_any(s, q - glm::vec2(0, depth));
        if (deep) FAIL("state " << i << " has a link point deep inside an obstacle at " << q.x << ", " << q.y);
      }
    }
  }
  const glm::vec2 com = figure_com(m, figure_points(m, plan.states.back().pose));
  CHECK(glm::length(com - s.goal) <= s.goal_radius + 1e-4f);
}

}  // namespace

TEST_CASE("planner: the figure stands as tall as the default humanoid, with the thesis proportions") {
  const FigureModel m = thesis_figure(1.75f / 3.2f);
  float mass = 0;
  for (float x : m.mass) mass += x;
  CHECK(mass == doctest::Approx(1.0f).epsilon(1e-5));
  CHECK(m.length[kTrunk] / m.length[kHead] == doctest::Approx(1.25 / 0.4));
  CHECK(m.length[kShinA] == doctest::Approx(0.8 * 1.75 / 3.2));
  CHECK(m.max[kShoulderA] == doctest::Approx(360 * kDeg));
  CHECK(m.min[kKneeB] == doctest::Approx(-160 * kDeg));
  const Pose p = standing_pose(m, {1.0f, 0.0f}, 1);
  const Points pts = figure_points(m, p);
  CHECK(pts[kFootAPt].x == doctest::Approx(1.0f).epsilon(1e-5));
  CHECK(pts[kFootAPt].y == doctest::Approx(0.0f).scale(1.0f).epsilon(1e-5));
  CHECK(pts[kHeadTop].y - pts[kFootAPt].y == doctest::Approx(1.75f).epsilon(0.01));
  const glm::vec2 com = figure_com(m, pts);
  CHECK(std::fabs(com.x - 1.0f) < 0.1f);
  CHECK(com.y > 0.85f);  // above the hips: the trunk and head carry 58 % of the mass
  CHECK(com.y < 1.15f);
  // Facing left mirrors the figure about the feet.
  const Points left = figure_points(m, standing_pose(m, {1.0f, 0.0f}, -1));
  for (int i = 0; i < kPointCount; ++i) {
    CHECK(left[size_t(i)].x - 1.0f == doctest::Approx(1.0f - pts[size_t(i)].x).scale(1.0f).epsilon(1e-4));
    CHECK(left[size_t(i)].y == doctest::Approx(pts[size_t(i)].y).epsilon(1e-4));
  }
}

TEST_CASE("planner: the heuristics follow the printed formulas") {
  const FigureModel m = thesis_figure(1.75f / 3.2f);
  PlanState st;
  st.pose = standing_pose(m, {0.0f, 0.0f}, 1);  // elbows 15°, knees -5°, trunk upright, neck 0
  st.grasp = {-1, -1, 0, -1};
  st.root = kFootA;
  CHECK(discomfort(m, st, kHeadUp) == doctest::Approx(1.0f));
  CHECK(discomfort(m, st, kUprightSpine) == doctest::Approx(1.0f).epsilon(1e-5));
  CHECK(discomfort(m, st, kComfyLimbs) == doctest::Approx(1.0f + (5 + 5 + 15 + 15) / 720.0f));
  st.pose.q[3 + kNeck] = 45 * kDeg;
  CHECK(discomfort(m, st, kHeadUp) == doctest::Approx(1.25f));
  // Trunk tilted 30° from upright: 1 + 30/90.
  PlanState tilt = st;
  tilt.pose.q[2] = (90 - 30) * kDeg;
  CHECK(discomfort(m, tilt, kUprightSpine) == doctest::Approx(1.0f + 30.0f / 90.0f).epsilon(1e-4));
  // Balance: squared COM offset from the grasping foot, in thesis units.
  const Points pts = figure_points(m, st.pose);
  const float off = (figure_com(m, pts).x - pts[kFootAPt].x) / m.scale;
  CHECK(discomfort(m, st, kBalance) == doctest::Approx(1.0f + off * off).epsilon(1e-5));
  // Knees down: legs straight down, the feet are a shin length below the knees.
  const float shin = 0.8f;
  const float k = std::fabs(pts[kFootAPt].y - pts[kKneeAPt].y) / m.scale + std::fabs(pts[kFootBPt].y - pts[kKneeBPt].y) / m.scale;
  CHECK(k == doctest::Approx(2 * shin).epsilon(0.01));
  CHECK(discomfort(m, st, kKneesDown) == doctest::Approx(1.0f + k * k).epsilon(1e-5));
  // The product.
  CHECK(discomfort(m, st, kHeadUp | kComfyLimbs) ==
        doctest::Approx(discomfort(m, st, kHeadUp) * discomfort(m, st, kComfyLimbs)));
  CHECK(mode_heuristics(Mode::kCrawling) == (kHeadUp | kKneesDown));
  CHECK(mode_heuristics(Mode::kClimbing) == (kHeadUp | kHangDown));
}

TEST_CASE("planner: grasps generated along surfaces are typed from their normals") {
  Scenario s;
  s.bounds = {-2, -2, 2, 2};
  s.obstacles.push_back(box(-1, -1, 1, 1));
  const auto g = generate_grasps(s, 0.5f);
  int load = 0, pendent = 0, hybrid = 0;
  for (const GraspPoint& p : g) {
    if (p.type == GraspType::kLoad) {
      CHECK(p.at.y == doctest::Approx(1.0f));
      ++load;
    } else if (p.type == GraspType::kPendent) {
      CHECK(p.at.y == doctest::Approx(-1.0f));
      ++pendent;
    } else {
      CHECK(std::fabs(p.at.x) == doctest::Approx(1.0f));
      ++hybrid;
    }
  }
  CHECK(load == 4);
  CHECK(pendent == 4);
  CHECK(hybrid == 8);
  // Clockwise winding gives the same types.
  Scenario cw = s;
  std::reverse(cw.obstacles[0].begin(), cw.obstacles[0].end());
  const auto g2 = generate_grasps(cw, 0.5f);
  CHECK(std::count_if(g2.begin(), g2.end(), [](const GraspPoint& p) { return p.type == GraspType::kLoad && p.at.y > 0.5f; }) == 4);
}

TEST_CASE("planner: invalid scenarios are refused with a one-line reason") {
  const Params p;
  auto msg = [&](const Scenario& s) {
    auto r = validate(s, p);
    REQUIRE(!r);
    CHECK(r.error().message.find('\n') == std::string::npos);
    return r.error().message;
  };
  Scenario bow = flat_walk(3);
  bow.obstacles.push_back({{1, 1}, {2, 2}, {2, 1}, {1, 2}});
  CHECK(msg(bow).find("self-intersecting") != std::string::npos);
  Scenario buried = flat_walk(3);
  buried.start = {1.0f, -0.1f};
  CHECK(msg(buried).find("inside obstacle 0") != std::string::npos);
  Scenario boxed = flat_walk(3);
  boxed.obstacles.push_back(box(2.0f, 0.0f, 2.1f, 2.0f));  // a closed room around the goal
  boxed.obstacles.push_back(box(3.1f, 0.0f, 3.2f, 2.0f));
  boxed.obstacles.push_back(box(2.0f, 1.9f, 3.2f, 2.0f));
  boxed.goal = {2.6f, 1.0f};
  CHECK(msg(boxed).find("unreachable by the distance map") != std::string::npos);
  Scenario nan = flat_walk(3);
  nan.goal.x = std::nanf("");
  CHECK(msg(nan).find("goal") != std::string::npos);
  Scenario low = flat_walk(3);
  low.obstacles.push_back(box(-0.5f, 1.0f, 1.0f, 2.6f));
  CHECK(msg(low).find("start pose (standing) collides") != std::string::npos);
  Scenario tri = flat_walk(3);
  tri.obstacles.push_back({{0, 1}, {1, 1}});
  CHECK(msg(tri).find("at least 3 vertices") != std::string::npos);
  CHECK(validate(flat_walk(3), p).ok());
}

TEST_CASE("planner: a walk keeps its grasps, stays clear, reaches the goal and repeats per seed") {
  const Scenario s = flat_walk(3.0f);
  for (uint32_t seed : {1u, 2u}) {
    const Params p = quick(seed);
    auto r = plan(s, p);
    REQUIRE(r);
    REQUIRE(r->stats.success);
    check_plan(s, p, *r);
    CHECK(r->stats.regrasps >= 6);  // 2.6 m in steps shorter than a leg
    CHECK(r->stats.smoothed_poses < r->stats.raw_poses);
    CHECK(r->stats.mode_poses[size_t(Mode::kWalking)] == r->stats.raw_poses);
    // Both feet take turns.
    std::set<int> roots;
    for (const PlanState& st : r->states) roots.insert(st.root);
    CHECK(roots.count(kFootA) == 1);
    CHECK(roots.count(kFootB) == 1);
    auto again = plan(s, p);
    REQUIRE(again);
    REQUIRE(again->states.size() == r->states.size());
    for (size_t i = 0; i < r->states.size(); ++i) CHECK(again->states[i].pose.q == r->states[i].pose.q);
  }
  auto a = plan(s, quick(1)), b = plan(s, quick(2));
  REQUIRE(a);
  REQUIRE(b);
  CHECK(a->stats.raw_poses != b->stats.raw_poses);
}

TEST_CASE("planner: swinging along bars moves hand over hand") {
  const Scenario s = bars(8);
  const Params p = quick(3);
  auto r = plan(s, p);
  REQUIRE(r);
  REQUIRE(r->stats.success);
  check_plan(s, p, *r);
  for (const PlanState& st : r->states) {
    CHECK(st.mode == Mode::kSwinging);
    CHECK(st.grasp[kFootA] < 0);
    CHECK(st.grasp[kFootB] < 0);
  }
  CHECK(r->stats.regrasps >= 4);
}

TEST_CASE("planner: a hopeless scenario fails within its budget, and cancel stops a plan") {
  // The goal is on top of a 3 m wall with no holds: the distance map reaches it, the figure
  // cannot.
  Scenario s = flat_walk(4.0f);
  s.obstacles.push_back(box(2.0f, 0.0f, 3.0f, 3.0f));
  s.bounds.w = 5.0f;
  s.goal = {2.5f, 3.9f};
  Params p = quick(1);
  p.budget_seconds = 0.3;
  auto r = plan(s, p);
  REQUIRE(r);
  CHECK_FALSE(r->stats.success);
  CHECK(r->stats.failure == "time budget");
  CHECK(r->stats.wall_seconds < 0.3 + 2.0);  // stops at the next iteration, not after a hang
  CHECK(r->stats.backtracks > 0);

  std::atomic<bool> cancel{false};
  std::vector<float> fractions;
  PlanControl c;
  c.cancel = &cancel;
  c.progress = [&](const Progress& pr) {
    fractions.push_back(pr.fraction);
    if (fractions.size() >= 3) cancel = true;
  };
  p.budget_seconds = 60.0;
  auto cancelled = plan(s, p, c);
  REQUIRE(cancelled);
  CHECK_FALSE(cancelled->stats.success);
  CHECK(cancelled->stats.failure == "cancelled");
  REQUIRE(fractions.size() >= 3);
  for (float f : fractions) {
    CHECK(f >= 0.0f);
    CHECK(f <= 1.0f);
  }
}

TEST_CASE("planner: milestones are passed in order") {
  Scenario s = flat_walk(3.0f);
  s.milestones.push_back({1.2f, 0.95f});
  const Params p = quick(4);
  auto r = plan(s, p);
  REQUIRE(r);
  REQUIRE(r->stats.success);
  const FigureModel m = thesis_figure(p.figure_scale);
  float closest = 1e9f;
  for (const PlanState& st : r->states) {
    closest = std::min(closest, glm::length(figure_com(m, figure_points(m, st.pose)) - s.milestones[0]));
  }
  CHECK(closest < 0.2f);
}

TEST_CASE("planner: keyframe times follow the fastest point") {
  const FigureModel m = thesis_figure(1.75f / 3.2f);
  PlanState a, b;
  a.pose = standing_pose(m, {0, 0}, 1);
  b.pose = standing_pose(m, {0.5f, 0}, 1);
  const auto t = keyframe_times(m, {a, b}, 2.0f);
  REQUIRE(t.size() == 2);
  CHECK(t[0] == 0.0f);
  CHECK(t[1] == doctest::Approx(0.25f));
}

TEST_CASE("planner: playback samples keep their grasps, linear and spline, and start and end on the plan") {
  const Scenario s = flat_walk(3.0f);
  const Params p = quick(1);
  auto r = plan(s, p);
  REQUIRE(r);
  REQUIRE(r->stats.success);
  const FigureModel m = thesis_figure(p.figure_scale);
  const std::vector<float> t = keyframe_times(m, r->states, 1.0f);
  for (bool spline : {false, true}) {
    CAPTURE(spline);
    const std::vector<PlanState> samples = sample_plan(m, *r, 1.0f, 30.0f, spline);
    REQUIRE(samples.size() == size_t(std::ceil(t.back() * 30.0f)) + 1);
    for (int d = 0; d < kDof; ++d) CHECK(samples.front().pose.q[size_t(d)] == doctest::Approx(r->states.front().pose.q[size_t(d)]).epsilon(1e-4));
    for (int d = 0; d < kDof; ++d) CHECK(samples.back().pose.q[size_t(d)] == doctest::Approx(r->states.back().pose.q[size_t(d)]).epsilon(1e-4));
    for (const PlanState& st : samples) {
      const Points pts = figure_points(m, st.pose);
      if (st.root >= 0 && st.grasp[size_t(st.root)] >= 0) {
        CHECK(glm::length(pts[size_t(limb_tip(st.root))] - r->grasps[size_t(st.grasp[size_t(st.root)])].at) < 2e-3f);
      }
    }
    // A walk at 1 m/s: no point of the figure changes velocity by more than a few m/s per frame.
    CHECK(max_velocity_jump(m, samples, 30.0f) < 4.0f);
  }
}

// --- grasp surfaces (beyond the thesis) ------------------------------------------------------

namespace {

// The flat walk with its floor points replaced by one load surface.
Scenario surface_walk(float length) {
  Scenario s = flat_walk(length);
  s.grasps.clear();
  s.surfaces.push_back({{-0.3f, 0.0f}, {length + 0.3f, 0.0f}, GraspType::kLoad});
  return s;
}

// Every grasp a plan holds lies on one of `surfaces` (1 mm), with its type, on the 1 cm grid.
void check_on_surfaces(const Plan& plan, const std::vector<GraspSurface>& surfaces) {
  for (const GraspPoint& g : plan.grasps) {
    bool on = false;
    for (const GraspSurface& f : surfaces) {
      const glm::vec2 q = nearest_surface_point(f, g.at);
      on |= glm::length(q - g.at) < 1e-3f && f.type == g.type;
    }
    CHECK_MESSAGE(on, "grasp " << g.at.x << ", " << g.at.y << " lies on no surface of its type");
  }
}

}  // namespace

TEST_CASE("planner grasp surfaces: nearest point, normal, type, edges and the discrete counterpart") {
  const GraspSurface floor{{0.0f, 0.0f}, {2.0f, 0.0f}, GraspType::kLoad};
  CHECK(nearest_surface_point(floor, {0.734f, 0.5f}).x == doctest::Approx(0.73f));  // 1 cm grid
  CHECK(nearest_surface_point(floor, {0.734f, 0.5f}).y == doctest::Approx(0.0f));
  CHECK(nearest_surface_point(floor, {-1.0f, 1.0f}).x == doctest::Approx(0.0f));    // clamped to the ends
  CHECK(nearest_surface_point(floor, {5.0f, -1.0f}).x == doctest::Approx(2.0f));
  const GraspSurface slant{{1.0f, 1.0f}, {2.0f, 2.0f}, GraspType::kHybrid};
  const glm::vec2 q = nearest_surface_point(slant, {2.0f, 1.0f});  // the foot of the perpendicular
  CHECK(glm::length(q - glm::vec2(1.5f, 1.5f)) < 0.01f);
  // The normal lies to the left of from -> to and types as generate_grasps does.
  CHECK(surface_normal(floor).y == doctest::Approx(1.0f));
  CHECK(type_from_normal(surface_normal(floor)) == GraspType::kLoad);
  CHECK(type_from_normal(surface_normal({{2.0f, 2.5f}, {0.0f, 2.5f}})) == GraspType::kPendent);  // a bar's underside
  CHECK(surface_normal({{2.5f, 0.0f}, {2.5f, 2.0f}}).x == doctest::Approx(-1.0f));              // a wall facing -x
  CHECK(type_from_normal(surface_normal({{2.5f, 0.0f}, {2.5f, 2.0f}})) == GraspType::kHybrid);
  // Edges as surfaces: a block on the floor cuts the floor's top, its top is load, its sides
  // hybrid; edges whose free side is buried or outside the bounds are dropped.
  Scenario s = flat_walk(3.0f);
  s.grasps.clear();
  s.obstacles.push_back(box(1.0f, 0.0f, 1.5f, 0.4f));
  int load = 0, hybrid = 0, pendent = 0;
  float floor_len = 0;
  for (const GraspSurface& g : generate_surfaces(s)) {
    const glm::vec2 mid = 0.5f * (g.from + g.to);
    CHECK(!inside_any(s, mid + 0.02f * surface_normal(g)));  // the free side is free
    load += g.type == GraspType::kLoad, hybrid += g.type == GraspType::kHybrid, pendent += g.type == GraspType::kPendent;
    if (g.type == GraspType::kLoad && std::fabs(mid.y) < 1e-4f) {
      floor_len += glm::length(g.to - g.from);
      CHECK((mid.x < 1.0f || mid.x > 1.5f));
    }
  }
  CHECK(load == 3);    // the floor left and right of the block, the block's top
  CHECK(hybrid == 2);   // the block's sides
  CHECK(pendent == 0);  // the slab's ends and underside lie on the bounds, the block's bottom is buried
  CHECK(floor_len == doctest::Approx(4.0f - 0.5f).epsilon(0.02));
  // Points every spacing along a surface, as the thesis would hand-place them.
  const auto pts = surface_grasp_points({floor}, 0.25f);
  REQUIRE(pts.size() == 8);
  CHECK(pts[0].at.x == doctest::Approx(0.125f));
  CHECK(pts[7].at.x == doctest::Approx(1.875f));
}

TEST_CASE("planner grasp surfaces: a surface-only walk plans, holds points on its surface and repeats per seed") {
  const Scenario s = surface_walk(3.0f);
  for (uint32_t seed : {1u, 2u}) {
    const Params p = quick(seed);
    auto r = plan(s, p);
    REQUIRE(r);
    REQUIRE(r->stats.success);
    check_plan(s, p, *r);
    check_on_surfaces(*r, s.surfaces);
    CHECK(r->stats.surface_grasps >= 6);
    CHECK(r->surfaces.size() == 1);
    // Only held points are kept, and some lie off the 0.25 m grid the thesis file would use.
    std::set<int> held;
    for (const PlanState& st : r->states)
      for (int g : st.grasp) if (g >= 0) held.insert(g);
    CHECK(held.size() == r->grasps.size());
    int off_grid = 0;
    for (const GraspPoint& g : r->grasps) off_grid += std::fabs(g.at.x / 0.25f - std::round(g.at.x / 0.25f)) > 0.05f;
    CHECK(off_grid > 0);
    auto again = plan(s, p);
    REQUIRE(again);
    REQUIRE(again->states.size() == r->states.size());
    for (size_t i = 0; i < r->states.size(); ++i) {
      CHECK(again->states[i].pose.q == r->states[i].pose.q);
      CHECK(again->states[i].grasp == r->states[i].grasp);
    }
    REQUIRE(again->grasps.size() == r->grasps.size());
    for (size_t g = 0; g < r->grasps.size(); ++g) CHECK(again->grasps[g].at == r->grasps[g].at);
  }
}

TEST_CASE("planner grasp surfaces: swinging along one continuous bar, and every edge a surface") {
  Scenario bar = bars(1);
  bar.bounds.z = 4.0f;
  bar.obstacles = {box(-1.0f, -0.3f, 4.0f, 0.0f), box(-0.03f, 2.57f, 3.3f, 2.63f)};
  bar.grasps.clear();
  bar.surfaces.push_back({{3.3f, 2.57f}, {-0.03f, 2.57f}, GraspType::kPendent});
  bar.start = {0.013f, 2.57f};
  bar.goal = {2.6f, 1.5f};
  const Params p = quick(3);
  auto r = plan(bar, p);
  REQUIRE(r);
  REQUIRE(r->stats.success);
  check_plan(bar, p, *r);
  check_on_surfaces(*r, bar.surfaces);
  // The start hand takes the surface point nearest the start (1 cm grid from x = -0.03).
  const int g0 = r->states.front().grasp[kHandA];
  REQUIRE(g0 >= 0);
  CHECK(r->grasps[size_t(g0)].at.x == doctest::Approx(0.01f));
  for (const PlanState& st : r->states) CHECK(st.mode == Mode::kSwinging);
  CHECK(r->stats.regrasps >= 4);

  Scenario edges = flat_walk(3.0f);
  edges.grasps.clear();
  edges.edge_surfaces = true;
  auto e = plan(edges, quick(1));
  REQUIRE(e);
  REQUIRE(e->stats.success);
  check_plan(edges, quick(1), *e);
  check_on_surfaces(*e, generate_surfaces(edges));
  CHECK(e->stats.surface_grasps > 0);
}

TEST_CASE("planner grasp surfaces: bad surfaces are refused with a one-line reason") {
  const Params p;
  auto msg = [&](const GraspSurface& g) {
    Scenario s = surface_walk(3.0f);
    s.surfaces.push_back(g);
    auto r = validate(s, p);
    REQUIRE(!r);
    CHECK(r.error().message.find('\n') == std::string::npos);
    CHECK(r.error().message.rfind("grasp surface 1: ", 0) == 0);
    return r.error().message;
  };
  CHECK(msg({{1.0f, 0.0f}, {1.005f, 0.0f}}).find("zero length") != std::string::npos);
  CHECK(msg({{1.0f, 0.0f}, {9.0f, 0.0f}}).find("not inside the bounds") != std::string::npos);
  CHECK(msg({{1.0f, 0.0f}, {1.0f, std::nanf("")}}).find("not inside the bounds") != std::string::npos);
  CHECK(msg({{0.5f, 1.0f}, {1.5f, 1.0f}}).find("m from every obstacle") != std::string::npos);  // in the air
  CHECK(msg({{1.5f, 0.0f}, {0.5f, 0.0f}}).find("inside obstacle 0 (swap from and to?)") != std::string::npos);
  CHECK(validate(surface_walk(3.0f), p).ok());
}
