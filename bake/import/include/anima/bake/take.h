// Real takes as clips: junk leading frames and frame ranges (docs/importers.md#takes).
//
// A motion-capture take is rarely one clip as it comes: CMU's BVH conversions prepend a T-pose
// frame (a pose discontinuity at the start that would sit far from every other pose in a latent
// model), and one long take often holds several motions. These functions turn an imported asset's
// clips into the clips a user names, before any resampling, so frame numbers are the file's own.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "anima/bake/import.h"
#include "anima/core/clip.h"
#include "anima/core/result.h"

namespace anima::bake {

// Leading frames that are not part of the take: a run of frames at the start that ends in a pose
// discontinuity. Every frame-to-frame step is measured as the largest local rotation change of
// any joint (degrees); a step among the first kLeadingJunkWindow whose size exceeds
// max(kLeadingJunkMinDeg, kLeadingJunkFactor x the median of the steps after that window) is a
// discontinuity, and the frames before the last such step are junk. The median makes the test
// rate-independent (a 120 Hz step is a quarter of a 30 Hz one) and, unlike a high percentile, is
// not raised by a take's own fast moments (a pirouette, an Euler-angle flip in the file).
inline constexpr int kLeadingJunkWindow = 8;
inline constexpr float kLeadingJunkMinDeg = 30.0f;
inline constexpr float kLeadingJunkFactor = 10.0f;

struct LeadingJunk {
  int frames = 0;            // junk frames at the start (0: none)
  float jump_deg = 0.0f;     // the discontinuity's largest joint rotation change
  float typical_deg = 0.0f;  // the median of later steps
  int joint = -1;            // the joint that turned most across the discontinuity
};
// Clips shorter than kLeadingJunkWindow + 8 frames are never judged (too few later steps).
LeadingJunk detect_leading_junk(const Clip& clip);

// Frames [start, end) of `clip` as a clip named `name` (root track cut alike, not looping).
Result<Clip> clip_frames(const Clip& clip, int start, int end, std::string name);

// One named clip cut from a take: frames [start, end) of the source clip in the file's own frame
// numbering (before junk frames are dropped or the clip is resampled); end = -1 runs to the last
// frame. `source` names the asset's clip ("" = its only clip).
struct ClipCut {
  std::string name;
  std::string source;
  int start = 0;
  int end = -1;
};

// Parses the command-line form NAME=START:END, NAME=START: (to the end) or NAME=SOURCE@START:END.
Result<ClipCut> parse_clip_cut(std::string_view text);

struct TakeOptions {
  bool keep_leading_junk = false;  // keep detected junk frames (a warning still names them)
  std::vector<ClipCut> cuts;       // empty: every clip, whole
};

// Drops each clip's junk leading frames (unless kept) and, with cuts, replaces the clips by the
// cuts in the order given. Appends a warning per detected junk run to asset.warnings ("source:
// clip 'x': frames 0-0 ... dropped"). Errors: a cut naming no clip, a clip twice, an empty or
// out-of-range frame range, a cut lying wholly in dropped frames.
Result<void> apply_take_options(ImportedAsset& asset, const TakeOptions& options,
                                std::string_view source);

}  // namespace anima::bake
