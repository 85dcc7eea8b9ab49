// Kept apart from character_model.cpp so that hosts building models from their own data do not
// link the pack section readers.
#include <utility>

#include "anima/character/character_model.h"
#include "anima/core/sections.h"

namespace anima {

Result<CharacterModel> CharacterModel::from_pack(const Pack& pack, std::string_view skeleton_name) {
  auto skeleton = read_skeleton(pack, skeleton_name);
  if (!skeleton) return skeleton.error();
  const PackSection* skel = pack.find(kSectionSkeleton, skeleton_name);
  const std::string name = skel ? skel->name : std::string(skeleton_name);
  // The clip set bound to this skeleton: the first CLIP section naming it, else the first one.
  Result<ClipSet> clips = make_error("pack has no CLIP section for skeleton '" + name + "'");
  for (const PackSection* s : pack.find_all(kSectionClipSet)) {
    auto set = decode_clip_set(*s);
    if (!set) return set.error();
    if (set->skeleton == name) {
      clips = std::move(set);
      break;
    }
    if (!clips) clips = std::move(set);
  }
  if (!clips) return clips.error();
  // The roles bound to that clip set: the ROLE section naming it (none: no roles).
  std::vector<ClipRoleEntry> roles;
  for (const PackSection* s : pack.find_all(kSectionClipRoles)) {
    auto r = decode_clip_roles(*s);
    if (!r) return r.error();
    if (r->clip_set == clips->name) {
      roles = std::move(r->entries);
      break;
    }
  }
  return CharacterModel::create(name, std::move(skeleton).value(), std::move(clips->clips), roles);
}

}  // namespace anima
