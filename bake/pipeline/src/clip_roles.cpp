// Bake-side clip roles (anima/bake/clip_roles.h).
#include "anima/bake/clip_roles.h"

#include <algorithm>
#include <iterator>

namespace anima::bake {

Result<ClipRoles> parse_role_args(const std::vector<std::string>& args, const std::string& clip_set,
                                  std::span<const std::string> clips) {
  ClipRoles roles;
  roles.clip_set = clip_set;
  for (const std::string& arg : args) {
    const std::string who = "--role " + arg + ": ";
    const size_t eq = arg.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size()) {
      return make_error(who + "expected ROLE=CLIP");
    }
    ClipRoleEntry e{arg.substr(0, eq), arg.substr(eq + 1)};
    if (!is_known_clip_role(e.role)) {
      return make_error(who + "unknown role '" + e.role + "' (expected one of " +
                        known_clip_roles_text() + ")");
    }
    if (roles.clip_for(e.role)) return make_error(who + "role '" + e.role + "' is given twice");
    if (std::any_of(e.clip.begin(), e.clip.end(),
                    [](char c) { return static_cast<unsigned char>(c) < 0x20; })) {
      return make_error(who + "clip name contains a control character");
    }
    if (std::find(clips.begin(), clips.end(), e.clip) == clips.end()) {
      std::string list;
      for (const std::string& c : clips) list += (list.empty() ? "" : ", ") + c;
      return make_error(who + "clip '" + e.clip + "' is not a clip of '" + clip_set +
                        "' (its clips: " + (list.empty() ? "none" : list) + ")");
    }
    roles.entries.push_back(std::move(e));
  }
  return roles;
}

}  // namespace anima::bake
