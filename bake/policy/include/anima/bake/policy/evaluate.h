// The evaluation harness of locomotion methods (docs/controllers.md "Evaluation" and
// "Baselines"): rollouts of any MotionMethod that reads a HeadingTask, at 30 Hz through the frame
// stages (advance, optional foot cleanup, root integration), with the desired heading changed at
// random every few seconds (seeded: every method gets the same changes for the same seed) or from
// a script, over several seeds. Every method is measured the same way, from what it outputs (its
// root track and poses):
//   - task reward: Σ exp(-κ |wrap(direction of the frame's root displacement - heading)|) per
//     step (the latent controllers' task reward without R_Q, on the root track);
//   - heading error of the root displacement after a change, per step (a curve), and the time
//     until it is first within 10°;
//   - pose quality: the pose-GP variance of the shown pose in units of the model's μσ, for latent
//     methods only (NaN otherwise, see EvalSubject::pose_variance);
//   - foot skate: horizontal toe displacement per contact frame (cm), the pose placed at the root
//     it is shown at; with `cleanup` also after a FootCleanup in the same rollouts;
//   - step cost: wall time of the method's advance().
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "anima/character/method.h"
#include "anima/constraints/foot_cleanup.h"
#include "anima/control/controller.h"
#include "anima/core/clip.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"
#include "anima/latent/predict.h"

namespace anima::bake::policy {

struct TaskChange {
  float t = 0.0f;        // seconds from the rollout's start
  float heading = 0.0f;  // world heading (rad)
};

// A strike target from a script: from time t (seconds) on, strike at (x, z) (world metres; the
// rollout starts at the origin facing +Z).
struct StrikeChange {
  float t = 0.0f;
  glm::vec2 target{0.0f};
};

struct EvalOptions {
  int steps = 1000;
  int seeds = 20;
  int first_seed = 0;  // rollouts use seeds first_seed .. first_seed + seeds - 1
  float change_min = 2.0f;  // s, random task changes every [change_min, change_max] seconds
  float change_max = 5.0f;
  std::vector<TaskChange> script;  // non-empty: replaces the random changes (every seed)
  std::vector<StrikeChange> strike_script;  // strike policies: non-empty replaces the random targets
  control::ControllerParams controller;  // evaluate_policy only
  float rate = 30.0f;       // steps per second
  float kappa = 2.0f;       // reward sharpness (evaluate_policy: the policy's)
  float speed = 1.3f;       // HeadingTask::speed asked for (methods that read it)
  float curve_seconds = 3.0f;  // heading error after a change, sampled per step up to this
  float reach_degrees = 10.0f;  // time until the heading error is first within this
  float contact_height = 0.05f;  // m, a toe below this is planted (foot skate)
  bool cleanup = false;          // also run each pose through a FootCleanup (legs by joint names)
  constraints::FootCleanupParams cleanup_params;
  // With cleanup: run it as the runtime's ConstraintStage instead (the conditional mean of a
  // LatentController's own model given the pose displayed last step, then the same cleanup).
  bool stage = false;
  bool record = false;           // keep one seed's rollout as a clip (cleaned with cleanup)
  int record_seed = 0;           // which seed (first_seed by default)
};

// One method under evaluation.
class EvalSubject {
 public:
  virtual ~EvalSubject() = default;
  virtual std::string name() const = 0;
  // A fresh method for one rollout, in its initial state; `seed` may choose where it starts (the
  // same seed gives the same start).
  virtual Result<std::unique_ptr<MotionMethod>> make(int seed) const = 0;
  // Pose-GP variance / μσ of the pose `method` just showed; NaN: not a latent method.
  virtual double pose_variance(const MotionMethod&) const { return std::numeric_limits<double>::quiet_NaN(); }
  // The method's own task reward for its steps during the advance just made (the latent
  // controller's internal reward, for cross-checking the root-track reward); NaN: none.
  virtual double own_reward(const MotionMethod&) const { return std::numeric_limits<double>::quiet_NaN(); }
  // The method's own quality term R_Q for its steps during the advance just made (the latent
  // controller's: the objective it maximises is R + R_Q); NaN: none.
  virtual double own_quality(const MotionMethod&) const { return std::numeric_limits<double>::quiet_NaN(); }
};

struct EvalRollout {
  double reward = 0.0;          // Σ R over the steps (task reward only, no R_Q), from the root track
  double own_reward = 0.0;      // Σ of EvalSubject::own_reward (NaN when the method has none)
  double own_quality = 0.0;     // Σ of EvalSubject::own_quality (NaN when the method has none)
  double mean_variance = 0.0;   // mean pose variance / μσ along the rollout (NaN: not latent)
  // Horizontal toe displacement per contact frame (a toe below contact_height in this and the
  // previous frame) in cm, the pose placed at the root it is shown at (Character's order: root
  // integrated, then the constraints): raw, and after the FootCleanup (with cleanup only).
  double skate_cm = 0.0, skate_cm_cleaned = 0.0;
  long long contact_frames = 0, contact_frames_cleaned = 0;
  int changes = 0, reached = 0;   // heading changes, and how many came within reach_degrees
  double reach_seconds = 0.0;     // Σ time to reach over the reached changes
};

struct EvalResult {
  std::string name;
  std::vector<EvalRollout> rollouts;
  double reward_mean = 0, reward_std = 0, own_reward_mean = 0, own_quality_mean = 0, variance_mean = 0;
  double skate_cm_mean = 0, skate_cm_cleaned_mean = 0;  // over all contact frames of all seeds
  double reach_seconds_mean = 0, reached_fraction = 0;  // over all changes of all seeds
  Clip rollout;  // with record: seed record_seed's shown poses and root track
  std::vector<double> curve;  // mean |heading error| (rad) k steps after a change, k = 0..
  double seconds_per_step = 0;  // the method's advance() cost measured during the run
};

// The heading changes of one seed (random every change_min..change_max s, or the script).
std::vector<TaskChange> eval_task_script(const EvalOptions& options, int seed);

// Runs `subject` on `skeleton` for options.seeds rollouts of options.steps steps.
Result<EvalResult> evaluate_method(const EvalSubject& subject, const Skeleton& skeleton,
                                   const EvalOptions& options);

// The latent controller as a subject: predictor from `params`, the start sample chosen by seed,
// pose variance exact at the shown pose's latent point, its own reward from its status.
class LatentSubject final : public EvalSubject {
 public:
  LatentSubject(const control::Policy& policy, const Skeleton& skeleton, control::ControllerParams params);
  std::string name() const override;
  Result<std::unique_ptr<MotionMethod>> make(int seed) const override;
  double pose_variance(const MotionMethod& method) const override;
  double own_reward(const MotionMethod& method) const override;
  double own_quality(const MotionMethod& method) const override;

