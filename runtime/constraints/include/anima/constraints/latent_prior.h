// μ and σ of the constrained pose from a latent model (Levine et al. 2012 §6.2): the pose at
// x_t conditioned on the previous *displayed* (constrained) pose y_{t-1} at x_{t-1}, so that a
// deviation a constraint caused decays smoothly back to g_y(x_t) when the constraint lets go
// instead of snapping back. The solver's metric becomes the model's: joint j's weight is
// W_c² / (4 σ) averaged over its four quaternion channels (a rotation of θ moves a unit
// quaternion by θ/2), the root translation's W_0² / σ from the root height channel; channels the
// model holds constant get `constant_weight`.
//
// A host playing a clip the model was trained on (with the training frames' latent points)
// calls conditional() each frame before PoseSolver::solve(); a LatentController's output goes
// through carry() (ConstraintStage does this). Fixed buffers sized in create(); nothing per frame
// allocates.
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

  // The same conditional mean in deviation form, for a pose stream that already follows g_y
  // between latent points (a LatentController's output, ConstraintStage): `pose` holds the
  // stream's pose on entry and μ = pose + gain (previous displayed - previous stream pose) on
  // return, in pose-vector space; the root's horizontal place and yaw, which the pose vector
  // leaves out, carry their deviation by the same gain. `gain` is the
  // deviation's decay over this frame (latent_pose_covariance's Σ12/Σ22, raised to the fraction of
  // a latent step the frame covers), `variance` σ sets the solver's weights. The first frame
  // after forget() carries nothing. Call displayed() with the pose shown after the solve.
  // Returns false (nothing written) on a size mismatch.
  bool carry(double gain, double variance, std::span<Transform> pose, PoseSolver& solver);
  void displayed(std::span<const Transform> pose);
  void forget() { carrying_ = false; }
  // The solver's weights from σ: W_c² / (4 σ) per joint, W_0² / σ for the root translation.
  void set_weights(double variance, PoseSolver& solver) const;

 private:
  void write_pose(std::span<Transform> pose) const;  // y_ into pose, keeping its root's place and yaw

  const latent::LatentModel* model_ = nullptr;
  const Skeleton* skeleton_ = nullptr;
  latent::LatentWorkspace ws_;
  std::vector<float> reference_, y_prev_, y_;
  std::vector<float> stream_prev_, shown_prev_;  // carry(): last frame's stream and shown poses
  glm::vec2 stream_root_{0.0f}, shown_root_shift_{0.0f};  // the root's horizontal place (x, z)
  float stream_yaw_ = 0.0f, shown_yaw_shift_ = 0.0f;      // and yaw, shown less stream
  bool carrying_ = false;
  std::vector<float> w2_;  // per joint: mean W² of its quaternion channels (0: constant)
  float root_w2_ = 0.0f;
};

}  // namespace anima::constraints
