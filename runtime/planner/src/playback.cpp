// Playback of a plan: key timing, linear (the thesis) and C1 spline sampling, and the measures
// that compare them (docs/planner.md, "Playback").
#include <algorithm>
#include <cmath>

#include "figure_internal.h"

namespace anima::planner {

std::vector<float> keyframe_times(const FigureModel& m, const std::vector<PlanState>& states, float speed) {
  std::vector<float> t(states.size(), 0.0f);
  for (size_t i = 1; i < states.size(); ++i) {
    const Points a = figure_points(m, states[i - 1].pose), b = figure_points(m, states[i].pose);
    float d = 0;
    for (int k = 0; k < kPointCount; ++k) d = std::max(d, glm::length(b[size_t(k)] - a[size_t(k)]));
    t[i] = t[i - 1] + std::max(d / std::max(speed, 1e-3f), 1.0f / 120.0f);
  }
  return t;
}

namespace {

using Q = std::array<float, kDof>;

// A limb holds its grasp through segment (k, k+1) when both keys have it on the same point.
bool held(const std::vector<PlanState>& st, size_t k, int limb) {
  return k + 1 < st.size() && st[k].grasp[size_t(limb)] >= 0 && st[k].grasp[size_t(limb)] == st[k + 1].grasp[size_t(limb)];
}

// The spline over the keys: canonical coordinates (trunk angle unwrapped along each piece of
// constant facing) and one tangent per key and coordinate.
struct Spline {
  std::vector<Q> q, v;
};

Q hermite(const Q& a, const Q& ma, const Q& b, const Q& mb, float span, float u) {
  const float u2 = u * u, u3 = u2 * u;
  const float h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
  Q out{};
  for (int d = 0; d < kDof; ++d) {
    out[size_t(d)] = h00 * a[size_t(d)] + h10 * span * ma[size_t(d)] + h01 * b[size_t(d)] + h11 * span * mb[size_t(d)];
  }
  return out;
}

// Pose at canonical coordinates `q` with key k's facing; every limb held through segment k put
// back on its grasp by the 2-link IK. False when an IK fails (the tip would leave its grasp).
bool pose_at(const FigureModel& m, const Plan& plan, size_t k, const Q& q, bool clamp, PlanState& s) {
  const auto& st = plan.states;
  s = st[k];
  s.pose.q = q;
  s.pose.q[2] = wrap_angle(q[2]);
  if (clamp) {
    for (int j = 0; j < kJointCount; ++j) s.pose.q[size_t(3 + j)] = std::clamp(q[size_t(3 + j)], m.min[size_t(j)], m.max[size_t(j)]);
  }
  // A spline may carry a limb's base (hip or shoulder) a little past the limb's reach of its
  // grasp where the keys have it nearly straight: move the pelvis back by the excess.
  for (int iter = 0; iter < 3; ++iter) {
    const Points pts = figure_points(m, s.pose);
    glm::vec2 push(0.0f);
    for (int l = 0; l < kLimbCount; ++l) {
      if (!held(st, k, l) || size_t(st[k].grasp[size_t(l)]) >= plan.grasps.size()) continue;
      const glm::vec2 d = plan.grasps[size_t(st[k].grasp[size_t(l)])].at - pts[size_t(limb_base(l))];
      const float reach = m.length[size_t(proximal_link(l))] + m.length[size_t(distal_link(l))] - 1e-4f;
      const float len = glm::length(d);
      if (len > reach) push += d * ((len - reach) / len);
    }
    if (push == glm::vec2(0.0f)) break;
    s.pose.q[0] += push.x;
    s.pose.q[1] += push.y;
  }
  bool ok = true;
  for (int l = 0; l < kLimbCount; ++l) {
    if (!held(st, k, l)) {
      s.grasp[size_t(l)] = -1;
      continue;
    }
    const size_t g = size_t(st[k].grasp[size_t(l)]);
    if (g < plan.grasps.size() && !solve_limb_ik(m, s.pose, l, plan.grasps[g].at)) ok = false;
  }
  return ok;
}

// Catmull-Rom tangents over non-uniform key times (the derivative of the parabola through three
// keys), zero at the plan's ends and on both sides of a facing change (a mirror turn-around is a
// jump). Where a limb takes or releases a grasp at key k, its two joints get the rate that the IK
// gives them on the held side, so the tip arrives at and leaves its grasp at rest and the
// velocity of every point is continuous across grasp events too.
Spline build_spline(const FigureModel& m, const Plan& plan, const std::vector<float>& t) {
  const auto& st = plan.states;
  const size_t n = st.size();
  Spline sp;
  sp.q.resize(n);
  sp.v.assign(n, Q{});
  for (size_t i = 0; i < n; ++i) {
    sp.q[i] = st[i].pose.q;
    if (i > 0 && st[i].pose.facing == st[i - 1].pose.facing) sp.q[i][2] = sp.q[i - 1][2] + wrap_angle(st[i].pose.q[2] - sp.q[i - 1][2]);
  }
  for (size_t i = 1; i + 1 < n; ++i) {
    if (st[i - 1].pose.facing != st[i].pose.facing || st[i].pose.facing != st[i + 1].pose.facing) continue;
    const float h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    if (!(h0 > 0) || !(h1 > 0)) continue;
    for (int d = 0; d < kDof; ++d) {
      const float d0 = (sp.q[i][size_t(d)] - sp.q[i - 1][size_t(d)]) / h0;
      const float d1 = (sp.q[i + 1][size_t(d)] - sp.q[i][size_t(d)]) / h1;
      sp.v[i][size_t(d)] = (h1 * d0 + h0 * d1) / (h0 + h1);
    }
  }
  // Joint limits: where a joint's cubic would leave its range inside a segment, both end tangents
  // of that joint are halved (up to five times, then zeroed: a cubic with zero end tangents stays
  // between its keys), so the limits are kept without clamping kinks.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t k = 0; k + 1 < n; ++k) {
      const float span = t[k + 1] - t[k];
      for (int j = 0; j < kJointCount; ++j) {
        const size_t d = size_t(3 + j);
        for (int tries = 0; tries < 6; ++tries) {
          bool out = false;
          for (int i = 1; i < 16 && !out; ++i) {
            const float u = float(i) / 16.0f, u2 = u * u, u3 = u2 * u;
            const float x = (2 * u3 - 3 * u2 + 1) * sp.q[k][d] + (u3 - 2 * u2 + u) * span * sp.v[k][d] +
                            (-2 * u3 + 3 * u2) * sp.q[k + 1][d] + (u3 - u2) * span * sp.v[k + 1][d];
            out = x < m.min[size_t(j)] - 1e-6f || x > m.max[size_t(j)] + 1e-6f;
          }
          if (!out) break;
          const float f = tries < 5 ? 0.5f : 0.0f;
          sp.v[k][d] *= f;
          sp.v[k + 1][d] *= f;
        }
      }
    }
  }
  // Grasp events: the held side's IK rate for the limb's joints (pelvis and trunk tangents are
  // not overridden, so the held side's motion is known here).
  for (size_t i = 0; i < n; ++i) {
    for (int l = 0; l < kLimbCount; ++l) {
      const bool lo = i > 0 && held(st, i - 1, l), hi = held(st, i, l);
      if (lo == hi) continue;
      const size_t k = hi ? i : i - 1;  // the held segment
      const float span = t[k + 1] - t[k];
      if (!(span > 0)) continue;
      const float eps = 1e-3f;
      PlanState at, near;
      const Q qa = hermite(sp.q[k], sp.v[k], sp.q[k + 1], sp.v[k + 1], span, hi ? 0.0f : 1.0f);
      const Q qb = hermite(sp.q[k], sp.v[k], sp.q[k + 1], sp.v[k + 1], span, hi ? eps : 1.0f - eps);
      if (!pose_at(m, plan, k, qa, false, at) || !pose_at(m, plan, k, qb, false, near)) continue;
      const float dt = (hi ? eps : -eps) * span;
      for (int j : {base_joint(l), middle_joint(l)}) {
        sp.v[i][size_t(3 + j)] = (near.pose.q[size_t(3 + j)] - at.pose.q[size_t(3 + j)]) / dt;
      }
    }
  }
  return sp;
}

