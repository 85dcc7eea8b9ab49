// The constrained pose (Levine et al. 2012 §6.1, Eq. 8): the pose y nearest a target pose μ in
// the diagonal metric σ, subject to constraints C_i(y) = 0:
//
//   min_y ||y - μ||²_σ   s.t.   C_i(y) = 0
//
// solved by Gauss-Newton on the linearised KKT system. The unknowns are one rotation increment
// per joint (3 floats, model-space axes about the joint's pivot; the joint's subtree follows)
// and the root joint's translation (3 floats). With the diagonal metric W (w_j per joint, one
// weight for the root translation) and the constraint rows J Δ = r linearised at the current
// iterate, the step is Δ = m + W⁻¹ Jᵀ λ with (J W⁻¹ Jᵀ + εI) λ = r - J m, m the offset from
// the iterate to μ: a k x k solve for k constraint rows, so a handful of constraints on any
// skeleton costs little. Inequalities (non-penetration, joint limits) use an active set: a row
// joins when the iterate (or the predicted step) violates it, approximated as an equality onto
// the boundary (the paper's non-penetration), and leaves when its multiplier pulls inward (for
// that iteration: a left row joins again when a later iterate violates it).
//
// Kinds:
//   kPosition        a point on a joint (offset in the joint's frame) at a target (hands on hips,
//                    a hand on a pole); weight in [0, 1] moves the target from where the point is
//   kAim             a joint's axis (offset = the axis, joint frame) pointing at a target point
//   kFootLock        a point pinned where it is when the constraint is first applied (after
//                    enable() or reset()); unpinned by disabling it
//   kNonPenetration  points along the bone joint -> child (samples of them, radius r) kept out of
//                    a plane, capsule or cylinder
//   kJointLimit      a joint's local rotation relative to its rest rotation: with an axis (joint
//                    frame) its twist about the axis in [min_angle, max_angle] (a hinge); without
//                    one its total angle at most max_angle (a cone)
// Targets and shapes are in world space (the root given to solve() maps them) unless `local` is
// set (model space, the character's heading frame).
//
// Unreachable targets give the damped best effort (reached() false), never NaN. Fixed capacity
// (kMaxConstraints, kMaxRows), buffers sized once in create(): solve() allocates nothing and is
// deterministic.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "anima/character/method.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"
#include "anima/core/transform.h"

namespace anima::constraints {

enum class ConstraintKind : uint8_t { kPosition, kAim, kFootLock, kNonPenetration, kJointLimit };
enum class ShapeKind : uint8_t { kPlane, kCapsule, kCylinder };

struct Shape {
  ShapeKind kind = ShapeKind::kPlane;
  glm::vec3 a{0.0f};                // plane: a point; capsule, cylinder: one end of the axis
  glm::vec3 b{0.0f, 1.0f, 0.0f};    // plane: the normal; capsule, cylinder: the other end
  float radius = 0.0f;              // capsule, cylinder
};

struct Constraint {
  ConstraintKind kind = ConstraintKind::kPosition;
  int joint = -1;
  bool enabled = true;
  bool local = false;               // targets and shapes in model space instead of world space
  float weight = 1.0f;              // [0, 1]: position, aim and lock targets blend in
  glm::vec3 target{0.0f};           // position, aim
  glm::vec3 offset{0.0f};           // position, lock: point in the joint's frame; aim: the axis
  // Non-penetration.
  Shape shape;
  int child = -1;                   // bone end (-1: the joint's point only)
  int samples = 1;                  // points from the joint toward the child, 1..kMaxSamples
  float radius = 0.0f;              // of each point (limb thickness)
  // Joint limits (radians).
  glm::vec3 axis{0.0f};             // zero: cone limit
  float min_angle = 0.0f, max_angle = 3.14159265f;
};

struct SolverParams {
  int iterations = 6;               // Gauss-Newton iterations (1 = the linearised solve only)
  // Adaptive: past `iterations`, iterate on while a constraint is off by more than `tolerance`
  // and the smallest worst miss so far shrank by 10% within the last 3 iterations or an earlier
  // iterate was within tolerance, up to this many in all (large aim turns, active-set changes;
  // docs/constraints.md). Set it to `iterations` for a fixed count.
  int max_iterations = 16;
  float damping = 1e-6f;            // ε relative to the mean diagonal of J W⁻¹ Jᵀ
  float max_step = 1.0f;            // rad per joint per iteration
  float tolerance = 1e-3f;          // m (position, lock, penetration) / rad (aim, limits), for reached
  float root_translation_weight = 1000.0f;  // weight of the root translation (per m²)
};

class PoseSolver {
 public:
  static constexpr int kMaxConstraints = 16;
  static constexpr int kMaxSamples = 4;
  static constexpr int kMaxRows = 48;

