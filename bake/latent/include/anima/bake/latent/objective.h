// The latent model's training objective: Levine et al. 2012, Eq. 4, with analytic gradients.
//
// ln p(X, α, β, W, W_Ẏ | Y, Ẏ) = L_Y + L_Ẏ + Φ_D(X) + Φ_C(X) + ln p(α) + ln p(β), up to additive
// constants (the 2π terms are dropped). Every term and its gradient are evaluated over one flat
// parameter vector (ParameterLayout): the latent points X, row-major, then the logarithms of α, β,
// W and W_Ẏ, so an optimiser keeps every hyperparameter positive. The objective is a log
// posterior: larger is better (the trainer minimises its negative).
//
//  - L_Y, pose GP (Eq. 1): k(x, x') = α1 exp(-α2/2 |x - x'|²) + δ/α3 over the centred poses.
//  - L_Ẏ, velocity GP: k = β1 ẋᵀẋ' exp(-β2/2 |x - x'|² - β3/2 |ẋ - ẋ'|²) + δ/β4 over
//    (x_t, ẋ_t = x_t - x_{t-1}) for each consecutive pair inside one segment; velocities are not
//    centred, so zero latent motion predicts zero velocity.
//  - Φ_D, second-order GPDM (Eq. 2): x_t from [x_{t-1}, x_{t-2}] (or [x_{t-1}, ẋ_{t-1}]) with the
//    fixed RBF γ = (variance, inverse width, noise variance), plus a Gaussian prior on each
//    segment's first two frames.
//  - Φ_C, connectivity (Eq. 3): w_c Σ_ij ln max(K_d,ij, clamp), K_d = exp(β_d H), H the negative
//    normalised graph Laplacian of w_ij = (|x_i - x_j|² + ε)^(-p/2), through a symmetric
//    eigendecomposition; gradient after Appendix B.
//  - ln p(α) = -Σ ln α_i, ln p(β) = -Σ ln β_i.
// α3 and β4 are noise *precisions* (as in Wang et al. 2008, whose priors the paper adopts): with
// a noise variance, (α1, α3, W²) -> c (α1, α3, W²) leaves L_Y unchanged while -ln α1 - ln α3 grows
// without bound as c -> 0, so Eq. 4 would have no maximum (docs/latent-model.md).
//
// Costs per evaluation, N frames, d channels: O(N³) for each of the three Cholesky
// factorisations and the N x N tridiagonalisation, O(N² (d + q)) for the rest. Memory O(N²).
// evaluate() is deterministic whatever options.threads is.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "anima/core/result.h"

namespace anima::bake::latent {

// One clip's frames [start, start + count) in the stacked data.
struct Segment {
  int start = 0;
  int count = 0;
};

// Training data, row-major doubles. Segments tile [0, frame_count) in order. Velocity rows come
// in segment order, one per consecutive frame pair (t - 1, t) inside a segment, so there are
// frame_count - segments.size() of them (zero rows when velocity_dim is 0).
struct ObjectiveData {
  int frame_count = 0;
  int pose_dim = 0;
  std::vector<double> pose;  // frame_count x pose_dim, centred
  int velocity_dim = 0;
  std::vector<double> velocity;  // velocity_rows() x velocity_dim
  std::vector<Segment> segments;

  int velocity_rows() const { return frame_count - static_cast<int>(segments.size()); }
};

enum class DynamicsInput : uint8_t {
  kPreviousTwo = 0,       // [x_{t-1}, x_{t-2}], the covariance written in Eq. 2
  kPreviousVelocity = 1,  // [x_{t-1}, x_{t-1} - x_{t-2}], the pair named in the text
};

struct ObjectiveOptions {
  int latent_dim = 4;
  bool velocity_term = true;
  bool dynamics_term = true;
  DynamicsInput dynamics_input = DynamicsInput::kPreviousTwo;
  double dynamics_gamma[3] = {0.005, 0.5, 1e-4};  // variance, inverse width, noise variance
  // Variance of the isotropic Gaussian on each segment's first two frames; <= 0 selects the
  // dynamics GP's marginal variance γ1 + γ3.
  double first_frames_variance = 0.0;
  double connectivity_weight = 0.1;  // w_c; 0 disables Φ_C
  double connectivity_power = 4.0;   // p
  double diffusion_rate = 1000.0;    // β of K_d = exp(β H)
  double kd_clamp = 1e-16;           // K_d entries below this count as the clamp (no gradient)
  double distance_epsilon = 1e-12;   // ε added to squared latent distances in w_ij
  // Temporal neighbours' edge weights are multiplied by this (GPCM's neighbour bonus; 1 = paper).
  double neighbor_bonus = 1.0;
  // 2 (for two cores or more): from N = 64 the connectivity and the dynamics terms each run on a
  // thread of their own while the pose and velocity terms run on the caller's (the sum is formed
  // in a fixed order, so results do not depend on it); 1: everything on the caller's thread.
  int threads = 2;
  // true: the connectivity gradient takes only the eigenpairs near the top of the spectrum from
  // the eigensolver and the rest as a Chebyshev expansion in the tridiagonal form (connectivity.cpp;
  // 2-3x faster at N = 1,773); false, or where that does not apply: all eigenpairs. The two agree
  // to about 1e-12 of the gradient's largest entry.
  bool partial_eigensystem = true;

