// The evaluation harness of latent controllers (docs/controllers.md): rollouts of a controller
// at 30 Hz with the task changed at random every few seconds (or from a script), over several
// seeds, measuring what the paper's Fig. 6 measures (accumulated task reward without R_Q, heading
// error after a change) and the motion's quality (mean pose-GP variance, foot skate). With
// `cleanup` every shown pose also goes through a FootCleanup (the constraints stage of Character,
// at the root the pose is shown at) and foot skate is measured on both streams of the same
// rollout, side by side.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "anima/constraints/foot_cleanup.h"
#include "anima/control/controller.h"
#include "anima/core/clip.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"

namespace anima::bake::policy {

struct TaskChange {
  float t = 0.0f;        // seconds from the rollout's start
  float heading = 0.0f;  // world heading (rad)
};

struct EvalOptions {
  int steps = 1000;
  int seeds = 20;
  float change_min = 2.0f;  // s, random task changes every [change_min, change_max] seconds
  float change_max = 5.0f;
  std::vector<TaskChange> script;  // non-empty: replaces the random changes (every seed)
  control::ControllerParams controller;
  float curve_seconds = 3.0f;  // heading error after a change, sampled per step up to this
  float contact_height = 0.05f;  // m, a toe below this is planted (foot skate)
  bool cleanup = false;          // also run each pose through a FootCleanup (legs by joint names)
  constraints::FootCleanupParams cleanup_params;
  bool record = false;           // keep the first seed's rollout as a clip (cleaned with cleanup)
};

struct EvalRollout {
  double reward = 0.0;          // Σ R over the steps (task reward only, no R_Q)
  double mean_variance = 0.0;   // mean exact s²(x_t) / μσ along the rollout
  double skate = 0.0;           // mean horizontal speed of planted toes (m/s)
  // Horizontal toe displacement per contact frame (a toe below contact_height in this and the
  // previous frame) in cm, the pose placed at the root it is shown at (Character's order: root
  // integrated, then the constraints): raw, and after the FootCleanup (with cleanup only).
  double skate_cm = 0.0, skate_cm_cleaned = 0.0;
  long long contact_frames = 0, contact_frames_cleaned = 0;
};

struct EvalResult {
  std::vector<EvalRollout> rollouts;
  double reward_mean = 0, reward_std = 0, variance_mean = 0, skate_mean = 0;
  double skate_cm_mean = 0, skate_cm_cleaned_mean = 0;  // over all contact frames of all seeds
  Clip rollout;  // with record: the first seed's shown poses and root track
  std::vector<double> curve;  // mean |heading error| (rad) k steps after a change, k = 0..
  double seconds_per_step = 0;  // controller step cost measured during the run
};

// Runs `policy` on `skeleton` (the policy's model's joint count).
Result<EvalResult> evaluate_policy(const control::Policy& policy, const Skeleton& skeleton,
                                   const EvalOptions& options);

// Strike policies (task kind strike): rollouts with a new target every [change_min, change_max]
// seconds (EvalOptions steps, seeds, change_*, controller; the rest is unused), each target in
// reach: the striking joint's horizontal position at its farthest frame of a random example clip,
// moved by up to ±5 cm in x and z. Measures the accumulated task reward without R_Q and, per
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
};
// blind: the controller is never told the target (θ stays at the grid's far edge straight
// ahead) while the same targets are scored: the chance level of the same motion.
Result<StrikeEvalResult> evaluate_strike_policy(const control::Policy& policy,
                                                const Skeleton& skeleton,
                                                const EvalOptions& options, bool blind = false);

// Parses a task script: a header line, then "t,heading" rows (seconds, radians, t increasing).
Result<std::vector<TaskChange>> parse_task_script(const std::string& text, const std::string& where);

}  // namespace anima::bake::policy