  // Joint weights default to (1 + the joint's descendant count)² (moving a bigger subtree costs
  // more: the arms do the reaching before the spine, the spine before the hips). `skeleton` must outlive the solver.
  static Result<PoseSolver> create(const Skeleton& skeleton, const SolverParams& params = {});

  // Per-joint weights (1 / variance per radian²) and the root translation weight: the metric.
  std::span<float> joint_weights() { return weight_; }
  float& root_translation_weight() { return params_.root_translation_weight; }
  SolverParams& params() { return params_; }

  // Solves in place: `pose` holds μ on entry and the constrained pose on return. Returns false
  // (pose untouched) on a size mismatch, a bad constraint (joint out of range) or non-finite
  // input. reached(): every enabled constraint holds within tolerance.
  bool solve(const RootState& root, std::span<Transform> pose, std::span<Constraint> constraints);
  bool reached() const { return reached_; }
  int active_rows() const { return rows_; }
  int iterations_used() const { return iterations_used_; }  // of the last solve
  // Forgets foot-lock anchors.
  void reset();

 private:
  int build_rows(std::span<const Constraint> cs, bool first, bool final_check);
  void point_rows(int row, int joint, const glm::vec3& point, const glm::vec3* direction);
  bool solve_kkt(int rows);

  const Skeleton* skeleton_ = nullptr;
  SolverParams params_;
  int n_ = 0;                          // joints
  int dofs_ = 0;                       // 3 n + 3
  std::vector<float> weight_;          // per joint
  std::vector<uint8_t> ancestor_;      // n x n: ancestor_[a * n + j] = a is j or above it
  std::vector<Transform> model_, mu_;
  std::vector<float> jac_;             // kMaxRows x dofs
  std::vector<float> delta_, offset_;  // dofs
  std::array<int16_t, kMaxRows> row_joint_{};  // the joint whose chain a row's nonzeros lie on
  std::array<bool, kMaxRows> row_single_{};    // only that joint (a joint limit)
  std::array<float, kMaxRows> rhs_{};
  std::array<double, kMaxRows> lambda_{};
  std::array<int8_t, kMaxRows> row_inequality_{};  // 0: equality; else 1 + its slot
  std::array<float, kMaxRows> row_sign_{};          // inequality: +1 lower bound, -1 upper
  std::array<double, kMaxRows * kMaxRows> a_{};
  std::array<glm::vec3, kMaxConstraints> goal_{};     // model-space target per constraint
  std::array<glm::vec3, kMaxConstraints> anchor_{};   // world anchor of each foot lock
  std::array<bool, kMaxConstraints> anchored_{};
  std::array<bool, kMaxConstraints * kMaxSamples> released_{};  // inequality rows left out
  std::array<bool, kMaxConstraints * kMaxSamples> active_{};    // inequality rows in the set
  glm::quat heading_{1.0f, 0.0f, 0.0f, 0.0f};
  glm::vec3 origin_{0.0f};
  float worst_error_ = 0.0f;
  bool reached_ = false;
  int rows_ = 0;
  int iterations_used_ = 0;
};

}  // namespace anima::constraints
