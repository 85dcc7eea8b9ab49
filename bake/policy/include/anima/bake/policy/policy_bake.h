// Policy bake (Levine et al. 2012 §5.4-§5.5): value iteration over samples of the latent state
// (x, ẋ) crossed with a grid over the task parameters θ, then Bellman-error refinement, giving the
// PLCY section a runtime LatentController (anima/control/controller.h) steers with.
//
// Transitions (the 17 actions of every sample, their rewards, successor neighbours and θ
// interpolation weights) are computed once per refinement step with the exact predictor; each
// sweep is then a gather-and-max over them, parallel over samples. Refinement runs the runtime
// controller from random starts, weights each visited state by its Bellman error, clusters them by
// EM with fixed widths and adds the cluster centres as samples (docs/controllers.md). After the
// first value iteration the bake fits the pose-variance expansion the runtime's local predictor
// scores candidates with (fit_pose_expansion; PLCY v3), so the refinement rollouts use it too.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "anima/bake/pack_writer.h"
#include "anima/control/control.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"

namespace anima::bake::policy {

struct PolicyProgress {
  const char* phase = "";  // "transitions", "sweep", "expansion", "rollouts", "clustering", "done"
  int refine_step = 0;     // 0 = the initial value iteration, then 1 .. refine_steps
  int refine_steps = 0;
  int sweep = 0;
  double residual = 0.0;   // max |V_{k+1} - V_k| over samples and cells
  int samples = 0;
  int anchors_done = 0, anchors = 0;  // "expansion": pose-variance anchors fitted so far / in all
  double elapsed_seconds = 0.0;
};

struct PolicyBakeOptions {
  control::TaskKind task = control::TaskKind::kHeading;
  // Strike task (docs/controllers.md, "Strike task"): the striking joint (--set joint=NAME) and
  // its chain from the root, which resolve_strike_joint fills from the pack's skeleton.
  std::string joint;
  std::vector<int32_t> strike_chain;
  float strike_kappa = 5.0f;           // R = exp(-strike_kappa · d), d in m
  float strike_speed = 0.0f;           // v_min (m/s); 0: strike_speed_fraction · peak speed
  float strike_speed_fraction = 0.3f;  // ... of the joint over all example clips
  int distance_grid = 5;               // θ[0] grid: target distance (m) over [min, max]
  float distance_min = 0.2f, distance_max = 1.0f;
  int angle_grid = 9;                  // θ[1] grid: target angle over [-angle_range, angle_range]
  float angle_range = 1.5707964f;      // rad; >= π: a periodic grid over [-π, π)
  control::PolicyParams params;  // params.c_y is the factor of 1/μσ here (0.04)
  // μσ of c_y = c_y / μσ: "examples" (the paper: mean s² at the example points) or "midpoints"
  // (mean s² halfway between consecutive example frames; docs/controllers.md explains why).
  bool quality_midpoints = true;
  double step_floor = 1.0;       // dynamics floor = (step_floor · mean example step)²; 0 = paper
  int grid = 16;                 // θ grid points (heading: periodic over [-π, π))
  float velocity_weight = 0.5f;  // ẋ scale = this · rms(x - x̄) / rms(ẋ) over the examples ...
  float velocity_scale = 0.0f;   // ... unless > 0: the scale itself
  int max_sweeps = 3000;
  double tolerance = 1e-3;       // stop sweeping when the residual falls below
  int refine_steps = 4;
  int rollouts = 50;
  int rollout_steps = 200;
  int task_change_steps = 60;    // rollouts pick a new random heading this often
  double new_samples = 0.5;      // per refinement step, this fraction of the example count
  int em_iterations = 10;
  double em_width = 1.0 / 16.0;  // cluster variance = this · mean |ẋ|² of its members
  double refine_max_variance = 0.0;  // drop new samples with s²(x)/μσ above this; 0: keep all
  control::Predictor rollout_predictor = control::Predictor::kLocal;
  // The pose-variance expansion (control::PoseExpansion, docs/controllers.md "Pose variance by
  // per-anchor polynomial expansions"), fitted after the first value iteration so that the
  // refinement rollouts already run the runtime's predictor. Degree 0: none (the runtime then
  // uses the branch and bound on the exact s²); -1: 8 for a heading task, 0 for a strike task
  // (on the strikes model, q = 5, degree 8 was measured less faithful than the branch and bound).
  int pose_degree = -1;
  // Radius: pose_radius when > 0, else pose_radius_margin x the pose_radius_quantile quantile of
  // the distance from each candidate action (kLocal) to the anchor nearest its state's dynamics
  // mean, over the states of every sample of the first value iteration and of one set of
  // rollouts (rollouts x rollout_steps) with those values.
  double pose_radius = 0.0;
  double pose_radius_quantile = 0.999;
  double pose_radius_margin = 1.1;
  int pose_anchors = 0;              // 0: every training frame; else a farthest-point subset
  double pose_oversample = 3.0;      // fit points per basis function (uniform in the unit ball)
  int threads = 0;               // 0: hardware concurrency
  uint64_t seed = 1;
  std::function<void(const PolicyProgress&)> progress;
};

// key=value setter for the manifest and --set; the keys are policy_option_keys().
Result<void> set_policy_option(PolicyBakeOptions& options, std::string_view key,
                               std::string_view value);
std::string policy_option_help();
// Fills options.strike_chain with the joints from the root to the joint named options.joint.
Result<void> resolve_strike_joint(PolicyBakeOptions& options, const Skeleton& skeleton);
std::vector<std::string> policy_option_keys();

struct RefineStat {
  int samples = 0;
  int sweeps = 0;
  double residual = 0.0;
  double mean_bellman_error = 0.0;  // over the rollout states that chose this step's new samples
  int added = 0;
  double seconds = 0.0;             // wall time of this step (transitions + sweeps + refinement)
  // Diagnostics (docs/controllers.md "Refinement"): the mean V̂ over the example samples' cells
  // after this step's sweeps; of the samples the previous step added, after these sweeps; and of
  // this step's new samples: their k-NN estimate when added, s²(x)/μσ and |ẋ| / mean example |ẋ|.
  double example_value = 0.0, previous_added_value = 0.0;
  double added_estimate = 0.0, added_variance = 0.0, added_speed = 0.0;
  // This step's rollouts: the fraction of candidates whose s² fell back to the exact one
  // (outside the expansion's radius; 0 without an expansion).
  double pose_fallback_fraction = 0.0;
};

// How the pose-variance expansion was fitted (PolicyBakeResult::expansion).
struct ExpansionStat {
  int degree = 0, terms = 0, anchors = 0, fit_points = 0;
  double distance_quantile = 0.0, distance_max = 0.0;  // candidate -> anchor, over the samples
  double radius = 0.0;
  double seconds = 0.0;
  // c_y |fit - exact s²| at held-out points uniform in every anchor's ball (as many as terms/4).
  double heldout_mean_error = 0.0, heldout_max_error = 0.0;
};

struct PolicyBakeResult {
  control::PolicyDesc desc;
  double mu_sigma = 0.0;            // the μσ used (see quality_midpoints)
  double mu_sigma_examples = 0.0;   // mean s² at the example points (the model's μσ)
  double strike_peak_speed = 0.0;   // strike task: the joint's peak speed over the examples (m/s)
  std::vector<RefineStat> steps;  // the initial value iteration, then each refinement step
  ExpansionStat expansion;        // degree 0: none fitted
  double seconds = 0.0;
};

// Bakes a policy for `model` (named `model_name`, the LATM section the policy binds to).
Result<PolicyBakeResult> bake_policy(const latent::LatentModel& model, std::string model_name,
                                     const PolicyBakeOptions& options);

// Fits the pose-variance expansion of options.pose_degree for `policy` (bound without one):
// anchors, radius (from the candidate actions of `states`, (x, ẋ) pairs of 2q floats), and per
// anchor the least-squares coefficients of the exact s² at the shared fit points, parallel over
// `threads`; progress(anchors done, anchors).
Result<control::PoseExpansion> fit_pose_expansion(const control::Policy& policy,
                                                  const PolicyBakeOptions& options,
                                                  std::span<const float> states, int threads,
                                                  ExpansionStat& stat,
                                                  const std::function<void(int, int)>& progress = {});

std::vector<std::byte> encode_policy(const control::PolicyDesc& desc);
// Adds PLCY section `name`; refuses a description the runtime decoder would refuse.
Result<void> add_policy(PackWriter& writer, std::string name, const control::PolicyDesc& desc);

// A bake summary as JSON (options, per-step statistics, timings).
std::string policy_report_json(const PolicyBakeResult& result, const PolicyBakeOptions& options);

}  // namespace anima::bake::policy
