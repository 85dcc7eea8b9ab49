// Clip sets: a character's clips selected, resampled and mirrored into a pack of their own, the
// training or playback set a later step reads (`anima-bake clips`, manifest section clip_sets).
//
// Input: a pack holding a skeleton (the first SKEL section) and clips (every CLIP section bound to
// that skeleton). Output: a pack with that skeleton (same section name) and one CLIP section
// named options.name holding the selected clips in the order asked for (all clips in pack order
// when none are named), each resampled to options.rate when it is > 0, followed by their mirror
// images named "<clip>_mirror" when options.mirror is set. A named clip that is missing, a name
// asked for twice, or a mirrored name colliding with an existing clip is an error naming the
// input. Costs: linear in the clips' sample count; bake time only.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/result.h"

namespace anima::bake {

struct ClipSetOptions {
  std::string name;                // CLIP section name of the output
  std::vector<std::string> clips;  // clip names to keep; empty keeps every clip
  float rate = 0.0f;               // resample rate in Hz; 0 keeps each clip's rate
  bool mirror = false;             // append mirror images
};

// `source` names the input in errors. Returns the output pack's bytes.
Result<std::vector<std::byte>> bake_clip_set(std::span<const std::byte> pack,
                                             std::string_view source,
                                             const ClipSetOptions& options);
// Reads `input`, writes `output` atomically.
Result<void> bake_clip_set_file(const std::string& input, const std::string& output,
                                const ClipSetOptions& options);

}  // namespace anima::bake
