// Clip roles on the bake side: which role names exist, and turning "ROLE=CLIP" arguments
// (`anima-bake author|import --role`, written by the manifest's character "roles" object,
// docs/content-pipeline.md) into the ROLE section of a character's pack (anima/core/sections.h).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/result.h"
#include "anima/core/sections.h"

namespace anima::bake {

// The role names a runtime character understands: exactly anima::kRoleNames of the character
// module, in its order (clip_roles.cpp static_asserts that the two lists are equal). Spelled out
// here because the manifest planner (cmake/anima_plan) compiles manifest.cpp without the runtime
// character module.
inline constexpr std::string_view kKnownClipRoles[] = {"idle",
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
                                                       "jump"};

inline bool is_known_clip_role(std::string_view role) {
  for (std::string_view r : kKnownClipRoles) {
    if (r == role) return true;
  }
  return false;
}
// "idle, walk, ..." for messages.
inline std::string known_clip_roles_text() {
  std::string out;
  for (std::string_view r : kKnownClipRoles) {
    if (!out.empty()) out += ", ";
    out += r;
  }
  return out;
}

// Parses "ROLE=CLIP" arguments into ClipRoles for clip set `clip_set`: each role known and given
// once, each clip a non-empty name without control characters that is one of `clips` (the
// character's clip names). Errors name the argument: "--role walk=wlak: clip 'wlak' is not a clip
// of 'humanoid' (its clips: idle, walk, ...)".
Result<ClipRoles> parse_role_args(const std::vector<std::string>& args, const std::string& clip_set,
                                  std::span<const std::string> clips);

}  // namespace anima::bake
