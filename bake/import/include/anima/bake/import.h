// Importers: BVH and glTF 2.0 files to a Skeleton, Clips and (glTF) a SkinnedMesh.
//
// Every importer treats its input as untrusted: errors are one line naming the file and the line
// (BVH) or byte offset / JSON path (glTF) and what was expected; sizes are bounded (joint count by
// Skeleton::kMaxJoints, frames by Clip::kMaxFrames, files by max_file_bytes) so hostile input
// cannot cause unbounded allocation.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/mesh.h"
#include "anima/core/result.h"
#include "anima/core/sections.h"
#include "anima/core/skeleton.h"

namespace anima::bake {

struct ImportedAsset {
  Skeleton skeleton;
  std::vector<Clip> clips;
  std::optional<SkinnedMesh> mesh;  // glTF only, when the skin has a mesh
  // Problems the importer tolerated, one line each in the same "file:line: what" form as errors
  // (a BVH frame count that disagrees with the motion lines, renamed duplicate joints, tinygltf
  // warnings, skipped primitives or animations).
  std::vector<std::string> warnings;
};

// Bound every importer applies on top of Skeleton::kMaxJoints and Clip::kMaxFrames: frames times
// joints over all clips of one file (about 1.3 GB of transforms), so a small hostile file cannot
// ask for huge clips.
inline constexpr size_t kMaxImportTransforms = size_t(1) << 25;

struct BvhOptions {
  float unit_scale = 1.0f;  // multiplies every offset and translation (e.g. 0.01 for centimetres)
  size_t max_file_bytes = size_t(1) << 30;
};

struct GltfOptions {
  float unit_scale = 1.0f;
  float sample_rate = 30.0f;  // glTF animations are keyframed; they are sampled at this rate
  size_t max_file_bytes = size_t(1) << 30;
  // When every keyframe time of an animation lies on one uniform grid (as in files written by
  // export_gltf or baked by DCC tools), sample at that grid's rate instead of sample_rate.
  bool keep_uniform_rate = false;
};

// Options for import_file, which picks the importer by extension.
struct ImportOptions {
  float unit_scale = 1.0f;
  float gltf_sample_rate = 30.0f;
  bool gltf_keep_uniform_rate = true;
};

// Parses BVH text. `source` names the input in error messages. The clip is named after the file
// stem. Root translation channels stay on joint 0; End Sites become no joints (their offsets are
// discarded). Frames are sampled at 1 / Frame Time (snapped to a whole rate within 0.05%).
// Each joint's local transform is T(offset, or its position channels where it has them) times the
// rotation channels multiplied in the order listed (v_parent = T * R(ch1) * R(ch2) * R(ch3) * v),
// angles in degrees. The rest pose is the offsets with no rotation. Any channel order, 0 to 6
// channels per joint. More motion lines than `Frames:` declares are all imported with a warning;
// fewer is an error naming the line where the next frame was expected. Repeated joint names get a
// "_2", "_3" suffix and a warning. A file without frames yields a skeleton and no clip.
Result<ImportedAsset> parse_bvh(std::string_view text, std::string_view source,
                                const BvhOptions& options = {});
Result<ImportedAsset> import_bvh(const std::string& path, const BvhOptions& options = {});

// glTF 2.0 (.gltf with external or embedded buffers, or .glb). The first skin defines the
// skeleton (only its joints, depth-first; non-joint ancestors and in-between nodes folded into the
// joints' local transforms so model space is glTF world space; several top-level joints get their
// common ancestor or a synthetic "root" as root joint). Every animation becomes a clip named after
// it ("anim_N" when unnamed): LINEAR, STEP and CUBICSPLINE translation/rotation/scale channels
// sampled from time 0 to the last key at sample_rate. The triangle primitives bound to skin 0 form
// the mesh (JOINTS_0 remapped, WEIGHTS_0 normalized, normals computed when absent, inverse bind
// matrices reordered). docs/importers.md lists everything that is accepted or refused.
Result<ImportedAsset> parse_gltf(std::string_view bytes, std::string_view source,
                                 const GltfOptions& options = {});
Result<ImportedAsset> import_gltf(const std::string& path, const GltfOptions& options = {});

// Dispatches on the extension (.bvh, .gltf, .glb; case-insensitive).
Result<ImportedAsset> import_file(const std::string& path, float unit_scale = 1.0f);
Result<ImportedAsset> import_file(const std::string& path, const ImportOptions& options);

// Writes a .glb (or .gltf by extension) with the skeleton as a node hierarchy, one skin, the mesh
// when given, and one animation per clip (LINEAR samplers at the clip's rate). Atomic write.
// Inverse bind matrices come from the mesh, or from the rest pose without one. A clip's root-motion
// track is baked back onto the root joint, so the file plays as the character moves. Clips must
// animate `skeleton` (same joint count); clip names become animation names.
Result<void> export_gltf(const std::string& path, const Skeleton& skeleton,
                         const std::vector<Clip>& clips, const SkinnedMesh* mesh = nullptr);

// A static (unskinned) triangle mesh that export_gltf writes as its own node beside the character,
// with one plain material of `color` (the planner's obstacles and grasp markers).
struct GltfStaticMesh {
  std::string name;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // one per position
  std::vector<uint32_t> indices;   // triangles
  glm::vec3 color{0.6f};
};
Result<void> export_gltf(const std::string& path, const Skeleton& skeleton,
                         const std::vector<Clip>& clips, const SkinnedMesh* mesh,
                         const std::vector<GltfStaticMesh>& statics);

// The pack `anima-bake import` writes: a SKEL section, a CLIP section (when there are clips), a
// MESH section (when there is a mesh) and, given `roles`, a ROLE section (its clips must be the
// asset's), all named `name` (1 to pack_format::kMaxSectionName bytes).
Result<std::vector<std::byte>> pack_asset(const ImportedAsset& asset, const std::string& name,
                                          const ClipRoles* roles = nullptr);
// What `anima-bake export` reads back from any pack: the skeleton of the first CLIP section (or
// the first SKEL section when there is none), the clips of every CLIP section bound to that
// skeleton in file order, and the first MESH section bound to it. `source` names the pack in
// errors.
Result<ImportedAsset> unpack_asset(std::span<const std::byte> pack, std::string_view source);

// A section name from a file name: the stem, cut to pack_format::kMaxSectionName bytes.
std::string section_name_from_path(const std::string& path);

}  // namespace anima::bake