 private:
  const control::Policy* policy_;
  const Skeleton* skeleton_;
  control::ControllerParams params_;
  mutable latent::LatentWorkspace lws_;
  mutable int last_steps_ = 0, last_quality_steps_ = 0;
};

// evaluate_method on a LatentSubject with options.controller (kappa and rate from the policy).
Result<EvalResult> evaluate_policy(const control::Policy& policy, const Skeleton& skeleton,
                                   const EvalOptions& options);

// Strike policies (task kind strike): rollouts of the LatentController driven as a MotionMethod
// by a StrikeTask (a punch request at the target) through the frame stages, with a new target
// every [change_min, change_max] seconds (EvalOptions steps, seeds, first_seed, change_*,
// controller, record, record_seed; the rest is unused), each target in reach: the striking
// joint's horizontal position at its farthest frame of a random example clip, moved by up to
// ±5 cm in x and z, placed in the character's frame at the change; or strike_script's targets
// (world frame, the same for every seed). Measures the accumulated task reward without R_Q and, per
// target, the closest horizontal joint-to-target distance and whether the joint came within
// 10 cm at no less than the policy's speed threshold (a hit).
struct StrikeEvalResult {
  double reward_mean = 0, reward_std = 0;  // Σ R per rollout over seeds
  double closest_mean = 0;                 // m, mean over targets of the closest approach
  double closest_median = 0;               // m
  double hit_rate = 0;                     // fraction of targets hit
  int targets = 0;
  double variance_mean = 0;                // mean s²(x_t) / μσ
  double seconds_per_step = 0;
  Clip rollout;  // with record: seed record_seed's shown poses and root track
};
// blind: the controller is never told the target (a StrikeTask without a target: θ stays at the
// grid's far edge straight ahead) while the same targets are scored: the chance level of the same motion.
Result<StrikeEvalResult> evaluate_strike_policy(const control::Policy& policy,
                                                const Skeleton& skeleton,
                                                const EvalOptions& options, bool blind = false);

// Parses a task script: a header line, then "t,heading" rows (seconds, radians, t increasing);
// the heading-script format of anima/bake/matching/rollout.h, parsed by it.
Result<std::vector<TaskChange>> parse_task_script(const std::string& text, const std::string& where);
// Parses a strike script: a header line, then "t,target_x,target_z" rows (seconds, world metres,
// t increasing from >= 0); errors name `where` and the line.
Result<std::vector<StrikeChange>> parse_strike_script(const std::string& text, const std::string& where);

}  // namespace anima::bake::policy
