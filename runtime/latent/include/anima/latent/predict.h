// Predictions of the latent model (Levine et al. 2012 §4.4, §6.2, §6.3).
//
// All functions are allocation-free: they use a LatentWorkspace sized for the model when it was
// built (one per thread; a workspace for a smaller model is rejected). Latent points are
// `latent_dim` floats; poses are pose vectors (pose_vector.h) of model.pose_dim() floats.
// Variances are the noise-free GP variances s²(x) = k(x,x) - k(x)ᵀ K⁻¹ k(x) of the scaled
// outputs; a pose channel's variance is s² · pose_variance_scale()[c] (1/W_c²); add the model's
// *_noise() for the variance of a noisy observation.
//
// Costs (N frames, M velocity rows, D dynamics rows, d channels, q latent dim; exact predictor):
//   latent_pose_mean           O(N (q + d))
//   latent_pose_variance       O(N²)   (one K⁻¹ k product)
//   latent_velocity            O(M (q + c)) for the first c channels, variance + O(M²)
//   latent_dynamics            O(D q), variance + O(D²)
//   latent_pose_conditional    2 pose means + O(N²)
//   latent_pose_covariance     O(N q) + O(N²)
//   latent_invert              O(N d) for the start, then per iteration a mean, a variance and
//                              their gradients: O(N (q d) + N²)
// The sparse pose predictor (when the model has m inducing points) costs O(m (q + d)) and O(m²).
#pragma once

#include <span>
#include <vector>

#include "anima/latent/model.h"

namespace anima::latent {

class LatentWorkspace {
 public:
  LatentWorkspace() = default;
  explicit LatentWorkspace(const LatentModel& model);
  // True when this workspace is large enough for `model`.
  bool fits(const LatentModel& model) const;

 private:
  friend struct WorkspaceAccess;
  int n_ = 0, q_ = 0, d_ = 0;
  std::vector<double> k_, v_, k2_, v2_, y_, y2_, grad_, scratch_;
};

// g_y(x): mean pose vector. Returns false (output untouched) on a size mismatch.
bool latent_pose_mean(const LatentModel& model, std::span<const float> x, LatentWorkspace& ws,
                      std::span<float> y);
// g_y(x) from its kernel vector k_i = k(x, x_i) over the frame_count() training frames, computed
// by the caller (the controller's, with a vectorised exponential): latent_pose_mean's sums.
// Returns false (output untouched) on a size mismatch.
bool latent_pose_mean_from_kernel(const LatentModel& model, std::span<const double> k,
                                  LatentWorkspace& ws, std::span<float> y);
// s²(x) of the pose GP (noise-free); negative only on a size mismatch (-1).
double latent_pose_variance(const LatentModel& model, std::span<const float> x,
                            LatentWorkspace& ws);

// g_ẏ(x, ẋ): the first `channels` entries of the velocity vector (all when channels < 0 or
// larger; kRootVelocityChannels gives root motion only). Channels not modelled are 0. Returns
// the noise-free variance when want_variance, else 0; -1 on a size mismatch.
double latent_velocity(const LatentModel& model, std::span<const float> x,
                       std::span<const float> xdot, LatentWorkspace& ws, std::span<float> ydot,
                       int channels = -1, bool want_variance = false);

// f_x(x_t, x_{t-1}): mean next latent point and its noise-free variance (f_σx without γ3).
// Returns -1 on a size mismatch or when the model has no dynamics rows.
double latent_dynamics(const LatentModel& model, std::span<const float> x_t,
                       std::span<const float> x_prev, LatentWorkspace& ws,
                       std::span<float> x_next);

// §6.2: the pose at x_t conditioned on the previous pose y_prev displayed at x_prev.
// μ = g_y(x_t) + (Σ12 / Σ22) (y_prev - g_y(x_prev)), σ = Σ11 - Σ12² / Σ22, with the 2x2 Σ
// computed without the noise term. y_prev's quaternions should share the model's hemisphere
// (pose_to_vector with the model's mean as reference). Writes μ to y; returns σ (-1 on a size
// mismatch). When Σ22 is ~0 (x_prev on a noise-free data point is impossible, but guard) the
// correction is dropped.
double latent_pose_conditional(const LatentModel& model, std::span<const float> x_t,
                               std::span<const float> x_prev, std::span<const float> y_prev,
                               LatentWorkspace& ws, std::span<float> y);

// The 2x2 noise-free covariance of §6.2 without the means (2 kernel vectors + O(N²)): the
// conditional's gain Σ12/Σ22 (how much of a deviation y_prev - g_y(x_prev) carries to x_t) and
// variance Σ11 - Σ12²/Σ22. latent_pose_conditional() is g_y(x_t) + gain (y_prev - g_y(x_prev)).
// ok false on a size mismatch.
struct PoseCovariance {
  bool ok = false;
  double gain = 0.0;
  double variance = 0.0;
};
PoseCovariance latent_pose_covariance(const LatentModel& model, std::span<const float> x_t,
                                      std::span<const float> x_prev, LatentWorkspace& ws);

// One latent point's pose-GP terms, kept so that a stream of conditionals along a path (each
// step's x_prev is the last step's x_t) costs one O(N²) product per step instead of two:
// k = k(X, x), v = K⁻¹ k, kv = kᵀ v. Sized for the model at construction; set() allocates nothing.
struct PosePointTerms {
  PosePointTerms() = default;
  explicit PosePointTerms(const LatentModel& model);
  bool set(const LatentModel& model, std::span<const float> x);  // false on a size mismatch
  std::vector<float> x;
  std::vector<double> k, v;
  double kv = 0.0;
  bool valid = false;
};
// latent_pose_covariance from the terms of x_t and x_prev: O(N).
PoseCovariance latent_pose_covariance(const LatentModel& model, const PosePointTerms& t,
                                      const PosePointTerms& prev);

struct InversionOptions {
  int max_iterations = 50;
  double tolerance = 1e-7;  // stop when a step changes the objective by less (relative)
};
struct InversionResult {
  bool ok = false;
  int start_frame = -1;  // the example frame it started from
  int iterations = 0;
  double objective = 0.0;  // |W (y - g_y(x))|² / (2 s²(x)) + d/2 ln s²(x) at the answer
};
// §6.3 latent inversion: the x maximising p(y | x), from the closest example frame (in W-scaled
// pose distance), by BFGS with backtracking in the q-dimensional latent space. y as for
// latent_pose_conditional. Writes x.
InversionResult latent_invert(const LatentModel& model, std::span<const float> y,
                              LatentWorkspace& ws, std::span<float> x,
                              const InversionOptions& options = {});

// Sparse (subset-of-regressors) pose predictor over the model's inducing points; mean and
// variance as above. Returns -1 when the model has none or on a size mismatch.
double latent_pose_sparse(const LatentModel& model, std::span<const float> x,
                          LatentWorkspace& ws, std::span<float> y, bool want_variance = true);

}  // namespace anima::latent
