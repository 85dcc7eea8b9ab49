#include "anima/constraints/pose_solver.h"

#include <algorithm>
#include <cmath>

#include "anima/character/frame.h"
#include "anima/core/pose.h"
#include "rotation.h"

namespace anima::constraints {
namespace {

bool finite3(const glm::vec3& v) { return std::isfinite(v.x + v.y + v.z); }

// exp of a rotation vector.
glm::quat quat_exp(const glm::vec3& v) {
  const float angle = glm::length(v);
  if (angle < 1e-8f) return glm::normalize(glm::quat(1.0f, 0.5f * v.x, 0.5f * v.y, 0.5f * v.z));
  const float s = std::sin(0.5f * angle) / angle;
  return glm::quat(std::cos(0.5f * angle), s * v.x, s * v.y, s * v.z);
}
// log of a unit quaternion (shortest arc), a rotation vector.
glm::vec3 quat_log(glm::quat q) {
  if (q.w < 0.0f) q = -q;
  const glm::vec3 v(q.x, q.y, q.z);
  const float s = glm::length(v);
  if (s < 1e-8f) return 2.0f * v;
  return (2.0f * std::atan2(s, q.w) / s) * v;
}

// Signed distance of p (a ball of radius r) from a shape, and the outward normal there.
float shape_distance(const Shape& sh, const glm::vec3& p, float r, glm::vec3& normal) {
  switch (sh.kind) {
    case ShapeKind::kPlane: {
      normal = safe_normalize(sh.b);
      if (glm::dot(normal, normal) == 0.0f) normal = {0.0f, 1.0f, 0.0f};
      return glm::dot(normal, p - sh.a) - r;
    }
    case ShapeKind::kCapsule: {
      const glm::vec3 ab = sh.b - sh.a;
      const float len2 = glm::dot(ab, ab);
      const float t = len2 > 0.0f ? std::clamp(glm::dot(p - sh.a, ab) / len2, 0.0f, 1.0f) : 0.0f;
      const glm::vec3 d = p - (sh.a + t * ab);
      const float len = glm::length(d);
      normal = len > 1e-9f ? d / len : glm::vec3(1.0f, 0.0f, 0.0f);
      return len - sh.radius - r;
    }
    case ShapeKind::kCylinder: {
      const glm::vec3 ab = sh.b - sh.a;
      const float len = glm::length(ab);
      const glm::vec3 axis = len > 0.0f ? ab / len : glm::vec3(0.0f, 1.0f, 0.0f);
      const float h = glm::dot(p - sh.a, axis);
      const glm::vec3 radial = p - sh.a - h * axis;
      const float rl = glm::length(radial);
      const float side = rl - sh.radius - r;
      const float cap = std::max(-h, h - len) - r;  // outside a cap when > 0
      if (cap > 0.0f && side > 0.0f) {  // beyond the rim: the distance to the rim circle
        const glm::vec3 rim = sh.a + (h < 0.0f ? 0.0f : len) * axis +
                              (rl > 1e-9f ? radial / rl : glm::vec3(0.0f)) * sh.radius;
        const glm::vec3 d = p - rim;
        const float dl = glm::length(d);
        normal = dl > 1e-9f ? d / dl : axis;
        return dl - r;
      }
      if (side >= cap) {
        normal = rl > 1e-9f ? radial / rl : glm::vec3(1.0f, 0.0f, 0.0f);
        return side;
      }
      normal = h < 0.0f ? -axis : axis;
      return cap;
    }
  }
  normal = {0.0f, 1.0f, 0.0f};
  return 0.0f;
}

}  // namespace

Result<PoseSolver> PoseSolver::create(const Skeleton& skeleton, const SolverParams& params) {
  const int n = skeleton.joint_count();
  if (n < 1) return make_error("pose solver: empty skeleton");
  PoseSolver s;
  s.skeleton_ = &skeleton;
  s.params_ = params;
  s.n_ = n;
  s.dofs_ = 3 * n + 3;
  s.ancestor_.assign(static_cast<size_t>(n) * n, 0);
  const auto parents = skeleton.parents();
  std::vector<int> descendants(n, 0);
  for (int j = 0; j < n; ++j) {
    for (int a = j; a >= 0; a = parents[a]) {
      s.ancestor_[static_cast<size_t>(a) * n + j] = 1;
      if (a != j) ++descendants[a];
    }
  }
  s.weight_.resize(n);
  for (int j = 0; j < n; ++j) {
    const float size = 1.0f + static_cast<float>(descendants[j]);
    s.weight_[j] = size * size;
  }
  s.model_.resize(n);
  s.mu_.resize(n);
  s.jac_.assign(static_cast<size_t>(kMaxRows) * s.dofs_, 0.0f);
  s.delta_.assign(s.dofs_, 0.0f);
  s.offset_.assign(s.dofs_, 0.0f);
  return s;
}

void PoseSolver::reset() { anchored_.fill(false); }

// Jacobian rows of a model-space point carried by `joint`: three rows (x, y, z), or one row
// (direction · point) when `direction` is given. A rotation increment e at joint a moves it by
// e x (point - p_a) for every a at or above `joint`; the root translation moves it one to one.
void PoseSolver::point_rows(int row, int joint, const glm::vec3& point, const glm::vec3* direction) {
  const int count = direction ? 1 : 3;
  for (int k = 0; k < count; ++k) row_joint_[row + k] = static_cast<int16_t>(joint), row_single_[row + k] = false;
  for (int a = joint; a >= 0; a = skeleton_->parents()[a]) {
    const glm::vec3 r = point - model_[a].translation;
    // Columns: e_x x r = (0, -rz, ry), e_y x r = (rz, 0, -rx), e_z x r = (-ry, rx, 0).
    const glm::vec3 cx(0.0f, -r.z, r.y), cy(r.z, 0.0f, -r.x), cz(-r.y, r.x, 0.0f);
    if (direction) {
      float* j = &jac_[static_cast<size_t>(row) * dofs_ + 3 * a];
      j[0] = glm::dot(*direction, cx), j[1] = glm::dot(*direction, cy), j[2] = glm::dot(*direction, cz);
    } else {
      for (int k = 0; k < 3; ++k) {
        float* j = &jac_[static_cast<size_t>(row + k) * dofs_ + 3 * a];
        j[0] = cx[k], j[1] = cy[k], j[2] = cz[k];
      }
    }
  }
  const int t = 3 * n_;
  if (direction) {
    float* j = &jac_[static_cast<size_t>(row) * dofs_ + t];
    j[0] = direction->x, j[1] = direction->y, j[2] = direction->z;
  } else {
    for (int k = 0; k < 3; ++k) jac_[static_cast<size_t>(row + k) * dofs_ + t + k] = 1.0f;
  }
}

// Builds the rows of every enabled constraint at the current iterate (model_); on the first
// iteration also fixes the blended goals. With final_check, only measures the worst error.
int PoseSolver::build_rows(std::span<const Constraint> cs, bool first, bool final_check) {
  const glm::quat heading_inv = glm::conjugate(heading_);
  const auto to_model = [&](const Constraint& c, const glm::vec3& p) {
    return c.local ? p : heading_inv * (p - origin_);
  };
  int rows = 0;
  worst_error_ = 0.0f;
  const auto add_error = [&](float e) { worst_error_ = std::max(worst_error_, e); };
  for (size_t ci = 0; ci < cs.size(); ++ci) {
    const Constraint& c = cs[ci];
    if (!c.enabled) continue;
    const Transform& m = model_[c.joint];
    const float w = std::clamp(c.weight, 0.0f, 1.0f);
    switch (c.kind) {
      case ConstraintKind::kPosition:
      case ConstraintKind::kFootLock: {
        const glm::vec3 p = transform_point(m, c.offset);
        if (first) {
          glm::vec3 goal;
          if (c.kind == ConstraintKind::kPosition) {
            goal = to_model(c, c.target);
          } else {
            if (!anchored_[ci]) {
              anchor_[ci] = heading_ * p + origin_;  // where the point is on the first frame
              anchored_[ci] = true;
            }
            goal = heading_inv * (anchor_[ci] - origin_);
          }
          goal_[ci] = p + w * (goal - p);
        }
        add_error(glm::length(goal_[ci] - p));
        if (final_check || rows + 3 > kMaxRows) break;
        point_rows(rows, c.joint, p, nullptr);
        const glm::vec3 r = goal_[ci] - p;
        for (int k = 0; k < 3; ++k) rhs_[rows + k] = r[k], row_inequality_[rows + k] = 0;
        rows += 3;
        break;
      }
      case ConstraintKind::kAim: {
        const glm::vec3 axis = safe_normalize(m.rotation * c.offset);
        const glm::vec3 dir = safe_normalize(to_model(c, c.target) - m.translation);
        if (glm::dot(axis, axis) == 0.0f || glm::dot(dir, dir) == 0.0f) break;
        if (first) goal_[ci] = axis;  // the axis in μ, for the blend
        const glm::vec3 want = safe_normalize(goal_[ci] + w * (dir - goal_[ci]));
        add_error(std::acos(std::clamp(glm::dot(axis, want), -1.0f, 1.0f)) * (w > 0.0f ? 1.0f : 0.0f));
        if (final_check || rows + 3 > kMaxRows) break;
        // A rotation increment e at any joint at or above this one turns the axis by e itself:
        // rows (I - a aᵀ) e = the rotation vector from the axis to the wanted direction (exact
        // for the rotation; the target direction's dependence on the joint's position is left to
        // the next iteration).
        const int t = 3 * n_;
        for (int k = 0; k < 3; ++k) {
          row_joint_[rows + k] = static_cast<int16_t>(c.joint), row_single_[rows + k] = false;
          float* j = &jac_[static_cast<size_t>(rows + k) * dofs_ + t];
          j[0] = j[1] = j[2] = 0.0f;  // the root's translation does not turn the axis
        }
        const glm::mat3 proj = glm::mat3(1.0f) - glm::outerProduct(axis, axis);
        for (int a = c.joint; a >= 0; a = skeleton_->parents()[a]) {
          for (int k = 0; k < 3; ++k) {
            float* j = &jac_[static_cast<size_t>(rows + k) * dofs_ + 3 * a];
            j[0] = proj[0][k], j[1] = proj[1][k], j[2] = proj[2][k];
          }
        }
        const glm::vec3 cross = glm::cross(axis, want);
        const float sin_a = glm::length(cross);
        const glm::vec3 r = sin_a > 1e-9f ? (std::atan2(sin_a, glm::dot(axis, want)) / sin_a) * cross
                                          : glm::vec3(0.0f);
        for (int k = 0; k < 3; ++k) rhs_[rows + k] = r[k], row_inequality_[rows + k] = 0;
        rows += 3;
        break;
      }
      case ConstraintKind::kNonPenetration: {
        Shape sh = c.shape;
        if (!c.local) {
          sh.a = heading_inv * (sh.a - origin_);
          sh.b = sh.kind == ShapeKind::kPlane ? heading_inv * sh.b : heading_inv * (sh.b - origin_);
        }
        const int samples = c.child >= 0 ? std::clamp(c.samples, 1, kMaxSamples) : 1;
        for (int s = 0; s < samples; ++s) {
          const float t = samples > 1 ? static_cast<float>(s) / (samples - 1) : 0.0f;
          const glm::vec3 q = c.child >= 0 ? m.translation + t * (model_[c.child].translation - m.translation)
                                           : m.translation;
          glm::vec3 normal;
          const float phi = shape_distance(sh, q, c.radius, normal);
          add_error(std::max(0.0f, -phi));
          const int slot = static_cast<int>(ci) * kMaxSamples + s;
          if (final_check || (phi >= 0.0f && !active_[slot]) || released_[slot] || rows + 1 > kMaxRows) continue;
          active_[slot] = true;
          point_rows(rows, c.joint, q, &normal);
          rhs_[rows] = -phi;
          row_sign_[rows] = 1.0f;  // a lower bound: n . dp >= -phi
          row_inequality_[rows] = static_cast<int8_t>(1 + ci * kMaxSamples + s);
          ++rows;
        }
        break;
      }
      case ConstraintKind::kJointLimit: {
        const int parent = skeleton_->parents()[c.joint];
        const glm::quat pr = parent >= 0 ? model_[parent].rotation : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
        const glm::quat rest = skeleton_->rest_pose()[c.joint].rotation;
        const glm::quat local = glm::conjugate(pr) * m.rotation;
        glm::quat d = glm::conjugate(rest) * local;
        if (d.w < 0.0f) d = -d;
        float angle, limit_violation = 0.0f;
        glm::vec3 axis_model;
        const glm::vec3 ax = safe_normalize(c.axis);
        if (glm::dot(ax, ax) > 0.0f) {  // hinge: the twist about the axis
          angle = 2.0f * std::atan2(glm::dot(glm::vec3(d.x, d.y, d.z), ax), d.w);
          axis_model = m.rotation * ax;
          if (angle > c.max_angle) limit_violation = c.max_angle - angle;
          if (angle < c.min_angle) limit_violation = c.min_angle - angle;
        } else {  // cone: the whole angle
          const glm::vec3 v(d.x, d.y, d.z);
          const float s = glm::length(v);
          angle = 2.0f * std::atan2(s, d.w);
          axis_model = s > 1e-9f ? pr * (rest * (v / s)) : glm::vec3(1.0f, 0.0f, 0.0f);
          if (angle > c.max_angle) limit_violation = c.max_angle - angle;
        }
        add_error(std::fabs(limit_violation));
        const int slot = static_cast<int>(ci) * kMaxSamples;
        if (active_[slot] && limit_violation == 0.0f) {  // held on the boundary it reached
          limit_violation = (angle > 0.5f * (c.min_angle + c.max_angle) ? c.max_angle : c.min_angle) - angle;
        }
        if (final_check || limit_violation == 0.0f || released_[slot] || rows + 1 > kMaxRows) break;
        active_[slot] = true;
        row_joint_[rows] = static_cast<int16_t>(c.joint), row_single_[rows] = true;
        float* tr = &jac_[static_cast<size_t>(rows) * dofs_ + 3 * n_];
        tr[0] = tr[1] = tr[2] = 0.0f;
        float* j = &jac_[static_cast<size_t>(rows) * dofs_ + 3 * c.joint];
        j[0] = axis_model.x, j[1] = axis_model.y, j[2] = axis_model.z;
        rhs_[rows] = limit_violation;
        row_sign_[rows] = angle > 0.5f * (c.min_angle + c.max_angle) ? -1.0f : 1.0f;  // max: upper bound
        row_inequality_[rows] = static_cast<int8_t>(1 + ci * kMaxSamples);
        ++rows;
        break;
      }
    }
  }
  return rows;
}

// (J W⁻¹ Jᵀ + εI) λ = r - J m; Δ = m + W⁻¹ Jᵀ λ. Cholesky in double. A row is nonzero only on
// the joints at or above its joint (or that joint alone) and the root translation, so the
// products walk those chains instead of every column.
bool PoseSolver::solve_kkt(int rows) {
  const auto parents = skeleton_->parents();
  const int t = 3 * n_;
  const float iw_t = 1.0f / params_.root_translation_weight;
  const auto in_chain = [&](int a, int r) {
    return row_single_[r] ? a == row_joint_[r] : ancestor_[static_cast<size_t>(a) * n_ + row_joint_[r]] != 0;
  };
  double trace = 0.0;
  for (int r = 0; r < rows; ++r) {
    const float* jr = &jac_[static_cast<size_t>(r) * dofs_];
    for (int c = 0; c <= r; ++c) {
      const float* jc = &jac_[static_cast<size_t>(c) * dofs_];
      float sum = (jr[t] * jc[t] + jr[t + 1] * jc[t + 1] + jr[t + 2] * jc[t + 2]) * iw_t;
      for (int a = row_joint_[r]; a >= 0; a = row_single_[r] ? -1 : parents[a]) {
        if (!in_chain(a, c)) continue;
        const int k = 3 * a;
        sum += (jr[k] * jc[k] + jr[k + 1] * jc[k + 1] + jr[k + 2] * jc[k + 2]) / weight_[a];
      }
      a_[r * kMaxRows + c] = sum;
    }
    trace += a_[r * kMaxRows + r];
    double b = rhs_[r] - (jr[t] * offset_[t] + jr[t + 1] * offset_[t + 1] + jr[t + 2] * offset_[t + 2]);
    for (int a = row_joint_[r]; a >= 0; a = row_single_[r] ? -1 : parents[a]) {
      const int k = 3 * a;
      b -= jr[k] * offset_[k] + jr[k + 1] * offset_[k + 1] + jr[k + 2] * offset_[k + 2];
    }
    lambda_[r] = b;
  }
  const double eps = std::max(1e-12, params_.damping * trace / std::max(rows, 1));
  for (int r = 0; r < rows; ++r) a_[r * kMaxRows + r] += eps;
  // In-place Cholesky (lower), then forward and back substitution.
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c <= r; ++c) {
      double sum = a_[r * kMaxRows + c];
      for (int k = 0; k < c; ++k) sum -= a_[r * kMaxRows + k] * a_[c * kMaxRows + k];
      if (r == c) {
        if (!(sum > 0.0)) return false;
        a_[r * kMaxRows + r] = std::sqrt(sum);
      } else {
        a_[r * kMaxRows + c] = sum / a_[c * kMaxRows + c];
      }
    }
  }
  for (int r = 0; r < rows; ++r) {
    double sum = lambda_[r];
    for (int k = 0; k < r; ++k) sum -= a_[r * kMaxRows + k] * lambda_[k];
    lambda_[r] = sum / a_[r * kMaxRows + r];
  }
  for (int r = rows - 1; r >= 0; --r) {
    double sum = lambda_[r];
    for (int k = r + 1; k < rows; ++k) sum -= a_[k * kMaxRows + r] * lambda_[k];
    lambda_[r] = sum / a_[r * kMaxRows + r];
  }
  std::copy(offset_.begin(), offset_.end(), delta_.begin());
  for (int r = 0; r < rows; ++r) {
    const float* jr = &jac_[static_cast<size_t>(r) * dofs_];
    const float l = static_cast<float>(lambda_[r]);
    for (int k = 0; k < 3; ++k) delta_[t + k] += jr[t + k] * l * iw_t;
    for (int a = row_joint_[r]; a >= 0; a = row_single_[r] ? -1 : parents[a]) {
      const float s = l / weight_[a];
      for (int k = 3 * a; k < 3 * a + 3; ++k) delta_[k] += jr[k] * s;
    }
  }
  return true;
}