// Samples whose links enter an occupied cell (figure_collides), the tips touching the grasps held
// in the sample's stretch of constant grasps or in the stretches before and after it (a tip that
// arrives at or leaves a grasp) being exempt.
std::vector<uint8_t> sample_collisions(const WorldMap& map, const FigureModel& m, const Plan& plan,
                                       const std::vector<PlanState>& samples) {
  std::vector<uint8_t> out(samples.size(), 0);
  size_t prev = 0;  // first sample of the previous stretch
  for (size_t a = 0; a < samples.size();) {
    size_t b = a;
    while (b < samples.size() && samples[b].grasp == samples[a].grasp) ++b;
    glm::vec2 hold[3 * kLimbCount];
    int n = 0;
    for (size_t e : {prev, a, b < samples.size() ? b : a}) {
      for (int l = 0; l < kLimbCount; ++l) {
        const int g = samples[e].grasp[size_t(l)];
        if (g >= 0 && size_t(g) < plan.grasps.size()) hold[n++] = plan.grasps[size_t(g)].at;
      }
    }
    for (size_t i = a; i < b; ++i) out[i] = figure_collides(map, figure_points(m, samples[i].pose), hold, n) ? 1 : 0;
    prev = a;
    a = b;
  }
  return out;
}

}  // namespace

