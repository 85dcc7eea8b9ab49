// JointMap: the skeleton's joints in an engine's joint order, matched by name once, applied to
// every output (local transforms, model-space or skinning matrices) without allocating.
//
// Engine joints that the skeleton lacks get no value (the output element is left as the engine
// had it; missing() lists them); skeleton joints the engine lacks are not written anywhere.
// Names match exactly, or, with `ignore_prefix`, after dropping a prefix such as "mixamorig:"
// from both sides.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/result.h"
#include "anima/core/skeleton.h"
#include "anima/core/transform.h"

namespace anima {

class JointMap {
 public:
  JointMap() = default;
  // Rejects an empty or duplicated engine name and a map that matches no joint at all.
  static Result<JointMap> create(const Skeleton& skeleton, std::span<const std::string> engine_joints,
                                 std::string_view ignore_prefix = {});

  int skeleton_joint_count() const { return skeleton_joints_; }
  int engine_joint_count() const { return static_cast<int>(source_.size()); }
  // Per engine joint: the skeleton joint it takes its value from, or -1.
  std::span<const int16_t> source() const { return source_; }
  // Engine joint indices without a skeleton joint.
  std::span<const int> missing() const { return missing_; }

  // out[e] = ours[source[e]] for every mapped engine joint. ours sized skeleton joints, out sized
  // engine joints; false (nothing written) on a size mismatch.
  bool apply(std::span<const Transform> ours, std::span<Transform> out) const;
  bool apply(std::span<const glm::mat4> ours, std::span<glm::mat4> out) const;

 private:
  int skeleton_joints_ = 0;
  std::vector<int16_t> source_;
  std::vector<int> missing_;
};

}  // namespace anima
