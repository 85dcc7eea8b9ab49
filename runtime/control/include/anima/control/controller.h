// The latent controller as a motion method (Levine et al. 2012 §5.4, Appendix A): every
// 1/30 s it builds the 17 actions of its latent state, picks argmax R + R_Q + γ V̂ for the task
// (a HeadingTask, the desired world heading, for a heading policy; a StrikeTask's target for a
// strike policy), steps to the chosen latent point, integrates the
// root motion of g_ẏ and outputs the pose g_y. At other frame rates the pose and root motion are
// interpolated between the last two steps (the pose shown lags the latest step by up to one
// step). Allocation-free and deterministic per advance; many controllers may share one Policy and
// LatentModel across threads.
#pragma once

#include <memory>

#include "anima/character/method.h"
#include "anima/control/control.h"
#include "anima/core/result.h"

namespace anima::control {

struct ControllerParams {
  Predictor predictor = Predictor::kLocal;
  int start_sample = 0;  // latent state after reset(): this policy sample's (x, ẋ)
};

// What the controller did at its last step, for HUDs, tests and the evaluation.
struct ControllerStatus {
  int steps = 0;                           // latent steps since reset
  Choice choice;                           // the chosen action and its score
  int action_count = 0;
  float theta[kMaxTaskDims] = {};          // task parameters in the root frame at that step
  float x[latent::kMaxLatentDim] = {};     // latent state x_t after the step
  float x_prev[latent::kMaxLatentDim] = {};
  float root[3] = {};                      // root velocity of the step (local x, z m/s, yaw rad/s)
  float pose_variance = 0.0f;              // s²(x_t) of the shown pose
  int exact_evaluations = 0;               // exact pose variances the step evaluated (kLocal)
  // kLocal with a PoseExpansion: candidates outside the anchor's radius (their s² was exact;
  // also counted in exact_evaluations).
  int pose_fallbacks = 0;
};

class LatentController : public MotionMethod {
 public:
  const char* name() const override { return "latent controller"; }
  void reset() override;
  bool advance(float dt, const Task& task, const RootState& root, std::span<Transform> local_pose,
               RootDelta& delta) override;
  MethodStatus status() const override;

  const ControllerStatus& controller_status() const { return status_; }
  // The candidates of the last step (status().choice.action indexes them), for HUDs.
  const ActionSet& last_actions() const { return actions_; }
  const Policy& policy() const { return *policy_; }
  // One latent step at the controller rate from task parameters theta (root frame): exposed for
  // the bake's rollouts and the evaluation. Updates the latent state and status.
  bool step(std::span<const float> theta);
  // Sets the latent state directly (x_t, x_{t-1}); e.g. after latent inversion on a switch.
  bool set_state(std::span<const float> x, std::span<const float> x_prev);

  // Use make_latent_controller.
  LatentController(const Skeleton& skeleton, const Policy& policy, const ControllerParams& params);

 private:
  void show(std::span<Transform> local_pose, float fraction);

  const Skeleton* skeleton_;
  const Policy* policy_;
  ControllerParams params_;
  ControlWorkspace ws_;
  ActionSet actions_;
  ControllerStatus status_;
  std::vector<float> y_prev_, y_cur_, y_mix_;
  float phase_ = 0.0f;  // fraction of the current step interval already shown
  float step_root_[3] = {};
};

// A controller posing `skeleton` (which must outlive it, e.g. CharacterModel::skeleton()); refuses
// a skeleton whose joint count differs from the policy's model's.
Result<std::unique_ptr<LatentController>> make_latent_controller(const Skeleton& skeleton,
                                                                  const Policy& policy,
                                                                  const ControllerParams& params = {});

}  // namespace anima::control
