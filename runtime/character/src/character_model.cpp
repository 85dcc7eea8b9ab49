#include "anima/character/character_model.h"

#include <cmath>
#include <utility>

#include "anima/character/task.h"

namespace anima {

const char* action_name(Action action) {
  switch (action) {
    case Action::kNone:
      return "none";
    case Action::kPunch:
      return "punch";
    case Action::kKick:
      return "kick";
    case Action::kJump:
      return "jump";
  }
  return "none";
}

ClipStats clip_stats(const Clip& clip) {
  ClipStats s;
  s.duration = clip.duration();
  const auto track = clip.root_track();
  if (track.size() < 2 || s.duration <= 0.0f) return s;
  double length = 0.0;
  for (size_t i = 1; i < track.size(); ++i) {
    length += glm::length(glm::dvec2(track[i].position) - glm::dvec2(track[i - 1].position));
  }
  s.speed = static_cast<float>(length / s.duration);
  s.turn_rate = (track.back().yaw - track.front().yaw) / s.duration;
  return s;
}

const char* role_name(ClipRole role) {
  const size_t r = static_cast<size_t>(role);
  return r < kRoleNames.size() ? kRoleNames[r].data() : "";  // literals: NUL-terminated
}

bool role_from_name(std::string_view name, ClipRole& role) {
  for (size_t r = 0; r < kRoleNames.size(); ++r) {
    if (name == kRoleNames[r]) {
      role = static_cast<ClipRole>(r);
      return true;
    }
  }
  return false;
}

std::vector<ClipRoleEntry> roles_named_like_clips(std::span<const Clip> clips) {
  std::vector<ClipRoleEntry> out;
  for (std::string_view role : kRoleNames) {
    for (const Clip& c : clips) {
      if (c.name() == role) {
        out.push_back({std::string(role), c.name()});
        break;
      }
    }
  }
  return out;
}

Result<CharacterModel> CharacterModel::create(std::string name, Skeleton skeleton,
                                              std::vector<Clip> clips,
                                              std::span<const ClipRoleEntry> roles) {
  if (clips.empty()) return make_error("character '" + name + "': no clips");
  for (const Clip& c : clips) {
    if (c.joint_count() != skeleton.joint_count()) {
      return make_error("character '" + name + "': clip '" + c.name() + "' animates " +
                        std::to_string(c.joint_count()) + " joints, the skeleton has " +
                        std::to_string(skeleton.joint_count()));
    }
  }
  CharacterModel m;
  m.name_ = std::move(name);
  m.skeleton_ = std::move(skeleton);
  m.clips_ = std::move(clips);
  m.stats_.reserve(m.clips_.size());
  for (const Clip& c : m.clips_) m.stats_.push_back(clip_stats(c));
  m.roles_.fill(-1);
  for (const ClipRoleEntry& b : roles) {
    ClipRole role{};
    if (!role_from_name(b.role, role)) {
      return make_error("character '" + m.name_ + "': unknown clip role '" + b.role + "'");
    }
    const int clip = m.find_clip(b.clip);
    if (clip < 0) {
      return make_error("character '" + m.name_ + "': role '" + b.role + "' names clip '" + b.clip +
                        "', which is not one of its clips");
    }
    int& slot = m.roles_[static_cast<size_t>(role)];
    if (slot >= 0) return make_error("character '" + m.name_ + "': role '" + b.role + "' is bound twice");
    slot = clip;
  }
  return m;
}

int CharacterModel::find_clip(std::string_view name) const {
  for (size_t i = 0; i < clips_.size(); ++i) {
    if (clips_[i].name() == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace anima
