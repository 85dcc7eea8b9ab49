// Typed pack sections: the skeleton (SKEL), clip set (CLIP) and skinned mesh (MESH) codecs.
//
// Readers validate every count, size, offset and index in the payload against the section's size
// and against the objects' own rules (Skeleton::create, Clip::create, SkinnedMesh::validate) and
// report errors as "section CLIP 'humanoid': <what>". Writers (bake side) live in
// anima/bake/pack_writer.h and produce exactly what these read.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/mesh.h"
#include "anima/core/pack.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"

namespace anima {

inline constexpr uint32_t kSectionSkeleton = fourcc("SKEL");
inline constexpr uint32_t kSectionClipSet = fourcc("CLIP");
inline constexpr uint32_t kSectionMesh = fourcc("MESH");
inline constexpr uint16_t kSkeletonSectionVersion = 1;
inline constexpr uint16_t kClipSetSectionVersion = 1;
inline constexpr uint16_t kMeshSectionVersion = 1;

struct ClipSet {
  std::string name;
  std::string skeleton;  // name of the SKEL section the clips animate
  std::vector<Clip> clips;
};

struct MeshSection {
  std::string skeleton;  // name of the SKEL section the mesh is bound to
  SkinnedMesh mesh;
};

// An empty name selects the first section of that type.
Result<Skeleton> read_skeleton(const Pack& pack, std::string_view name = {});
Result<ClipSet> read_clip_set(const Pack& pack, std::string_view name = {});
Result<MeshSection> read_mesh(const Pack& pack, std::string_view name = {});

// Decoders for one section's payload (what the readers above call after the lookup).
Result<Skeleton> decode_skeleton(const PackSection& section);
Result<ClipSet> decode_clip_set(const PackSection& section);
Result<MeshSection> decode_mesh(const PackSection& section);

}  // namespace anima
