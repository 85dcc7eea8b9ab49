// Training the latent model: PCA initialisation and L-BFGS (LBFGS++) over X and every
// hyperparameter in log space (Levine et al. 2012 §4.3).
//
// initial_parameters(): X from PCA of the W-scaled poses (each channel divided by its standard
// deviation, the top `latent_dim` principal components, rescaled so the first has standard
// deviation `init_scale`), plus a tiny seeded jitter so coincident frames (loop ends, mirrored
// copies) do not start on top of each other; W from 1 / std per channel; α, β from the initial
// X's spread. train(): maximises the objective with L-BFGS (m = 8, backtracking line search with
// the Wolfe condition) until max_iterations, a relative gradient norm below
// gradient_tolerance, a relative objective change below function_tolerance over 10 iterations,
// or max_seconds. Every accepted iteration's objective is recorded; L-BFGS's sufficient-decrease
// condition makes the sequence non-decreasing (the log posterior never gets worse). The result is
// the best point evaluated. Deterministic for a given seed, data and build; single-threaded.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "anima/bake/latent/objective.h"
#include "anima/core/result.h"

namespace anima::bake::latent {

struct InitOptions {
  uint64_t seed = 1;
  double init_scale = 1.0;  // standard deviation of the first latent dimension
  double jitter = 1e-3;     // relative to init_scale
  // PCA of the poses with each clip's mean removed, so that the clips start on top of each other
  // (a constant offset between clips, e.g. a mirrored copy's, does not get the first dimension).
  bool clip_centred = false;
};

struct TrainProgress {
  int iteration = 0;
  int max_iterations = 0;
  int evaluations = 0;
  double objective = 0.0;  // log posterior (higher is better)
  double gradient_norm = 0.0;
  double elapsed_seconds = 0.0;
};

struct TrainOptions {
  int max_iterations = 300;
  double gradient_tolerance = 1e-5;  // |g| <= tol * max(1, |params|)
  double function_tolerance = 1e-7;  // relative change over 10 iterations
  double max_seconds = 0.0;          // 0: no limit
  std::function<void(const TrainProgress&)> progress;  // called after each accepted iteration
};

struct TrainResult {
  std::vector<double> params;
  TermValues initial_terms;
  TermValues final_terms;
  int iterations = 0;
  int evaluations = 0;
  double seconds = 0.0;      // wall time of the optimisation (initial and final evaluation excluded)
  double cpu_seconds = 0.0;  // process CPU time over the same span (every thread)
  std::string stop_reason;
  std::vector<double> history;  // objective after each accepted iteration (history[0]: start)
};

std::vector<double> initial_parameters(const Objective& objective, const InitOptions& options);

Result<TrainResult> train(const Objective& objective, std::vector<double> params,
                          const TrainOptions& options);

// For a tool's main(), before training: every objective evaluation allocates and frees several
// N x N matrices (25 MB each at N = 1,773), which glibc's malloc hands back to the kernel and
// then faults in again (14 % of the CPU of a 60 s training set in a profile). This keeps freed
// blocks up to 32 MB (malloc's ceiling) in the heap instead. Process-wide, so a library never
// calls it for its host; a no-op where the C library is not glibc.
void retain_freed_memory();

}  // namespace anima::bake::latent
