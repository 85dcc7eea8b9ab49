#include "anima/core/skeleton.h"

#include <cctype>
#include <cmath>
#include <string>
#include <unordered_map>

namespace anima {
namespace {

bool is_upper(char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; }
bool is_lower(char c) { return std::islower(static_cast<unsigned char>(c)) != 0; }
bool is_separator(char c) { return c == '_' || c == '.' || c == ':' || c == ' ' || c == '-'; }

// Candidate left/right counterparts of a name, most specific first.
std::vector<std::string> mirror_candidates(const std::string& n) {
  std::vector<std::string> out;
  static const std::pair<const char*, const char*> kWords[] = {
      {"Left", "Right"}, {"left", "right"}, {"LEFT", "RIGHT"}};
  for (const auto& [l, r] : kWords) {
    for (const auto& [from, to] : {std::pair{l, r}, std::pair{r, l}}) {
      const size_t at = n.find(from);
      if (at != std::string::npos) {
        out.push_back(n.substr(0, at) + to + n.substr(at + std::char_traits<char>::length(from)));
      }
    }
  }
  auto swap_letter = [](char c) {
    switch (c) {
      case 'L':
        return 'R';
      case 'R':
        return 'L';
      case 'l':
        return 'r';
      case 'r':
        return 'l';
      default:
        return '\0';
    }
  };
  // Prefix letter: "lShldr", "LThigh", "L_Hand", "l.hand".
  if (n.size() >= 2 && swap_letter(n[0]) && (is_upper(n[1]) || is_separator(n[1]))) {
    std::string s = n;
    s[0] = swap_letter(n[0]);
    out.push_back(s);
  }
  // Suffix letter: "hand_l", "Hand.R", "HandL" (after a lower-case letter).
  if (n.size() >= 2 && swap_letter(n.back()) &&
      (is_separator(n[n.size() - 2]) || (is_upper(n.back()) && is_lower(n[n.size() - 2])))) {
    std::string s = n;
    s.back() = swap_letter(n.back());
    out.push_back(s);
  }
  return out;
}

}  // namespace

std::vector<int16_t> mirror_map_from_names(std::span<const std::string> names) {
  std::unordered_map<std::string, int> index;
  for (size_t i = 0; i < names.size(); ++i) index.emplace(names[i], static_cast<int>(i));
  std::vector<int16_t> map(names.size());
  for (size_t i = 0; i < names.size(); ++i) map[i] = static_cast<int16_t>(i);
  for (size_t i = 0; i < names.size(); ++i) {
    for (const std::string& c : mirror_candidates(names[i])) {
      auto it = index.find(c);
      if (it != index.end() && it->second != static_cast<int>(i)) {
        map[i] = static_cast<int16_t>(it->second);
        break;
      }
    }
  }
  // Keep only mutual pairs.
  for (size_t i = 0; i < map.size(); ++i) {
    if (map[map[i]] != static_cast<int16_t>(i)) map[i] = static_cast<int16_t>(i);
  }
  return map;
}

Result<Skeleton> Skeleton::create(std::vector<std::string> names, std::vector<int16_t> parents,
                                  std::vector<Transform> rest_pose, std::vector<int16_t> mirror) {
  const size_t n = parents.size();
  if (n == 0) return make_error("skeleton has no joints");
  if (n > static_cast<size_t>(kMaxJoints)) {
    return make_error("skeleton has " + std::to_string(n) + " joints, more than the limit of " +
                      std::to_string(kMaxJoints));
  }
  if (names.size() != n || rest_pose.size() != n) {
    return make_error("skeleton arrays disagree: " + std::to_string(n) + " parents, " +
                      std::to_string(names.size()) + " names, " + std::to_string(rest_pose.size()) +
                      " rest transforms");
  }
  std::unordered_map<std::string, size_t> seen;
  for (size_t i = 0; i < n; ++i) {
    if (names[i].empty()) return make_error("joint " + std::to_string(i) + " has an empty name");
    if (names[i].size() > static_cast<size_t>(kMaxNameLength)) {
      return make_error("joint " + std::to_string(i) + " name is longer than " +
                        std::to_string(kMaxNameLength) + " bytes");
    }
    if (!seen.emplace(names[i], i).second) {
      return make_error("joint name '" + names[i] + "' is used by joints " +
                        std::to_string(seen[names[i]]) + " and " + std::to_string(i));
    }
  }
  // Depth-first order: the parent of joint i is i-1 or an ancestor of i-1.
  if (parents[0] != -1)
    return make_error("joint 0 '" + names[0] + "' must be the root (parent -1)");
  for (size_t i = 1; i < n; ++i) {
    const int p = parents[i];
    bool on_path = false;
    for (int a = static_cast<int>(i) - 1; a >= 0; a = parents[a]) {
      if (a == p) {
        on_path = true;
        break;
      }
    }
    if (!on_path) {
      return make_error("joint " + std::to_string(i) + " '" + names[i] + "' has parent " +
                        std::to_string(p) + ", which is not on the depth-first path before it");
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const Transform& t = rest_pose[i];
    const float values[] = {t.translation.x, t.translation.y, t.translation.z, t.rotation.x,
                            t.rotation.y,    t.rotation.z,    t.rotation.w,    t.scale.x,
                            t.scale.y,       t.scale.z};
    for (float v : values) {
      if (!std::isfinite(v)) {
        return make_error("joint '" + names[i] + "' rest transform is not finite");
      }
    }
    const float len = glm::length(t.rotation);
    if (std::fabs(len - 1.0f) > 1e-3f) {
      return make_error("joint '" + names[i] + "' rest rotation is not a unit quaternion (length " +
                        std::to_string(len) + ")");
    }
    if (std::fabs(len - 1.0f) > 1e-6f) rest_pose[i].rotation = t.rotation / len;
  }

  const bool derived = mirror.empty();
  if (derived) mirror = mirror_map_from_names(names);
  if (mirror.size() != n) {
    return make_error("mirror map has " + std::to_string(mirror.size()) + " entries for " +
                      std::to_string(n) + " joints");
  }
  for (size_t i = 0; i < n; ++i) {
    if (mirror[i] < 0 || static_cast<size_t>(mirror[i]) >= n) {
      return make_error("mirror map entry " + std::to_string(i) + " is out of range");
    }
  }
  // Structural symmetry of every pair: a derived map drops pairs that break it (repeating until
  // stable, since dropping a pair can break the pairs below it); an explicit map is rejected.
  // Centre (self-mapped) joints carry no condition, so an unpaired end joint under a paired hand
  // leaves the hands paired. Each pass either changes nothing or dissolves a pair, so this ends.
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t i = 0; i < n; ++i) {
      const int m = mirror[i];
      if (m == static_cast<int>(i)) continue;
      const bool involution = mirror[m] == static_cast<int16_t>(i);
      const bool symmetric =
          parents[i] < 0 ? parents[m] < 0 : (parents[m] >= 0 && mirror[parents[i]] == parents[m]);
      if (involution && symmetric) continue;
      if (!derived) {
        return make_error("mirror map pairs joint '" + names[i] + "' with '" + names[m] +
                          "', which is not " + (involution ? "structurally symmetric" : "mutual"));
      }
      mirror[i] = static_cast<int16_t>(i);
      if (mirror[m] == static_cast<int16_t>(i)) mirror[m] = static_cast<int16_t>(m);
      changed = true;
    }
  }

  Skeleton s;
  s.names_ = std::move(names);
  s.parents_ = std::move(parents);
  s.rest_ = std::move(rest_pose);
  s.mirror_ = std::move(mirror);
  return s;
}

int Skeleton::find(std::string_view name) const {
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace anima
