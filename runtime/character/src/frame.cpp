// The frame pipeline's stages (frame.h). Each checks sizes and finiteness before it writes.
#include "anima/character/frame.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "anima/core/pose.h"

namespace anima {
namespace {

FrameStatus fail(FrameError error, const char* stage, const char* what) { return {error, stage, what}; }

bool finite2(glm::vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

}  // namespace

const char* frame_error_name(FrameError error) {
  switch (error) {
    case FrameError::kNone:
      return "ok";
    case FrameError::kSpanSize:
      return "span size";
    case FrameError::kNonFiniteInput:
      return "non-finite input";
    case FrameError::kNonFiniteOutput:
      return "non-finite output";
    case FrameError::kMethodFailed:
      return "method failed";
  }
  return "unknown";
}

float wrap_angle(float radians) {
  constexpr float kPi = 3.14159265358979f;
  constexpr float kTwoPi = 2.0f * kPi;
  if (!std::isfinite(radians)) return 0.0f;
  float r = std::fmod(radians + kPi, kTwoPi);
  if (r < 0.0f) r += kTwoPi;
  return r - kPi == -kPi ? kPi : r - kPi;
}

bool pose_is_finite(std::span<const Transform> pose) {
  // A float is NaN or infinite when its exponent bits are all ones; the test is OR-ed over every
  // value, four at a time with SSE2, without a floating-point dependency chain.
  static_assert(sizeof(Transform) == 10 * sizeof(float), "Transform is ten packed floats");
  const size_t n = pose.size() * 10;
  const unsigned char* bytes = reinterpret_cast<const unsigned char*>(pose.data());
  size_t i = 0;
  uint32_t bad = 0;
#if defined(__SSE2__)
  const __m128i exponent = _mm_set1_epi32(0x7f800000);
  __m128i acc = _mm_setzero_si128();
  for (; i + 4 <= n; i += 4) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(bytes + i * sizeof(float)));
    acc = _mm_or_si128(acc, _mm_cmpeq_epi32(_mm_and_si128(v, exponent), exponent));
  }
  bad = static_cast<uint32_t>(_mm_movemask_epi8(acc));
#endif
  for (; i < n; ++i) {
    uint32_t bits;
    std::memcpy(&bits, bytes + i * sizeof(float), sizeof bits);
    bad |= static_cast<uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
  }
  return bad == 0;
}

FrameStatus stage_advance(MotionMethod& method, float dt, const Task& task, const RootState& root,
                          std::span<Transform> local_pose, RootDelta& delta) {
  constexpr const char* kStage = "advance";
  if (!std::isfinite(dt)) return fail(FrameError::kNonFiniteInput, kStage, "dt is not finite");
  if (!finite2(root.position) || !std::isfinite(root.yaw)) {
    return fail(FrameError::kNonFiniteInput, kStage, "root position or yaw is not finite");
  }
  RootDelta d;
  if (!method.advance(std::clamp(dt, 0.0f, kMaxFrameStep), task, root, local_pose, d)) {
    return fail(FrameError::kMethodFailed, kStage, "the method cannot run with this task");
  }
  if (!finite2(d.translation) || !std::isfinite(d.yaw)) {
    return fail(FrameError::kNonFiniteOutput, kStage, "the method's root delta is not finite");
  }
  if (!pose_is_finite(local_pose)) {
    return fail(FrameError::kNonFiniteOutput, kStage, "the method's pose is not finite");
  }
  delta = d;
  return {};
}

FrameStatus stage_constraints(PoseConstraint* constraint, float dt, const Task& task,
                              const RootState& root, std::span<Transform> local_pose) {
  if (!constraint) return {};
  constexpr const char* kStage = "constraints";
  if (!std::isfinite(dt)) return fail(FrameError::kNonFiniteInput, kStage, "dt is not finite");
  if (!pose_is_finite(local_pose)) {
    return fail(FrameError::kNonFiniteInput, kStage, "the input pose is not finite");
  }
  if (const FrameStatus s = constraint->apply(dt, task, root, local_pose); !s) return s;
  if (!pose_is_finite(local_pose)) {
    return fail(FrameError::kNonFiniteOutput, kStage, "the constraint's pose is not finite");
  }
  return {};
}

FrameStatus stage_integrate_root(const RootDelta& delta, float dt, RootState& root, float& speed) {
  constexpr const char* kStage = "root integration";
  if (!std::isfinite(dt) || !finite2(delta.translation) || !std::isfinite(delta.yaw) ||
      !finite2(root.position) || !std::isfinite(root.yaw)) {
    return fail(FrameError::kNonFiniteInput, kStage, "dt, the delta or the root is not finite");
  }
  // The delta lives in the heading frame at the step's start: rotate it into world axes.
  const float c = std::cos(root.yaw), s = std::sin(root.yaw);
  const glm::vec2 world(c * delta.translation.x + s * delta.translation.y,
                        -s * delta.translation.x + c * delta.translation.y);
  root.position += world;
  root.yaw = wrap_angle(root.yaw + delta.yaw);
  speed = dt > 0.0f ? glm::length(world) / dt : 0.0f;
  return {};
}

FrameStatus stage_forward_kinematics(const Skeleton& skeleton, std::span<const Transform> local,
                                     std::span<glm::mat4> model) {
  constexpr const char* kStage = "forward kinematics";
  const size_t n = static_cast<size_t>(skeleton.joint_count());
  if (local.size() != n || model.size() != n) {
    return fail(FrameError::kSpanSize, kStage, "local pose and matrices must hold one per joint");
  }
  if (!pose_is_finite(local)) return fail(FrameError::kNonFiniteInput, kStage, "the pose is not finite");
  fk_matrices(skeleton, local, model);
  return {};
}

FrameStatus stage_skinning(std::span<const glm::mat4> model, std::span<const glm::mat4> inverse_bind,
                           std::span<glm::mat4> out) {
  if (inverse_bind.size() != model.size() || out.size() != model.size()) {
    return fail(FrameError::kSpanSize, "skinning", "inverse binds and output must hold one per joint");
  }
  skinning_matrices(model, inverse_bind, out);
  return {};
}

}  // namespace anima
