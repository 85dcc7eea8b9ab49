// Trajectory prediction from a heading / stick input with critically damped springs (Holden,
// "Spring-It-On", 2021): the desired ground velocity (speed along the task's heading) pulls the
// simulated velocity with half-life `velocity_half_life`, the desired heading pulls the simulated
// facing with `rotation_half_life`. The prediction at any future time is closed form (no
// integration loop), so the three horizons of a query cost a few exponentials.
#pragma once

#include <array>
#include <glm/glm.hpp>

namespace anima::matching {

struct TrajectoryState {
  glm::vec2 velocity{0.0f};      // world (x, z), m/s
  glm::vec2 acceleration{0.0f};  // world, m/s²
  float yaw = 0.0f;              // rad, facing
  float yaw_rate = 0.0f;         // rad/s
};

struct TrajectoryGoal {
  glm::vec2 velocity{0.0f};  // world, m/s
  float yaw = 0.0f;          // rad
};

// Ground vectors between world axes and a heading frame of yaw `yaw` (docs/architecture.md:
// local (x, z) lies at world (c x + s z, -s x + c z)).
glm::vec2 world_to_heading(float yaw, glm::vec2 world);
glm::vec2 heading_to_world(float yaw, glm::vec2 local);

// Ground displacement after t seconds from `s` (world, relative to the current position) and the
// state at that time. Pure and allocation-free.
glm::vec2 predict_displacement(const TrajectoryState& s, const TrajectoryGoal& goal,
                               float velocity_half_life, float t);
TrajectoryState predict_state(const TrajectoryState& s, const TrajectoryGoal& goal,
                              float velocity_half_life, float rotation_half_life, float t);

}  // namespace anima::matching
