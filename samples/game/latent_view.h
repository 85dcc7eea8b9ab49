// LatentView: what the HUD's latent panel plots for a character whose pack carries a latent
// motion model (LATM section, anima/latent/model.h; Levine et al. 2012 §4): the training frames'
// latent points (first two dimensions) coloured by clip, the pose GP's reconstruction variance
// as a background image, and a marker at the latent point of the frame being shown.
//
// Costs: the variance image needs one O(N²) variance per cell (N training frames), so it is
// filled progressively, a few cells per frame (refine()), never stalling a frame for long. The
// marker is looked up, not inverted: a clip name and time map to the training frame they came
// from in O(clip ranges), which is exact for the clips the model was trained on (latent
// inversion costs O(N²) per iteration and is left to tools).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "anima/character/character_model.h"
#include "anima/core/pack.h"
#include "anima/latent/model.h"
#include "anima/latent/predict.h"

namespace game {

class LatentView {
 public:
  static constexpr int kGrid = 20;

  // Every LATM section of `pack` whose skeleton is `model`'s, in file order; empty when there is
  // none, or when one is broken (then `error` names the section and reason).
  static std::vector<std::unique_ptr<LatentView>> open_all(const anima::Pack& pack,
                                                           const anima::CharacterModel& model,
                                                           std::string& error);

  const std::string& name() const { return name_; }  // the LATM section's name
  // anima::control::latent_model_fingerprint of the model: the identity policies are bound to,
  // so a policy pack's copy of a model loaded twice shows once.
  uint64_t fingerprint() const { return fingerprint_; }
  // One line: name, skeleton, frames, latent dimension, clips (made once at load).
  const std::string& description() const { return description_; }
  const std::vector<glm::vec2>& points() const { return points_; }
  const std::vector<int>& point_clips() const { return point_clips_; }  // index into clip_names
  const std::vector<std::string>& clip_names() const { return clip_names_; }
  glm::vec2 lo() const { return lo_; }
  glm::vec2 hi() const { return hi_; }
  // Computes up to `cells` more cells of the variance image.
  void refine(int cells);
  // About 4 million multiply-adds of variance work per frame: 1 to 16 cells.
  int cells_per_frame() const;
  int cells_done() const { return next_cell_; }
  // Row-major kGrid x kGrid, bottom row first; NaN where not computed yet.
  const std::vector<float>& variance() const { return variance_; }
  // The latent point of frame `time` of the training clip named `clip`; false when the model was
  // not trained on it.
  bool locate(std::string_view clip, float time, glm::vec2& out) const;

 private:
  std::string name_;
  std::string description_;
  uint64_t fingerprint_ = 0;
  anima::latent::LatentModel model_;
  anima::latent::LatentWorkspace ws_;
  std::vector<glm::vec2> points_;
  std::vector<int> point_clips_;
  std::vector<std::string> clip_names_;
  glm::vec2 lo_{-1.0f}, hi_{1.0f};
  std::vector<float> variance_;
  int next_cell_ = 0;
  std::vector<float> x_;  // latent query scratch
};

}  // namespace game
