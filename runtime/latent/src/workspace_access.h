// Internal: the scratch buffers of a LatentWorkspace, for the predictor translation units.
#pragma once

#include <vector>

#include "anima/latent/predict.h"

namespace anima::latent {

struct WorkspaceAccess {
  static std::vector<double>& k(LatentWorkspace& w) { return w.k_; }
  static std::vector<double>& v(LatentWorkspace& w) { return w.v_; }
  static std::vector<double>& k2(LatentWorkspace& w) { return w.k2_; }
  static std::vector<double>& v2(LatentWorkspace& w) { return w.v2_; }
  static std::vector<double>& y(LatentWorkspace& w) { return w.y_; }
  static std::vector<double>& y2(LatentWorkspace& w) { return w.y2_; }
  static std::vector<double>& grad(LatentWorkspace& w) { return w.grad_; }
  static std::vector<double>& scratch(LatentWorkspace& w) { return w.scratch_; }
};

}  // namespace anima::latent
