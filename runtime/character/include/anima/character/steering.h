// Steering: what a player, an AI or a latent controller asks a character to do this frame.
//
// Units: heading is a world yaw in radians about +Y in the quat_from_yaw() convention (yaw 0 faces
// +Z, positive yaw turns +Z towards +X); speed is the desired ground speed in metres per second
// (>= 0; below the locomotion method's idle threshold the character stands). An action request is
// honoured when the character is free to start it (not already striking or jumping) and ignored
// otherwise, so callers may send it for one frame (a key press) or hold it (auto-repeat).
// Non-finite values are treated as zero by every locomotion method.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>

namespace anima {

enum class Action : uint8_t { kNone, kPunch, kKick, kJump };

struct Steering {
  float heading = 0.0f;
  float speed = 0.0f;
  Action action = Action::kNone;
  // Where a punch or kick should land, in world metres; ignored unless has_target.
  glm::vec3 target{0.0f};
  bool has_target = false;
};

const char* action_name(Action action);

}  // namespace anima
