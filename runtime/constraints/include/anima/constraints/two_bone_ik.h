// Analytic two-bone IK (a hip-knee-ankle or shoulder-elbow-wrist chain), for hosts that want only
// that, and the leg/arm step of the foot-skate cleanup (foot_cleanup.h).
//
// The chain is three joints start -> mid -> end (end in mid's subtree, mid in start's subtree;
// joints in between are carried rigidly). The mid joint is a hinge: `mid_axis`, in the mid joint's
// local space, is the axis about which a positive rotation bends it. The job bends the hinge by
// the exact angle that puts the end joint at the target distance from the start joint (for any
// hinge axis, not only one perpendicular to both bones), swings the start joint so the end points
// at the target, then twists the chain about the start->target axis so the bend points toward
// the pole vector. The bend angle always stays inside [min_bend, max_bend] (0 = straight, always
// bending the positive way about mid_axis), so the knee never flips or hyperextends, whatever the
// input pose.
//
// Contract
// - Inputs are model-space (any common frame) transforms of the three joints, e.g. from
//   fk_transforms(); only their translations and the start and mid rotations are read.
// - Outputs are corrections in the joints' local spaces: local[start].rotation *= start_correction
//   and local[mid].rotation *= mid_correction (apply_two_bone_ik does that). Bone lengths are
//   untouched (the job only rotates).
// - reached: the full-weight solution puts the end joint within `tolerance` of the target. A target
//   out of reach (too far, too close, outside the bend limits or pulled short by soften) gives
//   the nearest pose inside the limits and reached = false. Degenerate input (a non-finite value,
//   a zero-length bone, a hinge that cannot change the reach, a target at the start joint) gives
//   reached = false and finite corrections (identity where no direction is defined).
// - weight in [0, 1] blends the corrections from identity (clamped; NaN counts as 0).
// - soften in (0, 1]: the target distance is eased (exponentially) once it exceeds soften times
//   the maximum reach, so a leg approaching full extension slows instead of snapping straight;
//   1 disables it.
// Allocation-free, branch-light, deterministic. About 100 ns per call (docs/constraints.md).
#pragma once

#include <span>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "anima/core/transform.h"

namespace anima::constraints {

struct TwoBoneIKInput {
  Transform start, mid, end;           // model space
  glm::vec3 target{0.0f};              // model space
  glm::vec3 pole{0.0f};                // model-space direction the bend should point toward;
                                       // zero keeps the current bend plane (minimal rotation)
  glm::vec3 mid_axis{1.0f, 0.0f, 0.0f};  // hinge axis in the mid joint's local space
  float weight = 1.0f;
  float soften = 1.0f;
  float twist_angle = 0.0f;            // extra rotation about the start->target axis (radians)
  float min_bend = 0.0f;               // hinge limits (radians, 0 = straight, pi = folded)
  float max_bend = 3.14159265f;
  float tolerance = 1e-3f;             // metres, for `reached`
};

struct TwoBoneIKResult {
  glm::quat start_correction{1.0f, 0.0f, 0.0f, 0.0f};
  glm::quat mid_correction{1.0f, 0.0f, 0.0f, 0.0f};
  glm::vec3 end_position{0.0f};  // where the end joint lands (full weight), model space
  float bend = 0.0f;             // the hinge angle of the solution (radians)
  bool reached = false;
  bool valid = false;            // false: degenerate or non-finite input (identity corrections)
};

TwoBoneIKResult solve_two_bone_ik(const TwoBoneIKInput& in);

// local[start].rotation *= start_correction, local[mid].rotation *= mid_correction. Indices out of
// range are ignored.
void apply_two_bone_ik(const TwoBoneIKResult& result, int start, int mid,
                       std::span<Transform> local_pose);

}  // namespace anima::constraints
