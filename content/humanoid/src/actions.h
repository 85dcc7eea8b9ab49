// Authored non-locomotion clips: idle, the strikes (punches and a front kick) and a standing jump.
// Each is a small keyframe table (time -> pose parameters) turned into BodyGoals by the rig, in
// world space with the character starting at the origin facing +Z.
#pragma once

#include <functional>
#include <string>
#include <string_view>

#include "anima/content/humanoid.h"
#include "rig.h"

namespace anima::content {

inline constexpr float kIdleDuration_s = 6.0f;
inline constexpr float kJumpDuration_s = 2.2f;

// Duration of a strike clip (punch_* or kick).
float strike_duration(std::string_view clip);

// World-space clip (no root track yet) for idle, jump, punch_* or kick.
Result<Clip> author_action(const Skeleton& skeleton, std::string_view name);

// Samples goal(t) at 30 Hz over [0, duration] through the rig.
Clip clip_from_goals(const Skeleton& skeleton, std::string name, float duration, bool looping,
                     const std::function<BodyGoal(float)>& goal);

Clip author_idle(const Skeleton& skeleton);
Clip author_jump(const Skeleton& skeleton);
Result<Clip> author_strike(const Skeleton& skeleton, std::string_view name);

}  // namespace anima::content
