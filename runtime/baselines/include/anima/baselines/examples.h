// The example frames both locomotion baselines of Levine et al. 2012's Fig. 6 work on (the
// motion-field controller after Lee et al. 2010 and the discrete motion-graph controller,
// docs/controllers.md "Baselines"): every frame of a CharacterModel's clips that has a frame
// before and after it in its clip, its local pose, the root motion to the next frame, and a
// feature vector for nearest-neighbour search and pose distances.
//
// Features of a frame (6 J + 3 floats for J joints), each block divided by its RMS over the data
// and multiplied by its weight: the joint positions in the heading frame (FK), their velocities
// (position minus the previous frame's, each in its own heading frame, times the rate), and the
// root motion into the frame (local x, z and yaw, times the rate).
//
// Also: the heading task's reward and periodic θ grid, the same definitions as the latent
// controllers' (control.h): R = exp(-κ |wrap(direction of root motion - θ)|), θ' = θ - Δyaw, θ
// cells at -π + 2π i / n with linear interpolation.
//
// create() allocates; features(), nearest() and the grid are allocation-free and deterministic.
// Immutable once built; keeps a pointer to the model, which must outlive it and not move.
#pragma once

#include <span>
#include <vector>

#include "anima/character/character_model.h"
#include "anima/core/clip.h"
#include "anima/core/result.h"
#include "anima/core/transform.h"

namespace anima::baselines {

struct ExampleParams {
  float velocity_weight = 1.0f;  // joint-velocity block against the joint-position block (1)
  float root_weight = 1.0f;      // root-motion block
};

struct HeadingGrid {
  int cells = 16;
  float at(int i) const;
  // The two cells around theta and their weights (summing to 1).
  void weights(float theta, int cell[2], float weight[2]) const;
  // Linear interpolation of a row of `cells` values at theta.
  float interpolate(const float* row, float theta) const;
};

// |wrap(atan2(x, z) - θ)| of a ground displacement or velocity (x, z); π when it does not move.
float heading_error(glm::vec2 displacement, float theta);
// exp(-κ heading_error(step.translation, θ)).
float heading_reward(const RootDelta& step, float theta, float kappa);
// θ in the root frame after the step: wrap(θ - yaw).
float heading_after(const RootDelta& step, float theta);
// Appends `step` (in the heading frame where `total` ends) to `total` (in its start frame).
void append_step(RootDelta& total, const RootDelta& step);

// Scratch buffers of one user (FK), from ExampleSet::workspace().
struct FeatureWorkspace {
  std::vector<Transform> model, model_prev;
};

class ExampleSet {
 public:
  ExampleSet() = default;
  // Every clip of `model` with root motion and at least 3 frames (2 for a looping clip).
  static Result<ExampleSet> create(const CharacterModel& model, const ExampleParams& params = {});

  const CharacterModel& model() const { return *model_; }
  const Skeleton& skeleton() const { return model_->skeleton(); }
  int size() const { return static_cast<int>(clip_.size()); }
  int dims() const { return dims_; }
  float rate() const { return rate_; }
  int clip(int i) const { return clip_[static_cast<size_t>(i)]; }
  int frame(int i) const { return frame_[static_cast<size_t>(i)]; }
  // The example one frame later in its clip (a looping clip wraps), -1 at a non-looping end.
  int next(int i) const { return next_[static_cast<size_t>(i)]; }
  std::span<const Transform> pose(int i) const;
  std::span<const Transform> previous_pose(int i) const;  // one frame earlier
  std::span<const Transform> next_pose(int i) const;      // one frame later
  const RootDelta& step(int i) const { return step_[static_cast<size_t>(i)]; }     // to next_pose
  const RootDelta& step_in(int i) const { return step_in_[static_cast<size_t>(i)]; }  // from previous
  std::span<const float> features(int i) const {
    return {features_.data() + static_cast<size_t>(i) * dims_, static_cast<size_t>(dims_)};
  }

  FeatureWorkspace workspace() const;
  // Features of `pose` reached from `previous` by root motion `step_in`. out.size() == dims().
  void compute_features(std::span<const Transform> pose, std::span<const Transform> previous,
                        const RootDelta& step_in, FeatureWorkspace& ws, std::span<float> out) const;
  // Squared feature distance.
  float distance2(std::span<const float> a, std::span<const float> b) const;
  // The k nearest examples (brute force, ties by index), ascending squared distance; returns
  // min(k, size()).
  int nearest(std::span<const float> query, int k, int* index, float* d2) const;

 private:
  const CharacterModel* model_ = nullptr;
  float rate_ = 30.0f;
  int dims_ = 0;
  float scale_[3] = {1.0f, 1.0f, 1.0f};  // weight / RMS per block
  std::vector<int> clip_, frame_, next_;
  std::vector<RootDelta> step_, step_in_;
  std::vector<float> features_;
};

}  // namespace anima::baselines
