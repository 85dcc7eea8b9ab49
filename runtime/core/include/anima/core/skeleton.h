// Skeleton: joint names, parent indices in depth-first order, rest pose and left/right mirror map.
//
// Contract
// - Joint 0 is the root (parent -1); every other joint's parent is an earlier joint on the current
//   depth-first path, so a parent always precedes its children and each subtree is contiguous.
// - At most kMaxJoints joints; names are non-empty, unique, at most kMaxNameLength bytes.
// - mirror()[i] is the joint that i maps to under left/right mirroring (i itself for centre
//   joints); the map is an involution whose pairs are structurally symmetric (mirror of parent ==
//   parent of mirror), so the root maps to itself. Centre joints carry no condition: one may hang
//   below a pair (an end joint only one side has), and mirroring then reflects it in place.
// - Rest pose is in local (parent) space; rotations are unit quaternions.
// Skeleton::create() checks every rule and reports the first one broken. A Skeleton is immutable
// once built, owns one set of arrays and is safe to share between threads.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/result.h"
#include "anima/core/transform.h"

namespace anima {

class Skeleton {
 public:
  static constexpr int kMaxJoints = 1024;
  static constexpr int kMaxNameLength = 255;

  Skeleton() = default;

  // Validates and builds. An empty `mirror` derives the map from the names with
  // mirror_map_from_names().
  static Result<Skeleton> create(std::vector<std::string> names, std::vector<int16_t> parents,
                                 std::vector<Transform> rest_pose,
                                 std::vector<int16_t> mirror = {});

  int joint_count() const { return static_cast<int>(parents_.size()); }
  std::span<const std::string> names() const { return names_; }
  std::span<const int16_t> parents() const { return parents_; }
  std::span<const Transform> rest_pose() const { return rest_; }
  std::span<const int16_t> mirror() const { return mirror_; }
  // Index of the joint with this exact name, or -1. O(joint count).
  int find(std::string_view name) const;

 private:
  std::vector<std::string> names_;
  std::vector<int16_t> parents_;
  std::vector<Transform> rest_;
  std::vector<int16_t> mirror_;
};

// Left/right pairing from names: recognises Left/Right, left/right, L/R and l/r as prefixes or
// suffixes separated by '_', '.', ':' or a case change ("LeftArm"/"RightArm", "lShldr"/"rShldr",
// "arm_l"/"arm_r", "mixamorig:LeftHand"/"mixamorig:RightHand"). Unpaired joints map to themselves.
std::vector<int16_t> mirror_map_from_names(std::span<const std::string> names);

}  // namespace anima
