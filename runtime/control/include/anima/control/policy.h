// Latent-space controller policies (Levine et al. 2012 §5): the value function the bake computes
// over samples of the latent state (x, ẋ) crossed with a grid over the task parameters θ, bound
// to the latent model it was computed for.
//
// PolicyDesc is what `anima-bake policy` writes (section PLCY, docs/controllers.md); Policy is the
// immutable runtime object built from it and its LatentModel. Policy::create refuses a policy
// computed for another model (the fingerprint of the model's numbers differs), so a policy can
// never steer a model it was not baked for. Immutable and thread-safe once built; every character
// using it keeps its own ControlWorkspace (control.h).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/pack.h"
#include "anima/core/result.h"
#include "anima/core/section_registry.h"
#include "anima/core/skeleton.h"
#include "anima/latent/model.h"

namespace anima::control {

inline constexpr uint32_t kSectionPolicy = fourcc("PLCY");
// Section versions are never reused. 1: first release (heading task only). 2: adds the strike
// task's fields (speed threshold, joint chain). 3: adds the pose-variance expansion block
// (PoseExpansion); the decoder still reads 1 and 2.
inline constexpr uint16_t kPolicySectionVersion = 3;
inline constexpr int kRingActions = 16;             // ring points per state (§5.3)
inline constexpr int kMaxActions = 1 + kRingActions;  // + the dynamics mean
inline constexpr int kMaxTaskDims = 2;
inline constexpr int kMaxNeighbours = 32;
inline constexpr int kMaxGridCells = 4096;
inline constexpr int kMaxSamples = 200000;
inline constexpr int kMaxStrikeChain = 16;  // joints from the root to the striking joint
inline constexpr int kMaxExpansionDegree = 16;  // PoseExpansion::degree at most
inline constexpr int kMaxExpansionTerms = 8192; // basis functions per anchor at most

// The task a policy was computed for; decides what θ means and the reward (task.h).
enum class TaskKind : uint32_t {
  // θ[0]: desired movement direction in the root's heading frame (rad, periodic grid over
  // [-π, π)). Reward exp(-κ |wrap(direction of root velocity - θ)|).
  kHeading = 0,
  // Strike (§7.1): θ = the target's horizontal position in polar coordinates around the
  // character, θ[0] distance (m, grid over [min, max]) and θ[1] angle in the root's heading frame
  // (rad, atan2(x, z), grid over [min, max]). Reward exp(-κ d) · H(v): d the horizontal distance
  // of the striking joint (the last of PolicyDesc::strike_chain) to the target after the step, v
  // that joint's speed over the step and H a threshold ramping 0 -> 1 over [v_min/2, v_min].
  kStrike = 1,
};
const char* task_kind_name(TaskKind kind);

// The parameters the bake chose; the runtime evaluates the same greedy policy with them.
struct PolicyParams {
  float discount = 0.98f;      // γ of Eq. 5 (per 1/30 s step)
  float rho = 0.9f;            // ring radius: exp(-r²/f_σx) = ρ (§5.3)
  float c_x = 0.04f;           // R_Q dynamics weight (§5.2)
  float c_y = 0.04f;           // R_Q pose-variance weight = 0.04 / μσ (stored already divided)
  float kappa = 2.0f;          // reward sharpness κ (1/rad for heading, 1/m for strike)
  float velocity_scale = 1.0f; // ẋ multiplied by this in the (x, ẋ) distance of the estimator
  int32_t neighbours = 8;      // k of the k-nearest-neighbour value estimator
  float step_rate = 30.0f;     // controller steps per second
  // Added to f_σx (with γ3) in the ring radius and in R_Q: an exploration floor in latent units²
  // (0 = the paper). The bake sets it from the example step length (docs/controllers.md).
  float dynamics_floor = 0.0f;
};

// The pose GP's posterior variance s²(x) = α0 - k(x)ᵀ K⁻¹ k(x) as one polynomial per anchor
// (docs/controllers.md, "Pose variance by per-anchor polynomial expansions"): around each anchor
// training frame x_a, on the ball |x - x_a| <= radius, s²(x) ≈ Σ_j c_aj P_j(u) with u =
// (x - x_a) / radius and P_j the total-degree Legendre products P_i1(u_1) ... P_iq(u_q),
// i1 + ... + iq <= degree, in the order of pose_expansion_basis (control.h). Fitted by the bake
// (least squares on a fixed sample design in the unit ball); the runtime evaluates it in
// O(terms) per candidate instead of O(N²). degree 0: no expansion (the policy uses the exact s²).
struct PoseExpansion {
  int32_t degree = 0;
  float radius = 0.0f;           // latent units
  std::vector<int32_t> anchors;  // training frames, increasing
  std::vector<double> coefficients;  // anchors x terms(q, degree)
  bool empty() const { return degree == 0; }
};

// C(q + degree, degree): basis functions of total degree <= `degree` in q variables (0 when the
// count exceeds kMaxExpansionTerms or the arguments are out of range).
int pose_expansion_terms(int q, int degree);
// The basis at u (q values) into row[pose_expansion_terms(q, degree)]: exponent tuples
// (i1, ..., iq) with dimension 1 outermost and dimension q innermost, each from 0 up to what the
// degree leaves, P_n the Legendre polynomials (P_0 = 1, P_1 = u, (n+1) P_{n+1} = (2n+1) u P_n -
// n P_{n-1}). The bake's design matrix uses it, so the coefficient order is this one.
void pose_expansion_basis(int q, int degree, const double* u, double* row);
// Σ_j coef_j (basis at u)_j in O(terms), allocation-free (the runtime's evaluation).
double pose_expansion_value(int q, int degree, const double* u, const double* coef);

struct PolicyDesc {
  std::string model;            // name of the LATM section it was baked for
  uint64_t model_fingerprint = 0;  // latent_model_fingerprint() of that model
  TaskKind task = TaskKind::kHeading;
  PolicyParams params;
  int32_t latent_dim = 0;                      // q of the model
  int32_t task_dims = 1;                       // 1 or 2
  std::array<int32_t, kMaxTaskDims> grid{16, 1};  // grid points per θ dimension
  std::array<float, kMaxTaskDims> grid_min{-3.14159265f, 0.0f};
  std::array<float, kMaxTaskDims> grid_max{3.14159265f, 0.0f};  // periodic dims exclude max
  std::array<uint8_t, kMaxTaskDims> periodic{1, 0};
  std::vector<float> samples;  // sample_count x (2 q): x then ẋ
  std::vector<float> values;   // sample_count x cells (cells = grid[0] * grid[1], dim 0 fastest)
  // Strike task only (PLCY v2): the joint speed threshold v_min (m/s) of the reward and the
  // joints from the root (first) to the striking joint (last), each the parent of the next; the
  // striking joint's position comes from the pose mean by forward kinematics along this chain.
  float strike_speed = 0.0f;
  std::vector<int32_t> strike_chain;
  // PLCY v3: the pose-variance expansion (empty in v1 and v2 payloads and when baked with
  // pose_degree=0).
  PoseExpansion pose_expansion;
  int sample_count() const {
    return latent_dim > 0 ? static_cast<int>(samples.size()) / (2 * latent_dim) : 0;
  }
  int cells() const { return grid[0] * (task_dims > 1 ? grid[1] : 1); }
};

// FNV-1a 64 over the model's numbers (latent points, hyperparameters, every GP's weights): the
// identity a policy is bound to. O(N²) bytes once; not for per-frame use.
uint64_t latent_model_fingerprint(const latent::LatentModel& model);

// Sizes of the local predictor (control.h, Predictor::kLocal). Each training row of a GP is an
// anchor: at load the policy precomputes, for every anchor, its m nearest rows and the inverse
// kernel (pose, dynamics variance) or the weights K⁻¹ Ẏ (velocity) of that local GP; a step then
// finds the anchor nearest the dynamics mean and evaluates every candidate in O(m²) or O(m).
// The local pose variance only bounds the exact one from above; the candidates that can still
// win are then re-scored with the exact pose variance, best bound first, at most
// `exact_pose_evaluations` per step (docs/controllers.md measures the trade).
struct LocalOptions {
  int pose_points = 16;      // pose-variance GP (the bound)
  int velocity_points = 32;  // root-motion GP
  int dynamics_points = 24;  // dynamics-variance GP
  int sample_pool = 48;      // value samples nearest the dynamics mean searched for kNN
  int exact_pose_evaluations = 17;  // exact O(N²) pose variances per step (0: none)
  // Predictor::kSparse: the pose variance of the subset GP over this many training rows, chosen
  // at load by farthest-point sampling in the latent space (row 0 first).
  int inducing_points = 64;
  // Branch and bound: also skip a candidate whose score is below the best exact one even with
  // the lower bound on s² from the candidates already evaluated (choose_action, control.cpp).
  bool kernel_bound = false;
  // Predictor::kLocal: score every candidate's pose term with the policy's PoseExpansion when it
  // has one (the exact s² outside its radius), instead of the branch and bound above.
  bool pose_expansion = true;
};

class Policy {
 public:
  // Checks the description against `model` (fingerprint, sizes, finite values, ranges); the
  // model must outlive the policy. Errors read "policy 'name': <what>".
  static Result<Policy> create(const latent::LatentModel& model, PolicyDesc desc,
                               std::string_view name = "policy", const LocalOptions& local = {});

