// Latent-space plot (`anima-bake plot`), after Levine et al. 2012 Figs. 3 and 7: the training
// frames' latent points in the first latent dimensions, coloured by clip and joined in time, over
// a background of the pose GP's reconstruction variance (warm = low variance, cool = high).
//
// Panels: dimensions (0, 1), and (2, 3) when q >= 4 ((1, 2) when q = 3); q = 1 plots x0 against
// the frame index. The latent space has more dimensions than a panel shows, so the background at
// a pixel is s²(x) at the nearest training point (in the panel's two dimensions) with those two
// coordinates replaced by the pixel's: the variance along the slice through the data, not a
// marginal. Costs: `cells`² variance evaluations per panel, O(N²) each.
#pragma once

#include <string>

#include "anima/bake/preview.h"
#include "anima/core/result.h"
#include "anima/latent/model.h"

namespace anima::bake::latent {

struct PlotOptions {
  int panel_size = 520;  // pixels, square
  int cells = 104;       // background resolution per panel side
  std::string title;
};

Result<Image> render_latent_plot(const anima::latent::LatentModel& model,
                                 const PlotOptions& options = {});

}  // namespace anima::bake::latent
