// Spring trajectory prediction (trajectory.h).
#include "anima/matching/trajectory.h"

#include <cmath>

#include "anima/character/frame.h"
#include "anima/character/inertialize.h"

namespace anima::matching {

glm::vec2 world_to_heading(float yaw, glm::vec2 w) {
  const float c = std::cos(yaw), s = std::sin(yaw);
  return {c * w.x - s * w.y, s * w.x + c * w.y};
}

glm::vec2 heading_to_world(float yaw, glm::vec2 l) {
  const float c = std::cos(yaw), s = std::sin(yaw);
  return {c * l.x + s * l.y, -s * l.x + c * l.y};
}

glm::vec2 predict_displacement(const TrajectoryState& s, const TrajectoryGoal& goal,
                               float velocity_half_life, float t) {
  const float y = half_life_to_y(velocity_half_life);
  const glm::vec2 j0 = s.velocity - goal.velocity;
  const glm::vec2 j1 = s.acceleration + j0 * y;
  const float e = std::exp(-y * t);
  return e * ((-j1) / (y * y) + (-j0 - j1 * t) / y) + j1 / (y * y) + j0 / y + goal.velocity * t;
}

TrajectoryState predict_state(const TrajectoryState& s, const TrajectoryGoal& goal,
                              float velocity_half_life, float rotation_half_life, float t) {
  TrajectoryState o;
  const float y = half_life_to_y(velocity_half_life);
  const glm::vec2 j0 = s.velocity - goal.velocity;
  const glm::vec2 j1 = s.acceleration + j0 * y;
  const float e = std::exp(-y * t);
  o.velocity = e * (j0 + j1 * t) + goal.velocity;
  o.acceleration = e * (s.acceleration - j1 * y * t);
  // Rotation: the same spring on the wrapped angle to the goal.
  float x = wrap_angle(s.yaw - goal.yaw);
  float v = s.yaw_rate;
  spring_decay(x, v, rotation_half_life, t);
  o.yaw = wrap_angle(goal.yaw + x);
  o.yaw_rate = v;
  return o;
}

}  // namespace anima::matching