  const PolicyDesc& desc() const { return desc_; }
  const latent::LatentModel& model() const { return *model_; }
  const PolicyParams& params() const { return desc_.params; }
  int latent_dim() const { return q_; }
  int sample_count() const { return samples_; }
  std::span<const float> sample(int i) const;
  // Scaled estimator coordinates (x, velocity_scale · ẋ) of every sample, row-major, 2q each.
  std::span<const float> scaled_samples() const { return scaled_; }
  // Root-motion channels (local x, local z, yaw rate) of every velocity-GP training row,
  // recovered from its weights at load (Ẏ = K W): the local velocity GP's targets.
  std::span<const double> velocity_targets() const { return vel_targets_; }
  const LocalOptions& local() const { return local_; }
  // Strike tasks: the pose-vector channels forward kinematics along the strike chain reads (root
  // height, root tilt, then per further chain joint its rotation and translation) and each one's
  // column in the model's pose weights (-1: a constant channel, the mean only).
  std::span<const int32_t> strike_channels() const { return strike_channels_; }
  std::span<const int32_t> strike_columns() const { return strike_columns_; }
  // The pose GP's K⁻¹, upper triangle packed by rows (row i: columns i .. N-1).
  std::span<const double> pose_kinv_upper() const { return kinv_upper_; }
  // Predictor::kSparse: the inducing rows (LocalOptions::inducing_points, farthest-point order)
  // and the inverse of their kernel matrix (with the pose GP's noise), packed like K⁻¹. Empty
  // when that matrix is not positive definite in floating point (kSparse then uses the exact s²).
  std::span<const int32_t> inducing_rows() const { return inducing_rows_; }
  std::span<const double> inducing_kinv_upper() const { return inducing_kinv_; }
  // Predictor::kLocal scores the pose term with desc().pose_expansion (it has one and
  // LocalOptions::pose_expansion is set); expansion_points() are its anchors' latent points.
  bool pose_expansion_active() const { return !desc_.pose_expansion.empty() && local_.pose_expansion; }
  std::span<const double> expansion_points() const { return expansion_points_; }

