// Inertialization (Bollo 2016/2018; the half-life spring form of Holden's "Dead Blending" and
// motion-matching notes): at a transition the pose jumps from what the character showed (the
// source) to the new animation (the target); instead of cross-fading two animations, the
// difference source - target and its velocity are kept as per-joint offsets that a critically
// damped spring decays to zero, and each frame the offsets are added on top of the one target
// animation. Only the new animation is evaluated, and the output is continuous in position and
// velocity at the switch.
//
// Per joint: a translation offset and velocity (metres, m/s) and a rotation offset (a unit
// quaternion, left-multiplied: out = offset * target) with an angular velocity (scaled angle-axis,
// rad/s). The spring's half-life is the time for an offset to halve (without velocity).
//
// Usage per character (allocates only in the constructor / resize):
//   Inertializer inert(joint_count);
//   each frame: pose = the method's pose; inert.apply(dt, pose);   // adds offsets, remembers
//   output at a switch (before apply): inert.transition(new_pose, new_pose_one_step_earlier,
//   step_dt);
// apply() keeps the last two outputs, so transition() knows what the character showed and how it
// was moving. Allocation-free and deterministic after construction; one object per character.
#pragma once

#include <span>
#include <vector>

#include "anima/core/transform.h"

namespace anima {

// Critically damped spring towards zero, one step: x, v decay by `dt` with `half_life` (s). A
// half-life <= 0 snaps to zero.
void spring_decay(float& x, float& v, float half_life, float dt);
void spring_decay(glm::vec3& x, glm::vec3& v, float half_life, float dt);
// 2 ln 2 / half_life: the spring's y (= damping / 2) for a half-life (s); 1e-5 s at least.
float half_life_to_y(float half_life);

// Unit quaternion <-> scaled angle-axis (axis times angle, radians), the shortest way round.
glm::vec3 quat_to_scaled_angle_axis(const glm::quat& q);
glm::quat quat_from_scaled_angle_axis(const glm::vec3& v);

class Inertializer {
 public:
  Inertializer() = default;
  explicit Inertializer(int joint_count) { resize(joint_count); }
  // Sizes the buffers (allocates) and resets.
  void resize(int joint_count);
  int joint_count() const { return static_cast<int>(offset_t_.size()); }
  // Zero offsets, no output remembered (the next transition has no source and does nothing).
  void reset();

  // Starts a transition to `target` (the new animation's pose now) moving from `target_previous`
  // (its pose `target_dt` seconds earlier); the source is the last output of apply(). The new
  // offsets are (source + current offsets) - target, so transitions during a transition stay
  // continuous. Spans of joint_count(); a mismatch or no remembered output does nothing.
  void transition(std::span<const Transform> target, std::span<const Transform> target_previous,
                  float target_dt);

  // Decays the offsets by dt, adds them to `pose` in place, and remembers the result as the
  // character's output. pose.size() must be joint_count() (otherwise nothing happens).
  void apply(float dt, std::span<Transform> pose);

  float half_life = 0.1f;  // s
  // Largest remaining offset (metres of translation, radians of rotation) over the joints.
  float max_translation_offset() const;
  float max_rotation_offset() const;

 private:
  std::vector<glm::vec3> offset_t_, offset_v_;  // translation offset and velocity
  std::vector<glm::vec3> offset_r_, offset_w_;  // rotation offset (scaled angle-axis), velocity
  std::vector<Transform> last_, previous_;      // the last two outputs
  float last_dt_ = 0.0f;
  int outputs_ = 0;  // how many outputs are remembered (0, 1, 2)
};

}  // namespace anima
