// Steering: the usual player or AI input, a heading-and-speed request plus an optional action,
// in one value. It is a convenience over two task parts (task.h): Character::update(dt, steering)
// passes it on as a Task holding its HeadingTask and StrikeTask. Non-finite values count as zero.
#pragma once

#include "anima/character/task.h"

namespace anima {

struct Steering {
  float heading = 0.0f;  // world yaw, rad
  float speed = 0.0f;    // m/s
  Action action = Action::kNone;
  glm::vec3 target{0.0f};  // world metres; ignored unless has_target
  bool has_target = false;

  HeadingTask heading_task() const { return {heading, speed}; }
  StrikeTask strike_task() const { return {action, target, has_target}; }
};

}  // namespace anima
