// μ and σ of the constrained pose from a latent model (Levine et al. 2012 §6.2): the pose at
// x_t conditioned on the previous *displayed* (constrained) pose y_{t-1} at x_{t-1}, so that a
// deviation a constraint caused decays smoothly back to g_y(x_t) when the constraint lets go
// instead of snapping back. The solver's metric becomes the model's: joint j's weight is
// W_c² / (4 σ) averaged over its four quaternion channels (a rotation of θ moves a unit
// quaternion by θ/2), the root translation's W_0² / σ from the root height channel; channels the
// model holds constant get `constant_weight`.
//
// A latent controller (or a host playing a clip the model was trained on, with the training
// frames' latent points) calls conditional() each frame before PoseSolver::solve(). Fixed buffers
// sized in create(); conditional() allocates nothing.
#pragma once

#include <span>
#include <vector>

#include "anima/constraints/pose_solver.h"
#include "anima/core/result.h"
#include "anima/latent/model.h"
#include "anima/latent/predict.h"

namespace anima::constraints {

class LatentPrior {
 public:
  static constexpr float kConstantWeight = 1e4f;

  // `model` and `skeleton` must outlive the prior; the model must be trained on this skeleton.
  static Result<LatentPrior> create(const latent::LatentModel& model, const Skeleton& skeleton);

  // Writes μ (the conditional mean, as a local pose; the root joint keeps `pose`'s horizontal
  // translation and yaw) into `pose` and sets the solver's weights from σ. `previous` is the pose
  // displayed last frame. Returns σ, or a negative value (nothing written) on a size mismatch.
  double conditional(std::span<const float> x_t, std::span<const float> x_prev,
                     std::span<const Transform> previous, std::span<Transform> pose,
                     PoseSolver& solver);

 private:
  const latent::LatentModel* model_ = nullptr;
  const Skeleton* skeleton_ = nullptr;
  latent::LatentWorkspace ws_;
  std::vector<float> reference_, y_prev_, y_;
  std::vector<float> w2_;  // per joint: mean W² of its quaternion channels (0: constant)
  float root_w2_ = 0.0f;
};

}  // namespace anima::constraints
