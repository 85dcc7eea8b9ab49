// The per-step machinery of a latent controller (Levine et al. 2012 §5.2-§5.4), shared by the
// runtime controller (controller.h) and the bake's value iteration (bake/policy): the 17 actions
// of a latent state, their root motion and quality term R_Q, the task reward, the value estimate
// V̂(x, ẋ, θ) and the greedy choice argmax_a R + R_Q + γ V̂.
//
// Three predictors:
//  - kExact evaluates the model's GPs over all their training rows (f_σx, g_σy and g_ẏ of every
//    candidate O(N²) / O(M)) and the value estimator over every sample: the paper's evaluation,
//    ~2 ms per step at N = 335. The bake uses it for the transitions.
//  - kLocal (the runtime default) evaluates each GP's variance and the candidates' root motion
//    with a local GP over the m training rows around the training row nearest the dynamics mean
//    (precomputed per row at load: Policy::LocalOptions; O(m²) per candidate for a variance, O(m)
//    for root motion), and the value estimator's k nearest neighbours among the pool of samples
//    nearest the dynamics mean (one brute-force query per step). The pose variance, whose weight
//    c_y = 0.04/μσ makes small errors reorder the candidates, is then evaluated exactly (O(N²),
//    packed K⁻¹) by branch and bound in choose_action: best score-without-pose-term first, until
//    no remaining candidate can beat the best exact score (at most
//    LocalOptions::exact_pose_evaluations; uncapped the choice is the exact pose term's). The
//    dynamics mean, the chosen action's root motion and its pose are always exact. With
//    LocalOptions::kernel_bound the branch and bound also skips candidates whose score stays below
//    the best exact one under a lower bound on s² from those already evaluated (sqrt(s²) is
//    1-Lipschitz in the kernel metric): the same choices, fewer O(N²) evaluations.
//    With a PoseExpansion in the policy (PLCY v3, the default bake) and
//    LocalOptions::pose_expansion, kLocal instead scores every candidate's pose term with the
//    polynomial of the anchor frame nearest f_x (O(terms) per candidate), falling back to the
//    exact s² for a candidate outside its radius; no branch and bound.
//  - kSparse is kLocal with the branch and bound's exact pose variance replaced by the subset GP
//    over M inducing training rows chosen at load (Policy::inducing_rows):
//    s²(x) ≈ α0 - k_Mᵀ (K_MM + σ²I)⁻¹ k_M, O(M²) per candidate whatever N (an upper bound of
//    the exact s²). docs/controllers.md measures how often it picks the exact action.
// docs/controllers.md measures the reward of both side by side.
//
// Everything here is allocation-free once a ControlWorkspace exists (one per thread or
// character), deterministic, and reads the immutable Policy and LatentModel only.
#pragma once

#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "anima/control/policy.h"
#include "anima/latent/predict.h"

namespace anima::control {

enum class Predictor { kExact, kLocal, kSparse };
const char* predictor_name(Predictor p);

struct Candidate {
  float x[latent::kMaxLatentDim] = {};  // next latent point x'
  float root[3] = {};          // g_ẏ(x', x' - x): local x, local z velocity (m/s), yaw rate (rad/s)
  float pose_variance = 0.0f;  // s²(x') of the pose GP (noise-free)
  float quality = 0.0f;        // R_Q(x, x') = -c_x |x' - f_x|² / f_σx - c_y s²(x')
  // Strike tasks only (task_features): the striking joint after the step in the heading frame of
  // the step's start (m; the candidate's root motion applied), and its speed over the step (m/s).
  float joint[3] = {};
  float joint_speed = 0.0f;
};

struct ActionSet {
  int count = 0;  // 1 + ring points (17 unless the state has fewer usable directions)
  float mean[latent::kMaxLatentDim] = {};  // f_x(x_t, x_{t-1})
  double dynamics_variance = 0.0;          // f_σx + γ3 + the policy's dynamics floor
  float radius = 0.0f;                     // ring radius sqrt(f_σx ln(1/ρ))
  Candidate actions[kMaxActions];
};

struct Choice {
  int action = 0;
  float score = 0.0f;   // R + R_Q + γ V̂ of the chosen action
  float reward = 0.0f;  // its task reward R (without R_Q)
  float value = 0.0f;   // its V̂ at the successor state
  float pose_variance = 0.0f;  // its s²(x'): exact unless kLocal left it unevaluated (capped)
};

class ControlWorkspace {
 public:
  ControlWorkspace() = default;
  explicit ControlWorkspace(const Policy& policy);
  bool fits(const Policy& policy) const;
  latent::LatentWorkspace& latent() { return latent_; }

