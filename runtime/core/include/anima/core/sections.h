// Typed pack sections: the skeleton (SKEL), clip set (CLIP), skinned mesh (MESH) and clip roles
// (ROLE) codecs. Every decoder reads through anima::PayloadReader (anima/core/payload.h); the
// section kinds are registered in core_section_kinds() (anima/core/section_registry.h).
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
inline constexpr uint32_t kSectionClipRoles = fourcc("ROLE");
// Section versions are never reused. 1: first release of each.
inline constexpr uint16_t kSkeletonSectionVersion = 1;
inline constexpr uint16_t kClipSetSectionVersion = 1;
inline constexpr uint16_t kMeshSectionVersion = 1;
inline constexpr uint16_t kClipRolesSectionVersion = 1;
// At most this many entries in one ROLE section.
inline constexpr uint32_t kMaxClipRoles = 1024;

struct ClipSet {
  std::string name;
  std::string skeleton;  // name of the SKEL section the clips animate
  std::vector<Clip> clips;
};

struct MeshSection {
  std::string skeleton;  // name of the SKEL section the mesh is bound to
  SkinnedMesh mesh;
};

// Clip roles (ROLE): what each clip of one clip set is for, as (role name, clip name) pairs,
// e.g. ("walk_turn_left_gentle", "walk_turn_left_gentle"). Role names are free strings to the
// section (non-empty and unique in one section); the ones the runtime's methods ask for are
// kClipRoleNames, which the bake tools accept and the character module's ClipRole enumerates. Clip names are non-empty; two roles may name the
// same clip. The section is named after whatever the bake chose (a character's pack names it after
// the character); `clip_set` names the CLIP section the clips belong to.
inline constexpr std::string_view kClipRoleNames[] = {
    "idle",
    "walk",
    "walk_turn_left_gentle",
    "walk_turn_right_gentle",
    "walk_turn_left_sharp",
    "walk_turn_right_sharp",
    "run",
    "run_turn_left",
    "run_turn_right",
    "punch_forward",
    "punch_left",
    "punch_right",
    "punch_high",
    "punch_low",
    "kick",
    "jump",
};

struct ClipRoleEntry {
  std::string role;
  std::string clip;
  bool operator==(const ClipRoleEntry&) const = default;
};

struct ClipRoles {
  std::string clip_set;
  std::vector<ClipRoleEntry> entries;
  // The clip for `role`, or nullptr when the role is not mapped.
  const std::string* clip_for(std::string_view role) const;
  bool operator==(const ClipRoles&) const = default;
};

// An empty name selects the first section of that type.
Result<Skeleton> read_skeleton(const Pack& pack, std::string_view name = {});
Result<ClipSet> read_clip_set(const Pack& pack, std::string_view name = {});
Result<MeshSection> read_mesh(const Pack& pack, std::string_view name = {});
// Decodes the ROLE section `name` and, when the pack holds the CLIP section it names, checks that
// every clip named exists there: "section ROLE 'humanoid': role 'walk' names clip 'wlak', which
// clip set 'humanoid' in this pack does not hold".
Result<ClipRoles> read_clip_roles(const Pack& pack, std::string_view name = {});

// Decoders for one section's payload (what the readers above call after the lookup).
Result<Skeleton> decode_skeleton(const PackSection& section);
Result<ClipSet> decode_clip_set(const PackSection& section);
Result<MeshSection> decode_mesh(const PackSection& section);
Result<ClipRoles> decode_clip_roles(const PackSection& section);

// The clip names of a CLIP section, read from the clip records' headers without decoding any
// frame (what ROLE validation checks against). Same errors as decode_clip_set for the bytes read.
Result<std::vector<std::string>> read_clip_names(const PackSection& clip_set_section);

}  // namespace anima
