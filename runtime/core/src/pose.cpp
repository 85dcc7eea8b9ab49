#include "anima/core/pose.h"

#include <algorithm>
#include <cassert>

#if defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2)
#include <emmintrin.h>
#define ANIMA_POSE_SSE2 1
#else
#define ANIMA_POSE_SSE2 0
#endif

namespace anima {
namespace {

// Columns of the local matrix T * R * S (the same values transform_to_mat4 gives).
struct Affine {
  float c[3][3];  // rotation-scale columns
};

inline void local_columns(const Transform& t, Affine& m) {
  const glm::quat& q = t.rotation;
  // glm::mat3_cast, written out so that the compiler keeps it in registers.
  const float qxx = q.x * q.x, qyy = q.y * q.y, qzz = q.z * q.z;
  const float qxz = q.x * q.z, qxy = q.x * q.y, qyz = q.y * q.z;
  const float qwx = q.w * q.x, qwy = q.w * q.y, qwz = q.w * q.z;
  m.c[0][0] = (1.0f - 2.0f * (qyy + qzz)) * t.scale.x;
  m.c[0][1] = (2.0f * (qxy + qwz)) * t.scale.x;
  m.c[0][2] = (2.0f * (qxz - qwy)) * t.scale.x;
  m.c[1][0] = (2.0f * (qxy - qwz)) * t.scale.y;
  m.c[1][1] = (1.0f - 2.0f * (qxx + qzz)) * t.scale.y;
  m.c[1][2] = (2.0f * (qyz + qwx)) * t.scale.y;
  m.c[2][0] = (2.0f * (qxz + qwy)) * t.scale.z;
  m.c[2][1] = (2.0f * (qyz - qwx)) * t.scale.z;
  m.c[2][2] = (1.0f - 2.0f * (qxx + qyy)) * t.scale.z;
}

}  // namespace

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
  // Release builds handed mismatched spans work on the common prefix (a parent always precedes its
  // child, so every parent read stays inside it) instead of reading or writing out of bounds.
  const size_t n = std::min({local.size(), model.size(), parents.size()});
  // Every matrix here is affine (last row 0 0 0 1), so a product needs only the 3x4 part:
  // 9 + 3 column broadcasts against the parent's columns instead of a full 4x4 product.
#if ANIMA_POSE_SSE2
  for (size_t i = 0; i < n; ++i) {
    const Transform& t = local[i];
    Affine m;
    local_columns(t, m);
    float* o = reinterpret_cast<float*>(&model[i]);
    const int p = parents[i];
    if (p < 0) {
      _mm_storeu_ps(o + 0, _mm_setr_ps(m.c[0][0], m.c[0][1], m.c[0][2], 0.0f));
      _mm_storeu_ps(o + 4, _mm_setr_ps(m.c[1][0], m.c[1][1], m.c[1][2], 0.0f));
      _mm_storeu_ps(o + 8, _mm_setr_ps(m.c[2][0], m.c[2][1], m.c[2][2], 0.0f));
      _mm_storeu_ps(o + 12, _mm_setr_ps(t.translation.x, t.translation.y, t.translation.z, 1.0f));
      continue;
    }
    const float* pm = reinterpret_cast<const float*>(&model[static_cast<size_t>(p)]);
    const __m128 p0 = _mm_loadu_ps(pm + 0), p1 = _mm_loadu_ps(pm + 4);
    const __m128 p2 = _mm_loadu_ps(pm + 8), p3 = _mm_loadu_ps(pm + 12);
    for (int c = 0; c < 3; ++c) {
      const __m128 col = _mm_add_ps(_mm_add_ps(_mm_mul_ps(p0, _mm_set1_ps(m.c[c][0])),
                                               _mm_mul_ps(p1, _mm_set1_ps(m.c[c][1]))),
                                    _mm_mul_ps(p2, _mm_set1_ps(m.c[c][2])));
      _mm_storeu_ps(o + 4 * c, col);
    }
    const __m128 pos = _mm_add_ps(_mm_add_ps(_mm_mul_ps(p0, _mm_set1_ps(t.translation.x)),
                                             _mm_mul_ps(p1, _mm_set1_ps(t.translation.y))),
                                  _mm_add_ps(_mm_mul_ps(p2, _mm_set1_ps(t.translation.z)), p3));
    _mm_storeu_ps(o + 12, pos);
  }
#else
  for (size_t i = 0; i < n; ++i) {
    const Transform& t = local[i];
    Affine m;
    local_columns(t, m);
    glm::mat4& o = model[i];
    const int p = parents[i];
    if (p < 0) {
      for (int c = 0; c < 3; ++c) o[c] = glm::vec4(m.c[c][0], m.c[c][1], m.c[c][2], 0.0f);
      o[3] = glm::vec4(t.translation, 1.0f);
      continue;
    }
    const glm::mat4 pm = model[static_cast<size_t>(p)];
    for (int c = 0; c < 3; ++c) o[c] = pm[0] * m.c[c][0] + pm[1] * m.c[c][1] + pm[2] * m.c[c][2];
    o[3] = pm[0] * t.translation.x + pm[1] * t.translation.y + (pm[2] * t.translation.z + pm[3]);
  }
#endif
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
  const size_t n = std::min({model.size(), inverse_bind.size(), out.size()});
#if ANIMA_POSE_SSE2
  // A full 4x4 product (inverse bind matrices are not assumed affine), column by column with the
  // same operation order as glm's operator*, so the results are the same bits.
  for (size_t i = 0; i < n; ++i) {
    const float* a = reinterpret_cast<const float*>(&model[i]);
    const float* b = reinterpret_cast<const float*>(&inverse_bind[i]);
    float* o = reinterpret_cast<float*>(&out[i]);
    const __m128 a0 = _mm_loadu_ps(a + 0), a1 = _mm_loadu_ps(a + 4);
    const __m128 a2 = _mm_loadu_ps(a + 8), a3 = _mm_loadu_ps(a + 12);
    for (int c = 0; c < 4; ++c) {
      const __m128 bc = _mm_loadu_ps(b + 4 * c);
      const __m128 x = _mm_shuffle_ps(bc, bc, _MM_SHUFFLE(0, 0, 0, 0));
      const __m128 y = _mm_shuffle_ps(bc, bc, _MM_SHUFFLE(1, 1, 1, 1));
      const __m128 z = _mm_shuffle_ps(bc, bc, _MM_SHUFFLE(2, 2, 2, 2));
      const __m128 w = _mm_shuffle_ps(bc, bc, _MM_SHUFFLE(3, 3, 3, 3));
      const __m128 col = _mm_add_ps(
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(a0, x), _mm_mul_ps(a1, y)), _mm_mul_ps(a2, z)),
          _mm_mul_ps(a3, w));
      _mm_storeu_ps(o + 4 * c, col);
    }
  }
#else
  for (size_t i = 0; i < n; ++i) out[i] = model[i] * inverse_bind[i];
#endif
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
