// Switching between latent controllers (Levine et al. 2012 §6.3): a MotionMethod owning one
// LatentController per policy (walk, run, strikes, ... each over its own latent model, one
// skeleton). On a switch it
//   1. advances the old controller once more and takes the pose it shows now, y;
//   2. inverts y into the new model's latent space (latent_invert: the closest example frame, then
//      a few BFGS steps on |W (y - g_y(x))|² / (2 s²) + d/2 ln s²), and takes x_prev = x minus
//      that example frame's latent step, so the new controller continues along its data;
//      except into a strike controller with a punch or kick target (SwitcherParams::strike_entry):
//      there x, x_prev are the example step f-1 -> f of highest value V̂(x, ẋ, θ) for the target
//      (a walking pose inverts onto the strike model's kick recovery, from which a punch took
//      0.75-1.25 s to land instead of 0.23 s; docs/controllers.md), and the offset below carries
//      the whole pose difference;
//   3. sets the new controller's state (LatentController::set_state), steps it once (it shows
//      its poses one step late; without this the next frame would repeat x), and shows y on the
//      switch frame, so the shown pose does not jump;
//   4. blends: the offset c = y - g_y(x) (pose vector, the new model's hemisphere) is carried on
//      top of the new controller's pose, faded by 1 - smoothstep(t / blend_time): gone after
//      blend_time. Optionally (conditional_gain) also multiplied at each latent step by the
//      conditional mean's gain Σ12/Σ22 between the last two latent points (latent_pose_conditional,
//      §6.2: the previous shown pose's deviation decays as the model's covariance says). On the
//      default models that gain is ~0 between consecutive steps (the pose GP's noise is tiny, so
//      consecutive points barely covary a posteriori): the offset vanishes in one step and the
//      pop comes back, which is why it is off by default (docs/controllers.md).
// Allocation-free and deterministic per advance (buffers are sized at construction); the
// policies and models are shared read-only. docs/controllers.md measures the pop.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "anima/control/controller.h"

namespace anima::control {

struct SwitcherParams {
  float blend_time = 0.4f;        // s, the longest the old pose's offset stays visible (0: none)
  int inversion_iterations = 8;   // BFGS steps of the latent inversion
  bool conditional_gain = false;  // also decay the offset by the conditional mean's gain (off:
                                  // ~0 on the default models, see above)
  // Entering a strike controller (TaskKind::kStrike) with a punch or kick target: start on the
  // example frame of highest value V̂(x, ẋ, θ) for that target instead of inverting the shown
  // pose (the inversion of a walking pose lands on the strike model's kick recovery, far from a
  // strike that lands); the pose difference y - g_y(x) is blended out as after an inversion.
  bool strike_entry = true;
  ControllerParams controller;    // for every controller (start_sample is per policy's samples)
};

// The last switch, for HUDs and tests.
struct SwitchInfo {
  int switches = 0;           // since reset
  int from = -1, to = -1;     // controller indices
  int start_frame = -1;       // the new model's example frame the inversion started from (or the
                              // strike entry frame)
  int iterations = 0;         // BFGS iterations it took
  double objective = 0.0;     // inversion objective at the answer
  bool strike_entry = false;  // started on the strike entry frame (no inversion; SwitcherParams)
  float elapsed = 0.0f;       // s since the switch
  float weight = 0.0f;        // fade weight of the offset now (0 once the blend is over)
};

class ControllerSwitcher : public MotionMethod {
 public:
  const char* name() const override { return "latent controller switcher"; }
  // All controllers back to their start state, controller 0 active, no blend.
  void reset() override;
  bool advance(float dt, const Task& task, const RootState& root, std::span<Transform> local_pose,
               RootDelta& delta) override;
  MethodStatus status() const override;

  int count() const { return int(controllers_.size()); }
  int active() const { return active_; }
  // Switch to controller `index` at the next advance (a no-op when it is already active);
  // false when out of range.
  bool request(int index);
  // Makes controller `index` active now, with no switch: no inversion, no blend, no pending
  // request; the controller keeps its state. For a caller that starts the switcher from another
  // method's pose (and sets the controller's state or smooths that jump itself); false when out
  // of range.
  bool activate(int index);
  // activate(index), and where the strike entry applies (SwitcherParams::strike_entry: a strike
  // controller, a punch or kick target in `task`) also sets the controller's state to the entry
  // frame for the target, with the root at `root`. Returns false when out of range.
  bool activate(int index, const Task& task, const RootState& root);
  LatentController& controller(int index) { return *controllers_[size_t(index)]; }
  const LatentController& controller(int index) const { return *controllers_[size_t(index)]; }
  const SwitchInfo& last_switch() const { return info_; }

  // Use make_controller_switcher.
  ControllerSwitcher(const Skeleton& skeleton, std::span<const Policy* const> policies,
                     const SwitcherParams& params);

 private:
  bool do_switch(float dt, const Task& task, const RootState& root, std::span<Transform> local_pose,
                 RootDelta& delta);
  void update_gain(int index);
  // The strike entry frame for controller `index` with the root at `root`
  // (SwitcherParams::strike_entry), or -1 when it does not apply.
  int strike_entry(int index, const Task& task, const RootState& root);

  const Skeleton* skeleton_;
  SwitcherParams params_;
  std::vector<std::unique_ptr<LatentController>> controllers_;
  std::vector<latent::LatentWorkspace> workspaces_;  // one per controller's model
  std::vector<std::vector<float>> references_;       // each model's mean pose (hemisphere)
  int active_ = 0, pending_ = -1;
  SwitchInfo info_;
  bool blending_ = false;
  int blend_steps_ = 0;  // the new controller's step count when the offset was last updated
  std::vector<float> offset_, y_, mean_t_, mean_p_, probe_, mu_;
  std::vector<Transform> scratch_;
  ControlWorkspace value_ws_;  // estimate_value's argument (kExact does not use it)
};

// Refuses an empty list, a null policy, or a policy whose model has another joint count than the
// skeleton.
Result<std::unique_ptr<ControllerSwitcher>> make_controller_switcher(
    const Skeleton& skeleton, std::span<const Policy* const> policies,
    const SwitcherParams& params = {});

}  // namespace anima::control