ANIMA_FLATTEN bool PoseSolver::solve(const RootState& root, std::span<Transform> pose,
                                     std::span<Constraint> constraints) {
  reached_ = false;
  rows_ = 0;
  if (static_cast<int>(pose.size()) != n_ || constraints.size() > kMaxConstraints) return false;
  if (!std::isfinite(root.position.x + root.position.y + root.yaw) || !pose_is_finite(pose)) return false;
  for (const Constraint& c : constraints) {
    if (!c.enabled) continue;
    if (c.joint < 0 || c.joint >= n_) return false;
    if (c.kind == ConstraintKind::kNonPenetration && c.child >= 0 &&
        (c.child >= n_ || skeleton_->parents()[c.child] != c.joint)) {
      return false;
    }
    if (!finite3(c.target) || !finite3(c.offset) || !finite3(c.shape.a) || !finite3(c.shape.b) ||
        !std::isfinite(c.weight + c.radius + c.shape.radius + c.min_angle + c.max_angle) || !finite3(c.axis)) {
      return false;
    }
  }
  for (size_t ci = 0; ci < constraints.size(); ++ci) {
    if (!constraints[ci].enabled || constraints[ci].kind != ConstraintKind::kFootLock) anchored_[ci] = false;
  }
  heading_ = quat_from_yaw(root.yaw);
  origin_ = glm::vec3(root.position.x, 0.0f, root.position.y);
  std::copy(pose.begin(), pose.end(), mu_.begin());
  const auto parents = skeleton_->parents();
  const int iterations = std::clamp(params_.iterations, 1, 16);
  const int max_iterations = std::clamp(params_.max_iterations, iterations, 32);
  active_.fill(false);
  iterations_used_ = 0;
  constexpr int kPatience = 2;  // iterations without a 10% better worst miss before giving up
  float best_error = 3.4e38f;
  int since_best = 0;
  for (int it = 0; it < max_iterations; ++it) {
    fk_transforms(*skeleton_, pose, model_);
    // m: from the iterate to μ, in model-space rotation vectors per joint, then the root shift.
    for (int j = 0; j < n_; ++j) {
      const glm::vec3 d = quat_log(mu_[j].rotation * glm::conjugate(pose[j].rotation));
      const glm::quat pr = parents[j] >= 0 ? model_[parents[j]].rotation : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
      const glm::vec3 dm = pr * d;
      offset_[3 * j] = dm.x, offset_[3 * j + 1] = dm.y, offset_[3 * j + 2] = dm.z;
    }
    const glm::vec3 dt = mu_[0].translation - pose[0].translation;
    offset_[3 * n_] = dt.x, offset_[3 * n_ + 1] = dt.y, offset_[3 * n_ + 2] = dt.z;

    // A row released last iteration re-enters when the iterate violates it again.
    released_.fill(false);
    int rows = build_rows(constraints, it == 0, false);
    // Past the fixed count, only while the iterate (measured by build_rows) misses a constraint
    // and either the smallest miss so far shrank by a tenth within the last three iterations (an
    // unreachable target stops three iterations after `iterations`) or an earlier iterate met
    // every constraint (the last step pushed a point that was not in the active set into a
    // shape: an arm sliding along a post on the walk controller, docs/constraints.md).
    if (worst_error_ < 0.9f * best_error) best_error = worst_error_, since_best = 0;
    const bool stalled = since_best >= kPatience && best_error > params_.tolerance;
    if (it >= iterations && (worst_error_ <= params_.tolerance || stalled)) break;
    ++since_best;
    ++iterations_used_;
    // Active set: solve, release inequality rows whose multiplier pulls inward, solve again.
    for (int pass = 0; pass < 3; ++pass) {
      if (rows == 0) {
        std::copy(offset_.begin(), offset_.end(), delta_.begin());
        break;
      }
      if (!solve_kkt(rows)) return false;
      bool dropped = false;
      for (int r = 0; r < rows; ++r) {
        // An active inequality whose multiplier pulls inward (or, on the boundary, would hold
        // the limb in) leaves the set.
        if (row_inequality_[r] > 0 && lambda_[r] * row_sign_[r] < 0.0) {
          released_[row_inequality_[r] - 1] = true;
          active_[row_inequality_[r] - 1] = false;
          dropped = true;
        }
      }
      if (!dropped) break;
      rows = build_rows(constraints, false, false);
    }
    rows_ = rows;
    // Apply: local rotation j turns by the parent-frame increment; the root translates.
    for (int j = 0; j < n_; ++j) {
      glm::vec3 d(delta_[3 * j], delta_[3 * j + 1], delta_[3 * j + 2]);
      const float len = glm::length(d);
      if (!(len < 1e6f)) return false;
      if (len > params_.max_step) d *= params_.max_step / len;
      const glm::quat pr = parents[j] >= 0 ? model_[parents[j]].rotation : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
      pose[j].rotation = glm::normalize(quat_exp(glm::conjugate(pr) * d) * pose[j].rotation);
    }
    pose[0].translation += glm::vec3(delta_[3 * n_], delta_[3 * n_ + 1], delta_[3 * n_ + 2]);
  }
  fk_transforms(*skeleton_, pose, model_);
  build_rows(constraints, false, true);
  reached_ = worst_error_ <= params_.tolerance;
  if (!pose_is_finite(pose)) {
    std::copy(mu_.begin(), mu_.end(), pose.begin());
    return false;
  }
  return true;
}

}  // namespace anima::constraints
