// Poses and forward kinematics.
//
// A pose is a span of Transforms, one per skeleton joint, in local (parent) space; a model-space
// pose holds each joint relative to the character's root frame. The caller owns every buffer, so
// none of these functions allocate; each costs O(joint count). Spans must have exactly
// skeleton.joint_count() elements (checked with assert in debug builds).
#pragma once

#include <span>

#include "anima/core/skeleton.h"
#include "anima/core/transform.h"

namespace anima {

// Local to model space: model[i] = model[parent[i]] * local[i].
void fk_transforms(const Skeleton& skeleton, std::span<const Transform> local,
                   std::span<Transform> model);
// Same, as exact 4x4 matrices (correct under non-uniform scale).
void fk_matrices(const Skeleton& skeleton, std::span<const Transform> local,
                 std::span<glm::mat4> model);
// Model to local space (inverse of fk_transforms for uniform scale).
void model_to_local(const Skeleton& skeleton, std::span<const Transform> model,
                    std::span<Transform> local);
// Skinning matrices: model[i] * inverse_bind[i].
void skinning_matrices(std::span<const glm::mat4> model, std::span<const glm::mat4> inverse_bind,
                       std::span<glm::mat4> out);

// Blend two local poses: lerp translations and scales, shortest-arc slerp rotations.
void pose_blend(std::span<const Transform> a, std::span<const Transform> b, float t,
                std::span<Transform> out);

}  // namespace anima