  // Checks ranges; the message names the option.
  Result<void> validate() const;
};

// Where each block lives in the flat parameter vector.
struct ParameterLayout {
  int frame_count = 0;
  int latent_dim = 0;
  int pose_dim = 0;
  int velocity_dim = 0;
  int x_offset = 0;      // N * q, row-major
  int alpha_offset = 0;  // ln α1, ln α2, ln α3
  int beta_offset = 0;   // ln β1 .. ln β4
  int w_offset = 0;      // ln W, pose_dim entries
  int wv_offset = 0;     // ln W_Ẏ, velocity_dim entries
  int size = 0;
};

// Term selection for evaluate(); the sum of all is Eq. 4.
enum Term : unsigned {
  kTermPose = 1u << 0,
  kTermVelocity = 1u << 1,
  kTermDynamics = 1u << 2,  // includes the first-frames prior
  kTermConnectivity = 1u << 3,
  kTermHyperPrior = 1u << 4,
  kTermAll = 0x1fu,
};

struct TermValues {
  double pose = 0.0;
  double velocity = 0.0;
  double dynamics = 0.0;
  double connectivity = 0.0;
  double hyper_prior = 0.0;
  double total() const { return pose + velocity + dynamics + connectivity + hyper_prior; }
};

// Statistics of K_d at a parameter vector (the embed report's connectivity block).
struct ConnectivityStats {
  double min = 0.0;
  double softmin = 0.0;  // exp(mean ln max(K_d, clamp)): the geometric mean Φ_C maximises
  double mean = 0.0;
  double mean_temporal_neighbors = 0.0;  // over (t, t + 1) inside a segment
  double mean_between_segments = 0.0;    // over pairs from different segments (0 with one)
  double eigendecomposition_seconds = 0.0;
  int significant_eigenvalues = 0;  // eigenpairs whose exp(β λ) is above the clamp's reach
  // Geometry of X (0 with one segment). step = mean latent distance between temporal neighbours.
  // Fraction of frames whose nearest frame, leaving out their own segment's frames within
  // ±kNearWindow, belongs to another segment (two fully mixed clips of equal length: ~0.5).
  double cross_nearest_fraction = 0.0;
  double cross_gap_min = 0.0;   // smallest distance between two segments' frames / step
  double cross_gap_mean = 0.0;  // mean over frames of the distance to another segment / step
  // The same two measures for the poses (channels scaled to unit standard deviation): whether a
  // gap in X is also in the data.
  double pose_cross_nearest_fraction = 0.0;
  double pose_cross_gap_min = 0.0;
  static constexpr int kNearWindow = 3;
};

class Objective {
 public:
  // Validates the data (sizes, finite values, segments tiling the frames, at least 2 frames) and
  // the options. Keeps a copy of the data.
  static Result<Objective> create(ObjectiveData data, const ObjectiveOptions& options);

  Objective(Objective&&) noexcept;
  Objective& operator=(Objective&&) noexcept;
  ~Objective();

  const ParameterLayout& layout() const;
  const ObjectiveOptions& options() const;
  const ObjectiveData& data() const;

  // Log posterior of the selected terms at `params` (layout().size values); writes its gradient
  // when `gradient` is non-empty (same size). Returns -infinity (gradient zero) when a kernel
  // matrix is not positive definite or a value is not finite.
  double evaluate(std::span<const double> params, std::span<double> gradient,
                  unsigned terms = kTermAll, TermValues* values = nullptr) const;

  ConnectivityStats connectivity_stats(std::span<const double> params) const;

 private:
  struct Impl;
  explicit Objective(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace anima::bake::latent
