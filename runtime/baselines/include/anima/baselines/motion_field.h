// Baseline (b) of Levine et al. 2012's Fig. 6: a motion-field controller after Lee, Wampler,
// Bernstein, Popović and Popović, "Motion Fields for Interactive Character Animation" (SIGGRAPH
// Asia 2010). A motion state is a pose with its velocity (here: the pose, the pose one step
// earlier and the root motion between them, ExampleSet features). Its k nearest example frames
// with inverse-square weights w define the passive motion; an action is a blend of the
// neighbours' velocities: action 0 blends with w, action i (1..k) with (w + e_i)/2, i.e. half the
// weight on neighbour i. The next pose applies the blended per-joint velocity (log-map rotation
// deltas and translation deltas, local space) to the current pose and is pulled by `pull` towards
// the blend of the neighbours' next poses (Lee et al. blend velocities and keep the motion near
// the data; the pull is that correction, exposed). The root moves by the blended root motion.
// Control: greedy over the k + 1 actions of reward + γ V̂(next state, θ'), V̂ the inverse-square
// weighted value of the next state's k nearest examples, interpolated over the θ grid
// (bake/baselines computes the values by value iteration over the example states).
//
// MotionFieldMethod is a MotionMethod reading a HeadingTask; it steps at the examples' rate (30
// Hz) and, at other frame rates, steps whenever a step's time has accumulated and shows the
// latest state (no interpolation). Allocation-free per advance, deterministic.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "anima/baselines/examples.h"
#include "anima/character/method.h"

namespace anima::baselines {

inline constexpr int kMaxFieldNeighbours = 16;

struct FieldParams {
  int neighbours = 8;      // k
  float pull = 0.1f;       // per step, towards the neighbours' next poses (0 = pure velocity blend)
  float discount = 0.98f;  // γ per step, as the latent controller
  float kappa = 2.0f;      // reward sharpness
  int grid = 16;           // θ cells
};

struct FieldNeighbours {
  int count = 0;
  int index[kMaxFieldNeighbours] = {};
  float weight[kMaxFieldNeighbours] = {};
};

// A motion state; make with MotionField::make_state (sized buffers).
struct FieldState {
  std::vector<Transform> pose, previous;
  RootDelta step_in;
  std::vector<float> features;
};

class MotionField {
 public:
  MotionField() = default;
  static Result<MotionField> create(const ExampleSet& examples, const FieldParams& params = {});

  const ExampleSet& examples() const { return *examples_; }
  const FieldParams& params() const { return params_; }
  HeadingGrid grid() const { return HeadingGrid{params_.grid}; }
  int action_count() const { return params_.neighbours + 1; }

  FieldState make_state() const;
  void example_state(int i, FieldState& s) const;
  void neighbours(std::span<const float> features, FieldNeighbours& nb) const;
  // The state after `action` from s (nb = s's neighbours); out must not alias s. `root` gets the
  // root motion of the step.
  void step(const FieldState& s, const FieldNeighbours& nb, int action, FieldState& out,
            RootDelta& root, FeatureWorkspace& ws) const;
  // V̂ at a state with neighbours nb and task θ; values: size() x grid.
  float value(const FieldNeighbours& nb, float theta, std::span<const float> values) const;

 private:
  const ExampleSet* examples_ = nullptr;
  FieldParams params_;
};

class MotionFieldMethod final : public MotionMethod {
 public:
  // `field` and `values` (examples x grid, from bake/baselines) must outlive the method; reset()
  // starts at example `start`.
  MotionFieldMethod(const MotionField& field, std::span<const float> values, int start = 0);
  const char* name() const override { return "motion field"; }
  void reset() override;
  bool advance(float dt, const Task& task, const RootState& root, std::span<Transform> local_pose,
               RootDelta& delta) override;
  MethodStatus status() const override;
  int last_action() const { return action_; }

 private:
  bool step(float theta, RootDelta& root);

  const MotionField* field_;
  std::span<const float> values_;
  int start_;
  FieldState cur_, best_, trial_;
  FieldNeighbours nb_, trial_nb_;
  FeatureWorkspace ws_;
  float phase_ = 1.0f;  // fraction of a step accumulated
  int action_ = 0;
};

// Checks values.size() == examples x grid and a start in range.
Result<std::unique_ptr<MotionFieldMethod>> make_motion_field_method(const MotionField& field,
                                                                    std::span<const float> values,
                                                                    int start = 0);

}  // namespace anima::baselines
