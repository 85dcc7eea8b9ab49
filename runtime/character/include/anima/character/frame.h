// The per-frame pipeline as explicit stages over caller-owned state:
//
//   method advance -> constraints -> root integration -> forward kinematics -> skinning
//
// Character::update() runs them in this order; a host that keeps its own buffers (or its own
// constraint solver, or its own skinning) calls them directly. Every stage checks its inputs in
// every build, Release included: a span of the wrong size, a non-finite time, root delta or
// pose value is returned as a FrameStatus naming the stage and the problem, and the stage writes
// nothing. Nothing allocates; every stage is deterministic (same inputs, bit-identical outputs).
// (Character::update integrates the root into a copy before the constraints run, so that they
// see the root of the pose being shown; see PoseConstraint.)
#pragma once

#include <cstdint>
#include <span>

#include "anima/character/method.h"
#include "anima/character/task.h"
#include "anima/core/clip.h"
#include "anima/core/skeleton.h"
#include "anima/core/transform.h"

namespace anima {

enum class FrameError : uint8_t {
  kNone,
  kSpanSize,         // a span does not hold one element per joint
  kNonFiniteInput,   // dt, a root value or a pose value is NaN or infinite
  kNonFiniteOutput,  // a method or constraint produced NaN or infinity (its output is dropped)
  kMethodFailed,     // the method reported that it cannot run (e.g. a task part it needs)
};

// The outcome of a stage or a whole update. `stage` and `what` are static strings.
struct FrameStatus {
  FrameError error = FrameError::kNone;
  const char* stage = "";
  const char* what = "";
  bool ok() const { return error == FrameError::kNone; }
  explicit operator bool() const { return ok(); }
};
const char* frame_error_name(FrameError error);

// The constraints stage's interface: a solver that edits the local pose after the method (IK
// targets, foot locks, non-penetration). It must not allocate and must leave the pose finite.
// `root` is the root the pose will be shown at: Character::update integrates the step's root
// delta first and passes the result, so a world-space lock or obstacle maps into the pose's frame.
class PoseConstraint {
 public:
  virtual ~PoseConstraint() = default;
  virtual const char* name() const = 0;
  virtual void reset() = 0;
  virtual FrameStatus apply(float dt, const Task& task, const RootState& root,
                            std::span<Transform> local_pose) = 0;
};

// 1. The method writes the local pose and the root displacement of this step. dt must be finite
//    and is clamped to [0, kMaxFrameStep]; the output is checked for non-finite values.
inline constexpr float kMaxFrameStep = 0.25f;  // s: a hitch must not teleport a character
FrameStatus stage_advance(MotionMethod& method, float dt, const Task& task, const RootState& root,
                          std::span<Transform> local_pose, RootDelta& delta);
// 2. Constraints (none: a no-op that reports ok). The output is checked for non-finite values.
FrameStatus stage_constraints(PoseConstraint* constraint, float dt, const Task& task,
                              const RootState& root, std::span<Transform> local_pose);
// 3. Root integration: the delta (heading frame at the step's start) rotated into world axes
//    and added; yaw wrapped to (-pi, pi]. speed = ground distance / dt (0 when dt is 0).
FrameStatus stage_integrate_root(const RootDelta& delta, float dt, RootState& root, float& speed);
// 4. Forward kinematics into model-space matrices (the heading frame).
FrameStatus stage_forward_kinematics(const Skeleton& skeleton, std::span<const Transform> local,
                                     std::span<glm::mat4> model);
// 5. Skinning matrices: out[i] = model[i] * inverse_bind[i].
FrameStatus stage_skinning(std::span<const glm::mat4> model, std::span<const glm::mat4> inverse_bind,
                           std::span<glm::mat4> out);

// True when every value of the pose is finite (one pass, no branches per value).
bool pose_is_finite(std::span<const Transform> pose);

// Wraps an angle to (-pi, pi]; non-finite input gives 0.
float wrap_angle(float radians);

}  // namespace anima
