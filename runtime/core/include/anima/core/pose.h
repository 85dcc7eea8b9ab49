// Poses and forward kinematics.
//
// A pose is a span of Transforms, one per skeleton joint, in local (parent) space; a model-space
// pose holds each joint relative to the character's root frame. The caller owns every buffer, so
// none of these functions allocate; each costs O(joint count). Spans must have exactly
// skeleton.joint_count() elements (checked with assert in debug builds; a release build handed
// mismatched spans fk_matrices / skinning_matrices works on their common prefix and never reads or
// writes out of bounds).
#pragma once

#include <span>

#include "anima/core/skeleton.h"
#include "anima/core/transform.h"

namespace anima {

// Local to model space: model[i] = model[parent[i]] * local[i].
void fk_transforms(const Skeleton& skeleton, std::span<const Transform> local,
                   std::span<Transform> model);
// Same, as exact 4x4 matrices (correct under non-uniform scale). The local matrices are built
// four joints at a time with SSE2 and composed as affine 3x4 products (every matrix here has the
// last row 0 0 0 1); the values equal model[parent] * transform_to_mat4(local) computed with glm.
void fk_matrices(const Skeleton& skeleton, std::span<const Transform> local,
                 std::span<glm::mat4> model);
// Model to local space (inverse of fk_transforms for uniform scale).
void model_to_local(const Skeleton& skeleton, std::span<const Transform> model,
                    std::span<Transform> local);
// Skinning matrices: model[i] * inverse_bind[i], a full 4x4 product (SSE2, glm's operation order,
// so the same bits as glm's operator*).
void skinning_matrices(std::span<const glm::mat4> model, std::span<const glm::mat4> inverse_bind,
                       std::span<glm::mat4> out);

// Blend two local poses: lerp translations and scales, shortest-arc slerp rotations.
void pose_blend(std::span<const Transform> a, std::span<const Transform> b, float t,
                std::span<Transform> out);

}  // namespace anima
