// CharacterModel: the immutable data every instance of one character shares: its skeleton, its
// clips and what each clip is for (its role), plus per-clip statistics that methods select with
// (ground speed and turn rate measured from the root track).
//
// Roles (idle, walk, walk_turn_left_gentle, ..., kick, jump: the vocabulary of kRoleNames, what
// the clip-selection method asks for) are bound to clips by the pack's ROLE section, which the
// content manifest declares per character; the runtime never guesses from clip names. A model
// without a role's clip reports -1 for it and methods fall back (no turn clip: the straight clip
// plus heading correction; no idle: the first clip). Every clip must animate the
// skeleton's joint count. create() copies nothing it does not keep, validates once and costs
// O(total frames); afterwards the model is read-only and safe to share between threads. Characters
// keep a pointer to their model, so it must outlive them and must not move while they exist.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/pack.h"
#include "anima/core/result.h"
#include "anima/core/sections.h"
#include "anima/core/skeleton.h"

namespace anima {

enum class ClipRole : uint8_t {
  kIdle,
  kWalk,
  kWalkTurnLeftGentle,
  kWalkTurnRightGentle,
  kWalkTurnLeftSharp,
  kWalkTurnRightSharp,
  kRun,
  kRunTurnLeft,
  kRunTurnRight,
  kPunchForward,
  kPunchLeft,
  kPunchRight,
  kPunchHigh,
  kPunchLow,
  kKick,
  kJump,
  kCount
};

// The role names, in ClipRole order (the vocabulary of the ROLE section, core/sections.h).
inline constexpr std::span<const std::string_view> kRoleNames = kClipRoleNames;
static_assert(std::size(kClipRoleNames) == static_cast<size_t>(ClipRole::kCount));

// Measured from a clip's root track; all zero without root motion.
struct ClipStats {
  float speed = 0.0f;      // path length / duration, m/s
  float turn_rate = 0.0f;  // net yaw change / duration, rad/s (positive turns left, towards +X)
  float duration = 0.0f;   // seconds
};

// Roles are bound by ClipRoleEntry {role, clip} (core/sections.h, the ROLE section's entries);
// `role` is one of kRoleNames.
// The role name for a role, and the role for a name (false when the name is not a role).
const char* role_name(ClipRole role);
bool role_from_name(std::string_view name, ClipRole& role);
// Every role whose name is also the name of one of `clips` (authoring tools and tests whose
// clips are named after roles; the runtime itself never calls it).
std::vector<ClipRoleEntry> roles_named_like_clips(std::span<const Clip> clips);

class CharacterModel {
 public:
  CharacterModel() = default;
  // Rejects: an empty clip list, a clip whose joint count differs from the skeleton's, a binding
  // whose role is unknown, bound twice, or whose clip is not among `clips`.
  static Result<CharacterModel> create(std::string name, Skeleton skeleton, std::vector<Clip> clips,
                                       std::span<const ClipRoleEntry> roles = {});
  // Reads the first (or the named) SKEL section, the CLIP set bound to it and the ROLE section
  // bound to that clip set (no ROLE section: no roles).
  static Result<CharacterModel> from_pack(const Pack& pack, std::string_view skeleton_name = {});

  const std::string& name() const { return name_; }
  const Skeleton& skeleton() const { return skeleton_; }
  std::span<const Clip> clips() const { return clips_; }
  const ClipStats& stats(int clip) const { return stats_[static_cast<size_t>(clip)]; }
  // Clip index for a role, or -1.
  int clip_for(ClipRole role) const { return roles_[static_cast<size_t>(role)]; }
  // Clip index by exact name, or -1. O(clip count).
  int find_clip(std::string_view name) const;

 private:
  std::string name_;
  Skeleton skeleton_;
  std::vector<Clip> clips_;
  std::vector<ClipStats> stats_;
  std::array<int, static_cast<size_t>(ClipRole::kCount)> roles_{};
};

// Root-track statistics of one clip (what CharacterModel stores per clip).
ClipStats clip_stats(const Clip& clip);

}  // namespace anima
