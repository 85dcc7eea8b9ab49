// The evaluation harness of latent controllers (docs/controllers.md): rollouts of a controller
// at 30 Hz with the task changed at random every few seconds (or from a script), over several
// seeds, measuring what the paper's Fig. 6 measures (accumulated task reward without R_Q, heading
// error after a change) and the motion's quality (mean pose-GP variance, foot skate).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "anima/control/controller.h"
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
};

struct EvalRollout {
  double reward = 0.0;          // Σ R over the steps (task reward only, no R_Q)
  double mean_variance = 0.0;   // mean exact s²(x_t) / μσ along the rollout
  double skate = 0.0;           // mean horizontal speed of planted toes (m/s)
};

struct EvalResult {
  std::vector<EvalRollout> rollouts;
  double reward_mean = 0, reward_std = 0, variance_mean = 0, skate_mean = 0;
  std::vector<double> curve;  // mean |heading error| (rad) k steps after a change, k = 0..
  double seconds_per_step = 0;  // controller step cost measured during the run
};

// Runs `policy` on `skeleton` (the policy's model's joint count).
Result<EvalResult> evaluate_policy(const control::Policy& policy, const Skeleton& skeleton,
                                   const EvalOptions& options);

// Parses a task script: a header line, then "t,heading" rows (seconds, radians, t increasing).
Result<std::vector<TaskChange>> parse_task_script(const std::string& text, const std::string& where);

}  // namespace anima::bake::policy
