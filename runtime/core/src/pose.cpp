#include "anima/core/pose.h"

#include <cassert>

namespace anima {

void fk_transforms(const Skeleton& skeleton, std::span<const Transform> local,
                   std::span<Transform> model) {
  const auto parents = skeleton.parents();
  assert(local.size() == parents.size() && model.size() == parents.size());
  for (size_t i = 0; i < parents.size(); ++i) {
    model[i] = parents[i] < 0 ? local[i] : transform_mul(model[parents[i]], local[i]);
  }
}

void fk_matrices(const Skeleton& skeleton, std::span<const Transform> local,
                 std::span<glm::mat4> model) {
  const auto parents = skeleton.parents();
  assert(local.size() == parents.size() && model.size() == parents.size());
  for (size_t i = 0; i < parents.size(); ++i) {
    const glm::mat4 m = transform_to_mat4(local[i]);
    model[i] = parents[i] < 0 ? m : model[parents[i]] * m;
  }
}

void model_to_local(const Skeleton& skeleton, std::span<const Transform> model,
                    std::span<Transform> local) {
  const auto parents = skeleton.parents();
  assert(local.size() == parents.size() && model.size() == parents.size());
  for (size_t i = 0; i < parents.size(); ++i) {
    local[i] = parents[i] < 0 ? model[i]
                              : transform_mul(transform_inverse(model[parents[i]]), model[i]);
  }
}

void skinning_matrices(std::span<const glm::mat4> model, std::span<const glm::mat4> inverse_bind,
                       std::span<glm::mat4> out) {
  assert(model.size() == inverse_bind.size() && out.size() == model.size());
  for (size_t i = 0; i < model.size(); ++i) out[i] = model[i] * inverse_bind[i];
}

void pose_blend(std::span<const Transform> a, std::span<const Transform> b, float t,
                std::span<Transform> out) {
  assert(a.size() == b.size() && out.size() == a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    out[i].translation = glm::mix(a[i].translation, b[i].translation, t);
    out[i].rotation = quat_slerp(a[i].rotation, b[i].rotation, t);
    out[i].scale = glm::mix(a[i].scale, b[i].scale, t);
  }
}

}  // namespace anima