std::vector<PlanState> sample_plan(const FigureModel& m, const Plan& plan, float speed, float rate, bool spline,
                                   const Scenario* world, float cell, int* fallback_segments) {
  std::vector<PlanState> out;
  if (fallback_segments) *fallback_segments = 0;
  const auto& st = plan.states;
  if (st.empty() || !(rate > 0) || !(speed > 0)) return out;
  const std::vector<float> t = keyframe_times(m, st, speed);
  if (!std::isfinite(t.back() * rate) || t.back() * rate > 1e7f) return out;
  const int frames = std::max(1, int(std::ceil(t.back() * rate)) + 1);
  Spline sp;
  if (spline) sp = build_spline(m, plan, t);
  WorldMap map;
  if (world && spline) map.build(*world, cell);
  // Per frame: its segment k and parameter u.
  std::vector<size_t> seg(static_cast<size_t>(frames));
  std::vector<float> par(static_cast<size_t>(frames));
  size_t k = 0;
  for (int f = 0; f < frames; ++f) {
    const float time = std::min(t.back(), float(f) / rate);
    while (k + 1 < t.size() && t[k + 1] < time) ++k;
    const size_t k1 = std::min(k + 1, t.size() - 1);
    const float span = t[k1] - t[k];
    seg[size_t(f)] = k;
    par[size_t(f)] = span > 0 ? std::clamp((time - t[k]) / span, 0.0f, 1.0f) : 0.0f;
  }
  auto linear = [&](size_t k, float u, PlanState& s) {
    const size_t k1 = std::min(k + 1, st.size() - 1);
    Q q{};
    for (int d = 0; d < kDof; ++d) q[size_t(d)] = st[k].pose.q[size_t(d)] + (st[k1].pose.q[size_t(d)] - st[k].pose.q[size_t(d)]) * u;
    q[2] = st[k].pose.q[2] + wrap_angle(st[k1].pose.q[2] - st[k].pose.q[2]) * u;
    pose_at(m, plan, k, q, false, s);
  };
  out.resize(size_t(frames));
  std::vector<uint8_t> bad(st.size(), 0);
  for (int f = 0; f < frames; ++f) {
    const size_t k = seg[size_t(f)], k1 = std::min(k + 1, st.size() - 1);
    PlanState& s = out[size_t(f)];
    if (!spline || k1 == k || st[k].pose.facing != st[k1].pose.facing) {
      linear(k, par[size_t(f)], s);
      continue;
    }
    const Q q = hermite(sp.q[k], sp.v[k], sp.q[k1], sp.v[k1], t[k1] - t[k], par[size_t(f)]);
    if (!pose_at(m, plan, k, q, true, s)) bad[k] = 1;
  }
  if (world && spline) {
    // Collisions the linear playback has as well (the plan's own contacts) do not count.
    std::vector<PlanState> lin(out.size());
    for (int f = 0; f < frames; ++f) linear(seg[size_t(f)], par[size_t(f)], lin[size_t(f)]);
    const std::vector<uint8_t> hit = sample_collisions(map, m, plan, out), hit_lin = sample_collisions(map, m, plan, lin);
    std::vector<int> excess(st.size(), 0);
    for (int f = 0; f < frames; ++f) excess[seg[size_t(f)]] += int(hit[size_t(f)]) - int(hit_lin[size_t(f)]);
    for (size_t e = 0; e < st.size(); ++e) {
      if (excess[e] > 0) bad[e] = 1;
    }
  }
  // A segment where a spline sample loses a grasp or collides is played linearly instead.
  for (int f = 0; f < frames; ++f) {
    if (bad[seg[size_t(f)]]) linear(seg[size_t(f)], par[size_t(f)], out[size_t(f)]);
  }
  if (fallback_segments) *fallback_segments = int(std::count(bad.begin(), bad.end(), uint8_t(1)));
  return out;
}

