// Importers: BVH and glTF 2.0 files to a Skeleton, Clips and (glTF) a SkinnedMesh.
//
// Every importer treats its input as untrusted: errors are one line naming the file and the line
// (BVH) or byte offset / JSON path (glTF) and what was expected; sizes are bounded (joint count by
// Skeleton::kMaxJoints, frames by Clip::kMaxFrames, files by max_file_bytes) so hostile input cannot
// cause unbounded allocation.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/mesh.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"

namespace anima::bake {

struct ImportedAsset {
  Skeleton skeleton;
  std::vector<Clip> clips;
  std::optional<SkinnedMesh> mesh;  // glTF only, when the skin has a mesh
};

struct BvhOptions {
  float unit_scale = 1.0f;  // multiplies every offset and translation (e.g. 0.01 for centimetres)
  size_t max_file_bytes = size_t(1) << 30;
};

struct GltfOptions {
  float unit_scale = 1.0f;
  float sample_rate = 30.0f;  // glTF animations are keyframed; they are sampled at this rate
  size_t max_file_bytes = size_t(1) << 30;
};

// Parses BVH text. `source` names the input in error messages. The clip is named after the file
// stem. Root translation channels stay on joint 0; End Sites become no joints (their offsets are
// discarded). Frames are sampled at 1 / Frame Time.
Result<ImportedAsset> parse_bvh(std::string_view text, std::string_view source,
                                const BvhOptions& options = {});
Result<ImportedAsset> import_bvh(const std::string& path, const BvhOptions& options = {});

// glTF 2.0 (.gltf with external or embedded buffers, or .glb). The first skin defines the
// skeleton (only its joints); every animation becomes a clip.
Result<ImportedAsset> parse_gltf(std::string_view bytes, std::string_view source,
                                 const GltfOptions& options = {});
Result<ImportedAsset> import_gltf(const std::string& path, const GltfOptions& options = {});

// Dispatches on the extension (.bvh, .gltf, .glb).
Result<ImportedAsset> import_file(const std::string& path, float unit_scale = 1.0f);

// Writes a .glb (or .gltf by extension) with the skeleton as a node hierarchy, one skin, the mesh
// when given, and one animation per clip (LINEAR samplers at the clip's rate). Atomic write.
Result<void> export_gltf(const std::string& path, const Skeleton& skeleton,
                         const std::vector<Clip>& clips, const SkinnedMesh* mesh = nullptr);

}  // namespace anima::bake
