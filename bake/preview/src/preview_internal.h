// Shared between the preview's analysis (preview.cpp) and its drawing (sheet.cpp).
#pragma once

#include <span>
#include <vector>

#include "anima/core/skeleton.h"
#include "anima/core/transform.h"

namespace anima::bake::preview {

struct FootJoint {
  int joint = 0;
  int side = 0;  // +1 left, -1 right, 0 centre
};

// Joints named like feet ("foot", "ankle", "toe", any case).
std::vector<FootJoint> find_feet(const Skeleton& skeleton);
// +1 for a left joint, -1 for a right one, 0 for centre joints (mirror map + rest-pose x).
int joint_side(const Skeleton& skeleton, std::span<const Transform> rest_model, int joint);

}  // namespace anima::bake::preview
