// ConstraintStage: the constraints stage of a Character (PoseConstraint) in one piece, on any
// method's output: optionally the conditional mean of a LatentController's latent model (Levine et
// al. 2012 §6.2), then the foot-skate cleanup, then the constrained pose solve (§6.1) with up to
// PoseSolver::kMaxConstraints constraints the host edits between frames.
//
//   stage.set_controller(&controller);     // the character's LatentController (null: none)
//   character.set_constraint(&stage);
//   stage.constraints()[0] = {...}; stage.set_count(1);
//
// With a controller and `conditional` on, μ is the controller's pose plus the deviation of last
// frame's *displayed* pose from last frame's controller pose, decayed by the model's gain
// Σ12/Σ22 of the latent step it moved along (LatentPrior::carry): at the controller's 30 Hz this
// is exactly g_y(x) + Σ12/Σ22 (y_prev - g_y(x_prev)) for the pair of latent points the shown pose
// last moved along; at other frame rates the gain is split by the fraction of each step the frame
// covers (gain^fraction per step). The metric is the model's W²/(4σ) with σ = Σ11 - Σ12²/Σ22.
// Without a controller, or with `conditional` off, μ is the method's pose and the metric the
// solver's default (the clip-pose metric). The gain is clamped to [min_gain, 1]. A controller
// reset is noticed (its step count falls); after LatentController::set_state call reset().
//
// The cleanup (when the skeleton has legs) sees μ, so its contact release tests the desired
// velocity under the conditional mean, as the paper's does. The cleanup's own leg edits are not
// carried (unless carry_cleanup): the cleanup re-solves the legs every frame, and carrying its
// locked-leg angles past a release put a foot 6 cm into the floor on the default walk controller
// (docs/constraints.md); the solver's constraints are carried on every joint. Costs per frame: the solve and the
// cleanup, plus one O(N²) product per controller step (N training frames; the last step's terms
// are kept as the new x_prev's, latent::PosePointTerms).
// Allocation-free and deterministic per frame; buffers sized in create().
#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "anima/character/frame.h"
#include "anima/constraints/foot_cleanup.h"
#include "anima/constraints/latent_prior.h"
#include "anima/constraints/pose_solver.h"
#include "anima/control/controller.h"
#include "anima/core/result.h"

namespace anima::constraints {

struct StageOptions {
  SolverParams solver;
  FootCleanupParams cleanup;
};

class ConstraintStage final : public PoseConstraint {
 public:
  // `skeleton` must outlive the stage. The cleanup is present when FootCleanup::find_legs finds
  // legs in it.
  static Result<ConstraintStage> create(const Skeleton& skeleton, const StageOptions& options = {});

  // The controller driving the character (must outlive its use; null: none). Refused when its
  // latent model is for another joint count. Forgets the carried deviation.
  Result<void> set_controller(const control::LatentController* controller);
  const control::LatentController* controller() const { return controller_; }

  // Switches (take effect next frame).
  bool cleanup_on = true;
  bool conditional = true;  // the conditional mean and the model's metric when a controller is set
  // Lower bound of the per-step gain (0: the paper's Σ12/Σ22, clamped to [0, 1]). On the default
  // walk model that gain is erratic, 0.21 on average and a third of the steps below 0, so a
  // deviation is gone within two steps; a floor such as 0.85 makes the return last about 0.5 s.
  float min_gain = 0.0f;
  // Carry the cleanup's leg edits in the displayed pose too (the literal form; see above).
  bool carry_cleanup = false;

  std::span<Constraint> constraints() { return slots_; }
  int count() const { return count_; }
  void set_count(int n) { count_ = n < 0 ? 0 : (n > PoseSolver::kMaxConstraints ? PoseSolver::kMaxConstraints : n); }

  PoseSolver& solver() { return *solver_; }
  const PoseSolver& solver() const { return *solver_; }
  FootCleanup* cleanup() { return cleanup_ ? &*cleanup_ : nullptr; }
  const FootCleanup* cleanup() const { return cleanup_ ? &*cleanup_ : nullptr; }
  // Last frame's conditional: the gain applied to the deviation and σ (0 / 0 without one).
  double gain() const { return gain_; }
  double variance() const { return variance_; }

  const char* name() const override { return "constraint stage"; }
  void reset() override;
  FrameStatus apply(float dt, const Task& task, const RootState& root,
                    std::span<Transform> local_pose) override;

 private:
  struct Segment {  // one controller step's pair of latent points and its covariance
    double gain = 0.0, variance = 0.0;
  };
  void follow_controller(float dt);  // segment bookkeeping: sets gain_ and variance_

  const Skeleton* skeleton_ = nullptr;
  std::optional<PoseSolver> solver_;
  std::optional<FootCleanup> cleanup_;
  std::optional<LatentPrior> prior_;
  const control::LatentController* controller_ = nullptr;
  latent::PosePointTerms at_x_, at_prev_;  // pose-GP terms of the controller's x and x_prev
  std::vector<float> default_weights_;
  std::vector<int> leg_joints_;        // the cleanup's hips, knees, ankles and toes
  std::vector<Transform> legs_before_, displayed_;  // the legs before the cleanup; the carried pose
  float default_root_weight_ = 0.0f;
  std::array<Constraint, PoseSolver::kMaxConstraints> slots_{};
  int count_ = 0;
  // Controller steps seen: the current segment (x_prev -> x) and the one before it.
  int steps_ = -1;
  float phase_ = 0.0f;  // fraction of the current segment shown (mirrors the controller)
  Segment current_, before_;
  double gain_ = 0.0, variance_ = 0.0;
  bool weights_default_ = true;
};

}  // namespace anima::constraints
