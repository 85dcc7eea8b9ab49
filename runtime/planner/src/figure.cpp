// The planar figure: link lengths and joint limits of Kalisiak's Fig. 3.4/3.5, forward
// kinematics from the canonical configuration, the centre of mass.
#include <cmath>

#include "anima/planner/planner.h"
#include "figure_internal.h"

namespace anima::planner {

namespace {
constexpr float kDeg = 3.14159265358979f / 180.0f;
}

FigureModel thesis_figure(float scale) {
  FigureModel m;
  m.scale = scale;
  const float len[kLinkCount] = {0.4f, 1.25f, 0.75f, 0.75f, 0.75f, 0.75f, 0.75f, 0.8f, 0.75f, 0.8f};
  for (int i = 0; i < kLinkCount; ++i) m.length[size_t(i)] = len[i] * scale;
  const float mass[kLinkCount] = {0.081f, 0.497f, 0.028f, 0.022f, 0.028f,
                                  0.022f, 0.100f, 0.061f, 0.100f, 0.061f};
  for (int i = 0; i < kLinkCount; ++i) m.mass[size_t(i)] = mass[i];
  // Thesis joints 1..9: neck, shoulders, elbows, hips, knees (degrees).
  const float lo[kJointCount] = {-20, 90, 90, 0, 0, -10, -10, -160, -160};
  const float hi[kJointCount] = {90, 360, 360, 170, 170, 170, 170, 0, 0};
  for (int j = 0; j < kJointCount; ++j) {
    m.min[size_t(j)] = lo[j] * kDeg;
    m.max[size_t(j)] = hi[j] * kDeg;
  }
  return m;
}

int limb_tip(int limb) {
  constexpr int t[kLimbCount] = {kHandAPt, kHandBPt, kFootAPt, kFootBPt};
  return t[limb];
}
int limb_middle(int limb) {
  constexpr int t[kLimbCount] = {kElbowAPt, kElbowBPt, kKneeAPt, kKneeBPt};
  return t[limb];
}
int limb_base(int limb) { return is_hand(limb) ? kNeckPt : kPelvis; }

Angles link_angles(const FigureModel& m, const Pose& p) {
  (void)m;
  const float s = float(p.facing);
  const auto& q = p.q;
  Angles a;
  a[kTrunk] = q[2];
  a[kHead] = q[2] - s * q[3 + kNeck];
  a[kUpperArmA] = q[2] + s * q[3 + kShoulderA];
  a[kForearmA] = a[kUpperArmA] + s * q[3 + kElbowA];
  a[kUpperArmB] = q[2] + s * q[3 + kShoulderB];
  a[kForearmB] = a[kUpperArmB] + s * q[3 + kElbowB];
  const float down = q[2] + 3.14159265358979f;
  a[kThighA] = down + s * q[3 + kHipA];
  a[kShinA] = a[kThighA] + s * q[3 + kKneeA];
  a[kThighB] = down + s * q[3 + kHipB];
  a[kShinB] = a[kThighB] + s * q[3 + kKneeB];
  return a;
}

Points figure_points(const FigureModel& m, const Pose& p) {
  const Angles a = link_angles(m, p);
  auto dir = [&](int link) {
    return glm::vec2(std::cos(a[size_t(link)]), std::sin(a[size_t(link)])) * m.length[size_t(link)];
  };
  Points pt;
  pt[kPelvis] = {p.q[0], p.q[1]};
  pt[kNeckPt] = pt[kPelvis] + dir(kTrunk);
  pt[kHeadTop] = pt[kNeckPt] + dir(kHead);
  pt[kElbowAPt] = pt[kNeckPt] + dir(kUpperArmA);
  pt[kHandAPt] = pt[kElbowAPt] + dir(kForearmA);
  pt[kElbowBPt] = pt[kNeckPt] + dir(kUpperArmB);
  pt[kHandBPt] = pt[kElbowBPt] + dir(kForearmB);
  pt[kKneeAPt] = pt[kPelvis] + dir(kThighA);
  pt[kFootAPt] = pt[kKneeAPt] + dir(kShinA);
  pt[kKneeBPt] = pt[kPelvis] + dir(kThighB);
  pt[kFootBPt] = pt[kKneeBPt] + dir(kShinB);
  return pt;
}

const std::array<std::array<int, 2>, kLinkCount>& link_points() {
  static const std::array<std::array<int, 2>, kLinkCount> lp = {{
      {kNeckPt, kHeadTop}, {kPelvis, kNeckPt}, {kNeckPt, kElbowAPt}, {kElbowAPt, kHandAPt},
      {kNeckPt, kElbowBPt}, {kElbowBPt, kHandBPt}, {kPelvis, kKneeAPt}, {kKneeAPt, kFootAPt},
      {kPelvis, kKneeBPt}, {kKneeBPt, kFootBPt}}};
  return lp;
}

glm::vec2 figure_com(const FigureModel& m, const Points& pts) {
  glm::vec2 c(0.0f);
  const auto& lp = link_points();
  for (int l = 0; l < kLinkCount; ++l) {
    c += m.mass[size_t(l)] * 0.5f * (pts[size_t(lp[size_t(l)][0])] + pts[size_t(lp[size_t(l)][1])]);
  }
  return c;
}

// Root frames. With the root at an extremity, the 12-D configuration is (root point, world angle
// of the root's distal link, the nine joints); from_root_frame rebuilds the canonical pose.
RootFrame root_frame(const FigureModel& m, const Pose& p, int root) {
  RootFrame r;
  if (root < 0) {
    r.point = {p.q[0], p.q[1]};
    r.angle = p.q[2];
    return r;
  }
  const Points pts = figure_points(m, p);
  const Angles a = link_angles(m, p);
  r.point = pts[size_t(limb_tip(root))];
  r.angle = a[size_t(distal_link(root))];
  return r;
}

int distal_link(int limb) {
  constexpr int t[kLimbCount] = {kForearmA, kForearmB, kShinA, kShinB};
  return t[limb];
}
int proximal_link(int limb) {
  constexpr int t[kLimbCount] = {kUpperArmA, kUpperArmB, kThighA, kThighB};
  return t[limb];
}
int base_joint(int limb) {
  constexpr int t[kLimbCount] = {kShoulderA, kShoulderB, kHipA, kHipB};
  return t[limb];
}
int middle_joint(int limb) {
  constexpr int t[kLimbCount] = {kElbowA, kElbowB, kKneeA, kKneeB};
  return t[limb];
}

void from_root_frame(const FigureModel& m, Pose& p, int root, const RootFrame& r) {
  if (root < 0) {
    p.q[0] = r.point.x;
    p.q[1] = r.point.y;
    p.q[2] = r.angle;
    return;
  }
  const float s = float(p.facing);
  const float jb = p.q[size_t(3 + base_joint(root))], jm = p.q[size_t(3 + middle_joint(root))];
  const float prox = r.angle - s * jm;
  float trunk;
  if (is_hand(root)) {
    trunk = prox - s * jb;
  } else {
    trunk = prox - 3.14159265358979f - s * jb;
  }
  auto v = [](float ang, float len) { return glm::vec2(std::cos(ang), std::sin(ang)) * len; };
  glm::vec2 base = r.point - v(r.angle, m.length[size_t(distal_link(root))]) -
                   v(prox, m.length[size_t(proximal_link(root))]);
  if (is_hand(root)) base -= v(trunk, m.length[kTrunk]);  // neck -> pelvis
  p.q[0] = base.x;
  p.q[1] = base.y;
  p.q[2] = wrap_angle(trunk);
}

float wrap_angle(float a) {
  constexpr float kTwoPi = 6.28318530717959f;
  a = std::fmod(a, kTwoPi);
  if (a > 3.14159265358979f) a -= kTwoPi;
  if (a <= -3.14159265358979f) a += kTwoPi;
  return a;
}

// Brings a joint angle into its limit range's window (shoulders live in [90°, 450°)).
float normalise_joint(const FigureModel& m, int joint, float a) {
  constexpr float kTwoPi = 6.28318530717959f;
  const float lo = m.min[size_t(joint)];
  a = std::fmod(a - lo, kTwoPi);
  if (a < 0) a += kTwoPi;
  a += lo;
  // Just below the window's lower edge reads better as a small negative overshoot.
  if (a > m.max[size_t(joint)] && a - kTwoPi > lo - 0.5f * (kTwoPi - (m.max[size_t(joint)] - lo)))
    a -= kTwoPi;
  return a;
}

bool within_limits(const FigureModel& m, int joint, float a) {
  return a >= m.min[size_t(joint)] - 1e-4f && a <= m.max[size_t(joint)] + 1e-4f;
}

bool solve_limb_ik(const FigureModel& m, Pose& p, int limb, glm::vec2 target) {
  const Points pts = figure_points(m, p);
  const Angles ang = link_angles(m, p);
  const glm::vec2 base = pts[size_t(limb_base(limb))];
  const float a = m.length[size_t(proximal_link(limb))], b = m.length[size_t(distal_link(limb))];
  const glm::vec2 d = target - base;
  const float dist = glm::length(d);
  if (dist > a + b - 1e-5f || dist < std::fabs(a - b) + 1e-5f) return false;
  const float s = float(p.facing);
  const float cos_inner = std::clamp((a * a + b * b - dist * dist) / (2 * a * b), -1.0f, 1.0f);
  const float bend = 3.14159265358979f - std::acos(cos_inner);  // |relative angle|
  // Elbows flex positive (0..170°), knees negative (-160..0°).
  const float rel = is_hand(limb) ? bend : -bend;
  const float cos_beta = std::clamp((a * a + dist * dist - b * b) / (2 * a * dist), -1.0f, 1.0f);
  const float beta = std::acos(cos_beta);
  const float line = std::atan2(d.y, d.x);
  const float sgn = rel >= 0 ? 1.0f : -1.0f;
  const float prox = line - s * sgn * beta;
  const float trunk_ext = is_hand(limb) ? ang[kTrunk] : ang[kTrunk] + 3.14159265358979f;
  const int bj = base_joint(limb), mj = middle_joint(limb);
  const float jb = normalise_joint(m, bj, s * (prox - trunk_ext));
  if (!within_limits(m, bj, jb) || !within_limits(m, mj, rel)) return false;
  p.q[size_t(3 + bj)] = jb;
  p.q[size_t(3 + mj)] = rel;
  return true;
}

bool solve_chain_ik(const FigureModel& m, Pose& p, int root, int limb, glm::vec2 target,
                    const std::array<int16_t, kLimbCount>& held, const glm::vec2* hold_at, int iterations,
                    float damping) {
  if (root < 0 || root == limb) return false;
  const RootFrame r0 = root_frame(m, p, root);
  // The chain's variables: the root link's world angle, the root limb's two joints, the moving
  // limb's two joints (with both on the same girdle the root's base joint turns the trunk).
  const int joint[4] = {middle_joint(root), base_joint(root), base_joint(limb), middle_joint(limb)};
  std::array<float, 5> v{r0.angle, p.q[size_t(3 + joint[0])], p.q[size_t(3 + joint[1])],
                         p.q[size_t(3 + joint[2])], p.q[size_t(3 + joint[3])]};
  Pose work = p;
  auto apply = [&](const std::array<float, 5>& x) {
    for (int k = 0; k < 4; ++k) work.q[size_t(3 + joint[k])] = x[size_t(k + 1)];
    from_root_frame(m, work, root, {r0.point, x[0]});
    return figure_points(m, work)[size_t(limb_tip(limb))];
  };
  const float tol = 1e-3f * m.scale, eps = 1e-3f, max_step = 0.15f;
  for (int it = 0; it < iterations; ++it) {
    const glm::vec2 tip = apply(v);
    const glm::vec2 e = target - tip;
    if (glm::length(e) < tol) break;
    // Numerical 2x5 Jacobian, then dq = J^T (J J^T + λ² I)^-1 e.
    std::array<glm::vec2, 5> J;
    for (size_t k = 0; k < 5; ++k) {
      std::array<float, 5> x = v;
      x[k] += eps;
      J[k] = (apply(x) - tip) / eps;
    }
    float a = damping * damping, b = 0, d = damping * damping;
    for (const glm::vec2& c : J) a += c.x * c.x, b += c.x * c.y, d += c.y * c.y;
    const float det = a * d - b * b;
    if (!(std::fabs(det) > 1e-12f)) return false;
    const glm::vec2 w((d * e.x - b * e.y) / det, (a * e.y - b * e.x) / det);
    std::array<float, 5> dq;
    float big = 0;
    for (size_t k = 0; k < 5; ++k) dq[k] = glm::dot(J[k], w), big = std::max(big, std::fabs(dq[k]));
    const float scale = big > max_step ? max_step / big : 1.0f;
    for (size_t k = 0; k < 5; ++k) v[k] += dq[k] * scale;
    for (int k = 0; k < 4; ++k) {
      v[size_t(k + 1)] = std::clamp(v[size_t(k + 1)], m.min[size_t(joint[k])], m.max[size_t(joint[k])]);
    }
  }
  apply(v);
  // Exact on the target within the limits, then the other held grasps back on their points.
  if (!solve_limb_ik(m, work, limb, target)) return false;
  for (int l = 0; l < kLimbCount; ++l) {
    if (l == root || l == limb || held[size_t(l)] < 0) continue;
    if (!solve_limb_ik(m, work, l, hold_at[l])) return false;
  }
  if (glm::length(figure_points(m, work)[size_t(limb_tip(root))] - r0.point) > 10 * tol) return false;
  p = work;
  return true;
}

Pose standing_pose(const FigureModel& m, glm::vec2 feet, int facing) {
  Pose p;
  p.facing = facing;
  p.q[2] = 3.14159265358979f / 2;
  p.q[3 + kShoulderA] = p.q[3 + kShoulderB] = 180 * kDeg;
  p.q[3 + kElbowA] = p.q[3 + kElbowB] = 15 * kDeg;
  p.q[3 + kHipA] = p.q[3 + kHipB] = 0;
  p.q[3 + kKneeA] = p.q[3 + kKneeB] = -5 * kDeg;
  p.q[0] = feet.x;
  p.q[1] = 0;
  const Points pts = figure_points(m, p);
  p.q[0] += feet.x - pts[kFootAPt].x;
  p.q[1] += feet.y - pts[kFootAPt].y;
  return p;
}

Pose hanging_pose(const FigureModel& m, glm::vec2 hands, int facing) {
  Pose p;
  p.facing = facing;
  p.q[2] = 3.14159265358979f / 2;
  p.q[3 + kShoulderA] = p.q[3 + kShoulderB] = 355 * kDeg;
  p.q[3 + kElbowA] = p.q[3 + kElbowB] = 5 * kDeg;
  p.q[3 + kHipA] = p.q[3 + kHipB] = 5 * kDeg;
  p.q[3 + kKneeA] = p.q[3 + kKneeB] = -10 * kDeg;
  const Points pts = figure_points(m, p);
  p.q[0] += hands.x - pts[kHandAPt].x;
  p.q[1] += hands.y - pts[kHandAPt].y;
  return p;
}

void mirror_pose(const FigureModel& m, Pose& p, glm::vec2 about) {
  (void)m;
  p.facing = -p.facing;
  p.q[0] = 2 * about.x - p.q[0];
  p.q[2] = wrap_angle(3.14159265358979f - p.q[2]);
}

}  // namespace anima::planner