  // One anchor's local GP: `m` row indices, then m x m inverse kernel or m x 3 weights.
  struct Anchors {
    int m = 0;
    std::vector<int32_t> rows;  // anchors x m
    std::vector<double> data;   // anchors x (m x m) or anchors x (m x 3)
  };
  const Anchors& pose_anchors() const { return pose_; }
  const Anchors& velocity_anchors() const { return vel_; }
  const Anchors& dynamics_anchors() const { return dyn_; }

  // Structure-of-arrays copies of what a step scans row by row (control.cpp), column c of every
  // row contiguous (column c of row r at [c * rows + r]), so that one loop runs over the rows:
  // the scaled samples (2q x samples), the latent points (q x N), the velocity rows' positions
  // then steps (2q x M) and the dynamics inputs (2q x D).
  std::span<const float> sample_columns() const { return sample_cols_; }
  std::span<const double> frame_columns() const { return frame_cols_; }
  std::span<const double> velocity_columns() const { return vel_cols_; }
  std::span<const double> dynamics_columns() const { return dyn_cols_; }

 private:
  PolicyDesc desc_;
  const latent::LatentModel* model_ = nullptr;
  int q_ = 0, samples_ = 0;
  std::vector<float> scaled_;
  std::vector<double> vel_targets_, kinv_upper_, inducing_kinv_, expansion_points_;
  std::vector<int32_t> inducing_rows_;
  LocalOptions local_;
  Anchors pose_, vel_, dyn_;
  std::vector<int32_t> strike_channels_, strike_columns_;
  std::vector<float> sample_cols_;
  std::vector<double> frame_cols_, vel_cols_, dyn_cols_;
};

// PLCY v1, v2 and v3 payload decoder (layout in policy.cpp); the bake's encoder writes v3 exactly.
// Decoding checks sizes and values; binding to a model is Policy::create.
Result<PolicyDesc> decode_policy(const PackSection& section);
// The PLCY section `name` of `pack` (empty name: the first).
Result<PolicyDesc> read_policy(const Pack& pack, std::string_view name = {});

// A pack's policy bound to its latent model, with the skeleton that model poses, all read from
// the one pack (the PLCY section `name`, or the only one when empty). The model is on the heap, so
// the policy's reference to it survives moving this.
struct PackPolicy {
  std::string name;  // the PLCY section's name
  std::unique_ptr<latent::LatentModel> model;
  Skeleton skeleton;
  std::unique_ptr<Policy> policy;
};
Result<PackPolicy> read_pack_policy(const Pack& pack, std::string_view name = {});

// The control module's section kinds (PLCY v1, v2, v3) for a SectionRegistry.
std::span<const SectionKind> section_kinds();

}  // namespace anima::control
