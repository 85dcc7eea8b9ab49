// The plan on the 3D humanoid (sagittal plane), statistics as JSON, and the scenario as meshes.
#include <cmath>
#include <nlohmann/json.hpp>

#include <glm/gtc/quaternion.hpp>

#include "anima/bake/planner_scenario.h"
#include "anima/core/pose.h"

namespace anima::bake {

using planner::Points;

std::string plan_stats_json(const planner::Scenario& s, const planner::Params& p,
                            const planner::PlanStats& st) {
  nlohmann::ordered_json j;
  j["scenario"] = s.name;
  j["seed"] = p.seed;
  j["success"] = st.success;
  if (!st.success) j["failure"] = st.failure;
  j["wall_seconds"] = st.wall_seconds;
  j["budget_seconds"] = p.budget_seconds;
  j["poses_raw"] = st.raw_poses;
  j["poses_smoothed"] = st.smoothed_poses;
  j["backtracks"] = st.backtracks;
  j["random_walks"] = st.random_walks;
  j["mode_transitions"] = st.mode_transitions;
  j["regrasps"] = st.regrasps;
  j["turnarounds"] = st.turnarounds;
  j["resteps"] = st.resteps;
  j["canned"] = st.canned;
  j["reach_failures"] = st.reach_failures;
  j["chain_reaches"] = st.chain_reaches;
  j["surface_grasps"] = st.surface_grasps;
  j["correction_seconds"] = st.correction_seconds;
  j["iterations"] = st.iterations;
  j["evaluations"] = st.evaluations;
  nlohmann::ordered_json modes;
  for (int m = 0; m < 4; ++m) modes[planner::mode_name(planner::Mode(m))] = st.mode_poses[size_t(m)];
  j["raw_poses_per_mode"] = modes;
  return j.dump();
}

namespace {

struct HumanoidJoints {
  int hips, neck;
  int upper_arm[2], lower_arm[2], hand[2], upper_leg[2], lower_leg[2], foot[2];
};

// The default humanoid's joint names, or the built-in rig's (Arm, ForeArm, UpLeg, Leg).
bool find_joints(const Skeleton& sk, HumanoidJoints& j) {
  auto f = [&](std::initializer_list<std::string> names, int& out) {
    for (const std::string& n : names) {
      if ((out = sk.find(n)) >= 0) return true;
    }
    return false;
  };
  bool ok = f({"Hips"}, j.hips) && f({"Neck"}, j.neck);
  const char* side[2] = {"Left", "Right"};
  for (int s = 0; s < 2 && ok; ++s) {
    const std::string p = side[s];
    ok = f({p + "UpperArm", p + "Arm"}, j.upper_arm[s]) && f({p + "LowerArm", p + "ForeArm"}, j.lower_arm[s]) &&
         f({p + "Hand"}, j.hand[s]) && f({p + "UpperLeg", p + "UpLeg"}, j.upper_leg[s]) &&
         f({p + "LowerLeg", p + "Leg"}, j.lower_leg[s]) && f({p + "Foot"}, j.foot[s]);
  }
  return ok;
}

glm::quat about_x(float a) { return glm::angleAxis(a, glm::vec3(1, 0, 0)); }

}  // namespace

namespace {

// plan_state_to_pose with the pin offset a mean over the limbs weighted by `weight`.
bool pose_pinned(const planner::PlanState& st, const planner::FigureModel& m, const Skeleton& sk,
                 std::span<Transform> out, const std::array<float, planner::kLimbCount>& weight) {
  HumanoidJoints J;
  if (!find_joints(sk, J) || out.size() != size_t(sk.joint_count())) return false;
  const auto rest = sk.rest_pose();
  for (size_t i = 0; i < out.size(); ++i) out[i] = rest[i];
  const Points pts = planner::figure_points(m, st.pose);
  const float s = float(st.pose.facing);
  // Character-local directions: forward +Z (the facing), up +Y.
  auto dir = [&](int a, int b) {
    const glm::vec2 v = pts[size_t(b)] - pts[size_t(a)];
    return glm::normalize(glm::vec3(0.0f, v.y, s * v.x) + glm::vec3(0, 1e-9f, 0));
  };
  auto from_up = [](glm::vec3 d) { return about_x(std::atan2(d.z, d.y)); };
  auto from_down = [](glm::vec3 d) { return about_x(std::atan2(-d.z, -d.y)); };
  const glm::quat yaw = quat_from_yaw(s > 0 ? 0.0f : 3.14159265358979f);
  const glm::quat trunk = from_up(dir(planner::kPelvis, planner::kNeckPt));
  const glm::quat head = from_up(dir(planner::kNeckPt, planner::kHeadTop));
  out[size_t(J.hips)].rotation = yaw * trunk;
  out[size_t(J.neck)].rotation = glm::inverse(trunk) * head;
  const int elbow[2] = {planner::kElbowAPt, planner::kElbowBPt};
  const int hand[2] = {planner::kHandAPt, planner::kHandBPt};
  const int knee[2] = {planner::kKneeAPt, planner::kKneeBPt};
  const int foot[2] = {planner::kFootAPt, planner::kFootBPt};
  for (int side = 0; side < 2; ++side) {
    // Arms rest along +X (left) / -X (right): turn them down first, then into the plane.
    const glm::quat down = glm::angleAxis(side == 0 ? -1.5707963f : 1.5707963f, glm::vec3(0, 0, 1));
    const glm::quat ua = from_down(dir(planner::kNeckPt, elbow[side])) * down;
    const glm::quat fa = from_down(dir(elbow[side], hand[side])) * down;
    out[size_t(J.upper_arm[side])].rotation = glm::inverse(trunk) * ua;
    out[size_t(J.lower_arm[side])].rotation = glm::inverse(ua) * fa;
    const glm::quat th = from_down(dir(planner::kPelvis, knee[side]));
    const glm::quat sh = from_down(dir(knee[side], foot[side]));
    out[size_t(J.upper_leg[side])].rotation = glm::inverse(trunk) * th;
    out[size_t(J.lower_leg[side])].rotation = glm::inverse(th) * sh;
    out[size_t(J.foot[side])].rotation = glm::inverse(sh);  // soles level
  }
  out[size_t(J.hips)].translation = glm::vec3(0.0f, pts[planner::kPelvis].y, pts[planner::kPelvis].x);
  // Pin the grasping extremities: shift by the mean offset between the figure's and the
  // humanoid's contact points (soles: the ankle less its rest height).
  std::vector<Transform> world(out.size());
  std::vector<Transform> rest_world(out.size());
  fk_transforms(sk, out, world);
  fk_transforms(sk, rest, rest_world);
  glm::vec3 offset(0.0f);
  float n = 0;
  for (int l = 0; l < planner::kLimbCount; ++l) {
    if (!(weight[size_t(l)] > 0)) continue;
    const int side = l & 1;
    const bool is_hand = planner::is_hand(l);
    const int joint = is_hand ? J.hand[side] : J.foot[side];
    glm::vec3 h = world[size_t(joint)].translation;
    if (!is_hand) h.y -= rest_world[size_t(joint)].translation.y;
    const glm::vec2 f = pts[size_t(planner::limb_tip(l))];
    offset += weight[size_t(l)] * (glm::vec3(0.0f, f.y, f.x) - glm::vec3(0.0f, h.y, h.z));
    n += weight[size_t(l)];
  }
  if (n > 0) out[size_t(J.hips)].translation += offset / n;
  return true;
}

}  // namespace

bool plan_state_to_pose(const planner::PlanState& st, const planner::FigureModel& m,
                        const Skeleton& sk, std::span<Transform> out) {
  std::array<float, planner::kLimbCount> w{};
  for (int l = 0; l < planner::kLimbCount; ++l) w[size_t(l)] = st.grasp[size_t(l)] >= 0 ? 1.0f : 0.0f;
  return pose_pinned(st, m, sk, out, w);
}

Result<Clip> plan_to_clip(const planner::Plan& plan, const planner::Params& params, const Skeleton& sk,
                          float speed, const std::string& name, float rate, bool spline,
                          const planner::Scenario* world) {
  if (plan.states.empty()) return make_error("plan has no poses");
  const planner::FigureModel m = planner::thesis_figure(params.figure_scale);
  const size_t n = size_t(sk.joint_count());
  const std::vector<planner::PlanState> samples = planner::sample_plan(m, plan, speed, rate, spline, world, params.cell);
  if (samples.size() > size_t(Clip::kMaxFrames)) return make_error("plan too long for one clip");
  // Pin weights: 1 while a limb holds a grasp, fading to 0 (smoothstep) over kFade seconds before
  // it takes and after it releases one, so the pin offset changes smoothly at grasp events.
  constexpr float kFade = 0.25f;
  const size_t count = samples.size();
  std::vector<std::array<float, planner::kLimbCount>> w(count);
  for (int l = 0; l < planner::kLimbCount; ++l) {
    std::vector<float> d(count, 1e9f);
    for (size_t f = 0; f < count; ++f) {
      if (samples[f].grasp[size_t(l)] >= 0) d[f] = 0;
      else if (f > 0) d[f] = d[f - 1] + 1.0f / rate;
    }
    for (size_t f = count; f-- > 1;) d[f - 1] = std::min(d[f - 1], d[f] + 1.0f / rate);
    for (size_t f = 0; f < count; ++f) {
      const float x = std::clamp(1.0f - d[f] / kFade, 0.0f, 1.0f);
      w[f][size_t(l)] = x * x * (3 - 2 * x);
    }
  }
  std::vector<Transform> out(count * n);
  for (size_t f = 0; f < count; ++f) {
    if (!pose_pinned(samples[f], m, sk, std::span<Transform>(out.data() + f * n, n), w[f])) {
      return make_error("the skeleton lacks the humanoid joints (Hips, Spine, ..., RightFoot)");
    }
  }
  return Clip::create(name, rate, int(n), std::move(out));
}

std::vector<uint32_t> triangulate_polygon(const std::vector<glm::vec2>& poly) {
  std::vector<uint32_t> out;
  std::vector<uint32_t> idx(poly.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = uint32_t(i);
  if (planner::signed_area2(poly) < 0) std::reverse(idx.begin(), idx.end());
  auto cross = [](glm::vec2 a, glm::vec2 b, glm::vec2 c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  };
  size_t guard = 0;
  while (idx.size() > 3 && guard++ < poly.size() * poly.size() + 10) {
    bool clipped = false;
    for (size_t i = 0; i < idx.size(); ++i) {
      const uint32_t ia = idx[(i + idx.size() - 1) % idx.size()], ib = idx[i], ic = idx[(i + 1) % idx.size()];
      const glm::vec2 a = poly[ia], b = poly[ib], c = poly[ic];
      if (cross(a, b, c) <= 0) continue;
      bool inside = false;
      for (uint32_t o : idx) {
        if (o == ia || o == ib || o == ic) continue;
        const glm::vec2 p = poly[o];
        if (cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0) inside = true;
      }
      if (inside) continue;
      out.insert(out.end(), {ia, ib, ic});
      idx.erase(idx.begin() + long(i));
      clipped = true;
      break;
    }
    if (!clipped) break;  // degenerate remainder: leave it out
  }
  if (idx.size() == 3) out.insert(out.end(), {idx[0], idx[1], idx[2]});
  return out;
}

namespace {

void add_quad(PlannerMesh& m, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 n) {
  const uint32_t base = uint32_t(m.positions.size());
  for (const glm::vec3& p : {a, b, c, d}) m.positions.push_back(p), m.normals.push_back(n);
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

}  // namespace

PlannerMesh scenario_obstacle_mesh(const planner::Scenario& s, float width) {
  PlannerMesh m;
  const float hw = 0.5f * width;
  auto w = [](glm::vec2 p, float x) { return glm::vec3(x, p.y, p.x); };
  for (const auto& poly : s.obstacles) {
    const std::vector<uint32_t> tri = triangulate_polygon(poly);
    for (int side = 0; side < 2; ++side) {
      const float x = side ? hw : -hw;
      const uint32_t base = uint32_t(m.positions.size());
      for (const glm::vec2& p : poly) m.positions.push_back(w(p, x)), m.normals.push_back({side ? 1.0f : -1.0f, 0, 0});
      for (size_t t = 0; t + 2 < tri.size(); t += 3) {
        // Triangles wind counter-clockwise in (x, y) = (Z, Y), which faces -X; flip for +X.
        if (side) m.indices.insert(m.indices.end(), {base + tri[t], base + tri[t + 1], base + tri[t + 2]});
        else m.indices.insert(m.indices.end(), {base + tri[t], base + tri[t + 2], base + tri[t + 1]});
      }
    }
    const float o = planner::signed_area2(poly) >= 0 ? 1.0f : -1.0f;
    for (size_t i = 0; i < poly.size(); ++i) {
      const glm::vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
      const glm::vec2 t = glm::normalize(b - a);
      const glm::vec2 n2 = o * glm::vec2(t.y, -t.x);
      add_quad(m, w(a, -hw), w(b, -hw), w(b, hw), w(a, hw), glm::vec3(0.0f, n2.y, n2.x));
    }
  }
  return m;
}

PlannerMesh scenario_grasp_mesh(const std::vector<planner::GraspPoint>& grasps, float size) {
  PlannerMesh m;
  const float h = 0.5f * size;
  for (const planner::GraspPoint& g : grasps) {
    const glm::vec3 c(0.0f, g.at.y, g.at.x);
    const glm::vec3 e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int ax = 0; ax < 3; ++ax) {
      const glm::vec3 n = e[ax], u = e[(ax + 1) % 3], v = e[(ax + 2) % 3];
      for (float sg : {1.0f, -1.0f}) {
        const glm::vec3 f = c + n * (sg * h);
        if (sg > 0) add_quad(m, f - u * h - v * h, f + u * h - v * h, f + u * h + v * h, f - u * h + v * h, n);
        else add_quad(m, f - u * h - v * h, f - u * h + v * h, f + u * h + v * h, f + u * h - v * h, -n);
      }
    }
  }
  return m;
}

}  // namespace anima::bake