  // Scratch of the step in progress (control.cpp); callers leave it alone.
  latent::LatentWorkspace latent_;
  int samples_ = 0;
  std::vector<double> kvec_;
  std::vector<int> pool_;
  std::vector<float> fbuf_;
  std::vector<float> pool_cols_;      // the pool's scaled samples, column by column (2q x pool)
  std::vector<double> anchor_cols_;   // the velocity anchor's rows, column by column (2q x m)
  int pool_count_ = 0;
  int pose_anchor_ = 0, velocity_anchor_ = 0;  // anchors of the current step's local GPs
  int exact_evaluations_ = 0;  // exact pose variances the last kLocal choose_action evaluated
  int expansion_anchor_ = 0;   // PoseExpansion anchor of the current step (kLocal with one)
  int pose_fallbacks_ = 0;     // candidates of the last build_actions outside that anchor's radius
};

// The actions of state (x_t, x_{t-1}): the dynamics mean and ring points toward the 16 samples
// nearest (f_x, f_x - x_t), each with root motion, pose variance and R_Q. Returns false on a size
// mismatch (latent dims, workspace).
bool build_actions(const Policy& policy, std::span<const float> x, std::span<const float> x_prev,
                   Predictor predictor, ControlWorkspace& ws, ActionSet& out);

// The chosen action's outputs, exact: root motion g_ẏ(x, ẋ) (the three root channels, as
// latent_velocity with kRootVelocityChannels, over all M velocity rows) and the pose mean g_y(x)
// (as latent_pose_mean, over all N frames), their kernel vectors by the Policy's columns with the
// four-lane exponential (each kernel value within about an ulp of std::exp's). False on a size
// mismatch. O(M q) and O(N (q + d)).
bool exact_root_velocity(const Policy& policy, std::span<const float> x, std::span<const float> xdot,
                         float* root);
bool exact_pose_mean(const Policy& policy, std::span<const float> x, ControlWorkspace& ws,
                     std::span<float> y);

// Task-specific features of every action of `actions` built from state x: for a strike policy the
// striking joint's position and speed (Candidate::joint, joint_speed); nothing for heading.
// build_actions calls it last. O(17 N (q + 7 chain)) for a strike policy.
void task_features(const Policy& policy, std::span<const float> x, ControlWorkspace& ws,
                   ActionSet& actions);
// The striking joint's position (m) in the root's heading frame of the pose mean g_y(x), by
// forward kinematics along PolicyDesc::strike_chain (unit joint scales). False when the policy
// has no strike chain or on a size mismatch.
bool strike_joint_position(const Policy& policy, std::span<const float> x, ControlWorkspace& ws,
                           float* position);
// Strike θ of a ground target: (distance, angle atan2(x, z)) of `target` (world x, z) in the
// heading frame of a root at `root` (world x, z) with world yaw `yaw`.
void strike_theta(glm::vec2 target, glm::vec2 root, float yaw, float* theta);
// The strike reward's speed threshold H(v): 0 below v_min/2, 1 from v_min, linear between
// (1 everywhere when v_min <= 0).
float strike_speed_gate(float speed, float v_min);

// Task reward R of moving by `c` from task parameters theta (policy.desc().task_dims values).
float task_reward(const Policy& policy, std::span<const float> theta, const Candidate& c);
// θ after one step of `c` (re-expressed in the new root frame): heading θ - ω/30; strike: the
// target moved by the inverse of the step's root motion.
void advance_task(const Policy& policy, std::span<const float> theta, const Candidate& c,
                  std::span<float> theta_next);

// V̂(x, ẋ, θ) = Σ_i w_i / Σ w · I(θ, θ_i) V_i over the k nearest samples in (x, s ẋ), w = 1/d².
// kLocal searches the pool build_actions left in `ws`; kExact every sample.
float estimate_value(const Policy& policy, std::span<const float> x, std::span<const float> xdot,
                     std::span<const float> theta, Predictor predictor, ControlWorkspace& ws);

// k nearest samples of a scaled query point q (2q floats) among `candidates` (all samples when
// empty): indices and inverse-square weights normalised to sum 1; returns how many (<= k).
int nearest_samples(const Policy& policy, std::span<const float> query,
                    std::span<const int> candidates, int k, int* index, float* weight);
// w_j = (1 / (d_j² + ε)) / Σ (the estimator's inverse-square weights) from squared distances.
void inverse_square_weights(const float* d2, int k, float* weight);
// Multilinear interpolation weights of θ over the policy's grid: up to 4 (cell, weight) pairs.
int grid_weights(const PolicyDesc& desc, std::span<const float> theta, int* cell, float* weight);

// argmax_a R + R_Q + γ V̂ over `actions` from state x (the actions' origin) and θ.
Choice choose_action(const Policy& policy, std::span<const float> x, const ActionSet& actions,
                     std::span<const float> theta, Predictor predictor, ControlWorkspace& ws);

}  // namespace anima::control
