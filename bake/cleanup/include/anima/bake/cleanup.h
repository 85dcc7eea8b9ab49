// Foot-skate cleanup as a bake step (`anima-bake cleanup`): the runtime's FootCleanup
// (anima/constraints/foot_cleanup.h) run once over a pack's clips, so imported capture is cleaned
// in the pipeline and can be exported to glTF.
//
// Input: a pack with a skeleton (the first SKEL section) and clips. Output: the same pack, every
// section copied as it is (mesh, roles, latent models...) except the CLIP sections bound to that
// skeleton, whose clips named in options.clips (all when empty) are replaced by their cleaned
// versions. Legs are found by joint names (FootCleanup::find_legs). A named clip that is missing
// or named twice, a skeleton without legs, or an unreadable pack is an error naming the input.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/constraints/foot_cleanup.h"
#include "anima/core/result.h"

namespace anima::bake {

struct CleanupOptions {
  std::vector<std::string> clips;  // clips to clean; empty cleans every clip
  constraints::FootCleanupParams params;
  bool estimate_ground = true;     // per clip (foot_cleanup_clip); false: params.ground_height
};

struct CleanupClipReport {
  std::string clip;
  constraints::ClipCleanupStats stats;
  int frames = 0;
};

Result<std::vector<std::byte>> bake_cleanup(std::span<const std::byte> pack, std::string_view source,
                                            const CleanupOptions& options,
                                            std::vector<CleanupClipReport>* report = nullptr);
// Reads `input`, writes `output` atomically.
Result<void> bake_cleanup_file(const std::string& input, const std::string& output,
                               const CleanupOptions& options,
                               std::vector<CleanupClipReport>* report = nullptr);

}  // namespace anima::bake