float max_velocity_jump(const FigureModel& m, const std::vector<PlanState>& samples, float rate) {
  return playback_metrics(m, Plan{}, samples, rate).max_velocity_jump;
}

PlaybackMetrics playback_metrics(const FigureModel& m, const Plan& plan, const std::vector<PlanState>& samples,
                                 float rate, const Scenario* world, float cell) {
  PlaybackMetrics r;
  std::vector<Points> pts(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) pts[i] = figure_points(m, samples[i].pose);
  auto same = [&](size_t a, size_t b) { return samples[a].pose.facing == samples[b].pose.facing; };
  double jerk = 0;
  long long jerk_n = 0;
  for (size_t i = 1; i + 1 < samples.size(); ++i) {
    if (!same(i - 1, i) || !same(i, i + 1)) continue;
    for (int p = 0; p < kPointCount; ++p) {
      const glm::vec2 a = pts[i - 1][size_t(p)], b = pts[i][size_t(p)], c = pts[i + 1][size_t(p)];
      r.max_velocity_jump = std::max(r.max_velocity_jump, glm::length((c - b) - (b - a)) * rate);
    }
    if (i + 2 < samples.size() && same(i + 1, i + 2)) {
      for (int p = 0; p < kPointCount; ++p) {
        const glm::vec2 d = pts[i + 2][size_t(p)] - 3.0f * pts[i + 1][size_t(p)] + 3.0f * pts[i][size_t(p)] - pts[i - 1][size_t(p)];
        jerk += double(glm::length(d)) * double(rate) * double(rate) * double(rate);
        ++jerk_n;
      }
    }
  }
  r.mean_jerk = jerk_n ? float(jerk / double(jerk_n)) : 0.0f;
  for (size_t i = 0; i < samples.size(); ++i) {
    for (int l = 0; l < kLimbCount; ++l) {
      const int g = samples[i].grasp[size_t(l)];
      if (g < 0 || size_t(g) >= plan.grasps.size()) continue;
      r.grasp_drift = std::max(r.grasp_drift, glm::length(pts[i][size_t(limb_tip(l))] - plan.grasps[size_t(g)].at));
    }
  }
  if (world) {
    WorldMap map;
    map.build(*world, cell);
    const std::vector<uint8_t> hit = sample_collisions(map, m, plan, samples);
    r.collisions = int(std::count(hit.begin(), hit.end(), uint8_t(1)));
  }
  return r;
}

}  // namespace anima::planner
