#include "anima/character/joint_map.h"

#include <algorithm>

namespace anima {
namespace {

std::string_view strip(std::string_view name, std::string_view prefix) {
  if (!prefix.empty() && name.substr(0, prefix.size()) == prefix) name.remove_prefix(prefix.size());
  return name;
}

template <class T>
bool apply_map(int skeleton_joints, std::span<const int16_t> source, std::span<const T> ours,
               std::span<T> out) {
  if (ours.size() != static_cast<size_t>(skeleton_joints) || out.size() != source.size()) return false;
  for (size_t e = 0; e < source.size(); ++e) {
    if (source[e] >= 0) out[e] = ours[static_cast<size_t>(source[e])];
  }
  return true;
}

}  // namespace

Result<JointMap> JointMap::create(const Skeleton& skeleton, std::span<const std::string> engine_joints,
                                  std::string_view ignore_prefix) {
  JointMap map;
  map.skeleton_joints_ = skeleton.joint_count();
  map.source_.assign(engine_joints.size(), int16_t(-1));
  std::vector<std::string_view> sorted;
  sorted.reserve(engine_joints.size());
  for (const std::string& name : engine_joints) {
    if (name.empty()) return make_error("joint map: an engine joint name is empty");
    sorted.push_back(strip(name, ignore_prefix));
  }
  std::sort(sorted.begin(), sorted.end());
  if (auto d = std::adjacent_find(sorted.begin(), sorted.end()); d != sorted.end()) {
    return make_error("joint map: engine joint name '" + std::string(*d) + "' appears twice");
  }
  int matched = 0;
  for (size_t e = 0; e < engine_joints.size(); ++e) {
    const std::string_view want = strip(engine_joints[e], ignore_prefix);
    for (int j = 0; j < skeleton.joint_count(); ++j) {
      if (strip(skeleton.names()[static_cast<size_t>(j)], ignore_prefix) == want) {
        map.source_[e] = static_cast<int16_t>(j);
        ++matched;
        break;
      }
    }
    if (map.source_[e] < 0) map.missing_.push_back(static_cast<int>(e));
  }
  if (matched == 0 && !engine_joints.empty()) {
    return make_error("joint map: none of the " + std::to_string(engine_joints.size()) +
                      " engine joints is named like a joint of the skeleton");
  }
  return map;
}

bool JointMap::apply(std::span<const Transform> ours, std::span<Transform> out) const {
  return apply_map(skeleton_joints_, std::span<const int16_t>(source_), ours, out);
}

bool JointMap::apply(std::span<const glm::mat4> ours, std::span<glm::mat4> out) const {
  return apply_map(skeleton_joints_, std::span<const int16_t>(source_), ours, out);
}

}  // namespace anima
