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

#if ANIMA_POSE_SSE2
// Local matrices T * R * S of four packed Transforms at once: the 40 floats are transposed to
// component rows (SoA), the rotation-scale entries are computed four joints per instruction, and
// transposed back to four column vectors per joint (w = 0 for columns 0-2, 1 for column 3).
inline void local_matrices4(const Transform* t, __m128 cols[4][4]) {
  const float* f0 = reinterpret_cast<const float*>(&t[0]);
  const float* f1 = reinterpret_cast<const float*>(&t[1]);
  const float* f2 = reinterpret_cast<const float*>(&t[2]);
  const float* f3 = reinterpret_cast<const float*>(&t[3]);
  // (tx ty tz qx) per joint, kept for the translation column.
  const __m128 a0 = _mm_loadu_ps(f0), a1 = _mm_loadu_ps(f1);
  const __m128 a2 = _mm_loadu_ps(f2), a3 = _mm_loadu_ps(f3);
  // (qy qz qw sx) per joint; then (sy sz) pairs.
  __m128 qy = _mm_loadu_ps(f0 + 4), qz = _mm_loadu_ps(f1 + 4);
  __m128 qw = _mm_loadu_ps(f2 + 4), sx = _mm_loadu_ps(f3 + 4);
  _MM_TRANSPOSE4_PS(qy, qz, qw, sx);
  const __m128 s01 = _mm_loadh_pi(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(f0 + 8)),
                                  reinterpret_cast<const __m64*>(f1 + 8));  // sy0 sz0 sy1 sz1
  const __m128 s23 = _mm_loadh_pi(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(f2 + 8)),
                                  reinterpret_cast<const __m64*>(f3 + 8));  // sy2 sz2 sy3 sz3
  const __m128 sy = _mm_shuffle_ps(s01, s23, _MM_SHUFFLE(2, 0, 2, 0));
  const __m128 sz = _mm_shuffle_ps(s01, s23, _MM_SHUFFLE(3, 1, 3, 1));
  // qx of each joint is lane 3 of a0..a3.
  const __m128 x01 = _mm_unpackhi_ps(a0, a1);  // tz0 tz1 qx0 qx1
  const __m128 x23 = _mm_unpackhi_ps(a2, a3);  // tz2 tz3 qx2 qx3
  const __m128 qx = _mm_movehl_ps(x23, x01);   // qx0 qx1 qx2 qx3
  // glm::mat3_cast's expressions, in the same order.
  const __m128 one = _mm_set1_ps(1.0f), two = _mm_set1_ps(2.0f);
  const __m128 qxx = _mm_mul_ps(qx, qx), qyy = _mm_mul_ps(qy, qy), qzz = _mm_mul_ps(qz, qz);
  const __m128 qxz = _mm_mul_ps(qx, qz), qxy = _mm_mul_ps(qx, qy), qyz = _mm_mul_ps(qy, qz);
  const __m128 qwx = _mm_mul_ps(qw, qx), qwy = _mm_mul_ps(qw, qy), qwz = _mm_mul_ps(qw, qz);
  __m128 m00 = _mm_mul_ps(_mm_sub_ps(one, _mm_mul_ps(two, _mm_add_ps(qyy, qzz))), sx);
  __m128 m01 = _mm_mul_ps(_mm_mul_ps(two, _mm_add_ps(qxy, qwz)), sx);
  __m128 m02 = _mm_mul_ps(_mm_mul_ps(two, _mm_sub_ps(qxz, qwy)), sx);
  __m128 m10 = _mm_mul_ps(_mm_mul_ps(two, _mm_sub_ps(qxy, qwz)), sy);
  __m128 m11 = _mm_mul_ps(_mm_sub_ps(one, _mm_mul_ps(two, _mm_add_ps(qxx, qzz))), sy);
  __m128 m12 = _mm_mul_ps(_mm_mul_ps(two, _mm_add_ps(qyz, qwx)), sy);
  __m128 m20 = _mm_mul_ps(_mm_mul_ps(two, _mm_add_ps(qxz, qwy)), sz);
  __m128 m21 = _mm_mul_ps(_mm_mul_ps(two, _mm_sub_ps(qyz, qwx)), sz);
  __m128 m22 = _mm_mul_ps(_mm_sub_ps(one, _mm_mul_ps(two, _mm_add_ps(qxx, qyy))), sz);
  __m128 z0 = _mm_setzero_ps(), z1 = _mm_setzero_ps(), z2 = _mm_setzero_ps();
  _MM_TRANSPOSE4_PS(m00, m01, m02, z0);
  _MM_TRANSPOSE4_PS(m10, m11, m12, z1);
  _MM_TRANSPOSE4_PS(m20, m21, m22, z2);
  cols[0][0] = m00, cols[1][0] = m01, cols[2][0] = m02, cols[3][0] = z0;
  cols[0][1] = m10, cols[1][1] = m11, cols[2][1] = m12, cols[3][1] = z1;
  cols[0][2] = m20, cols[1][2] = m21, cols[2][2] = m22, cols[3][2] = z2;
  // Translation columns: (tx ty tz 1), lane 3 replaced with a shuffle against (tz 1).
  auto position = [&](__m128 a) {
    const __m128 zw = _mm_unpackhi_ps(a, one);                  // tz 1 qx 1
    return _mm_shuffle_ps(a, zw, _MM_SHUFFLE(1, 0, 1, 0));      // tx ty tz 1
  };
  cols[0][3] = position(a0);
  cols[1][3] = position(a1);
  cols[2][3] = position(a2);
  cols[3][3] = position(a3);
}
#endif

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
  alignas(16) __m128 cols[4][4];  // local matrices of the current block of four joints
  for (size_t base = 0; base < n; base += 4) {
    const size_t count = std::min<size_t>(4, n - base);
    if (count == 4) {
      local_matrices4(&local[base], cols);
    } else {
      Transform tail[4];
      for (size_t k = 0; k < count; ++k) tail[k] = local[base + k];
      local_matrices4(tail, cols);
    }
    for (size_t k = 0; k < count; ++k) {
      const size_t i = base + k;
      float* o = reinterpret_cast<float*>(&model[i]);
      const int p = parents[i];
      if (p < 0) {
        for (int c = 0; c < 4; ++c) _mm_storeu_ps(o + 4 * c, cols[k][c]);
        continue;
      }
      const float* pm = reinterpret_cast<const float*>(&model[static_cast<size_t>(p)]);
      const __m128 p0 = _mm_loadu_ps(pm + 0), p1 = _mm_loadu_ps(pm + 4);
      const __m128 p2 = _mm_loadu_ps(pm + 8), p3 = _mm_loadu_ps(pm + 12);
      for (int c = 0; c < 4; ++c) {
        const __m128 l = cols[k][c];
        __m128 col = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(p0, _mm_shuffle_ps(l, l, _MM_SHUFFLE(0, 0, 0, 0))),
                       _mm_mul_ps(p1, _mm_shuffle_ps(l, l, _MM_SHUFFLE(1, 1, 1, 1)))),
            _mm_mul_ps(p2, _mm_shuffle_ps(l, l, _MM_SHUFFLE(2, 2, 2, 2))));
        if (c == 3) col = _mm_add_ps(col, p3);  // the translation column carries w = 1
        _mm_storeu_ps(o + 4 * c, col);
      }
    }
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
    o[3] = pm[0] * t.translation.x + pm[1] * t.translation.y + pm[2] * t.translation.z + pm[3];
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
