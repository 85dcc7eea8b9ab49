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

inline bool is_known_clip_role(std::string_view role) {
  for (std::string_view r : kClipRoleNames) {
    if (r == role) return true;
  }
  return false;
}
// "idle, walk, ..." for messages.
inline std::string known_clip_roles_text() {
  std::string out;
  for (std::string_view r : kClipRoleNames) {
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
