// Rolling a motion method out against a heading script, for the match-rollout command, the
// benchmark and tests: heading scripts (`t,heading` CSV: seconds and radians, world frame, one
// header line, the controllers' evaluation format), a seeded random script, and a fixed-step
// rollout that records the character as a clip (its local poses and its root track), so it can be
// exported to glTF and measured by ../shared/tools.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "anima/character/method.h"
#include "anima/core/clip.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"

namespace anima::bake::matching {

struct HeadingChange {
  float t = 0.0f;        // s
  float heading = 0.0f;  // rad
  bool operator==(const HeadingChange&) const = default;
};

// Parses a `t,heading` script: a header line, then one change per line, times increasing from
// >= 0, finite values. Errors name the file and line.
Result<std::vector<HeadingChange>> parse_heading_script(const std::string& text,
                                                        const std::string& source);
Result<std::vector<HeadingChange>> read_heading_script(const std::string& path);
// Headings uniform in [-pi, pi) at 0 and then every `min_gap`..`max_gap` seconds up to `duration`.
std::vector<HeadingChange> random_heading_script(uint32_t seed, float duration,
                                                 float min_gap = 2.0f, float max_gap = 4.0f);
std::string heading_script_csv(const std::vector<HeadingChange>& script);

struct RolloutOptions {
  int steps = 1000;         // frames
  float dt = 1.0f / 30.0f;  // s per frame
  float speed = 1.3f;       // m/s asked for
  float kappa = 2.0f;       // task reward exp(-kappa |error|) (the latent evaluation's, kappa 2)
};

struct RolloutResult {
  Clip clip;                         // the character: local poses and world root track
  std::vector<float> wanted;         // heading asked for per frame
  std::vector<double> advance_us;    // wall time of each advance, microseconds
  float mean_error_deg = 0.0f;       // facing error, frames >= 1.5 s after a change
  std::vector<float> time_to_10deg;  // per change (after the first): s until the facing is within
                                     // 10 degrees of the new heading, -1 if never before the next
  // The latent evaluation's task reward (anima-bake evaluate, docs/controllers.md): per frame
  // exp(-kappa |e|), e the angle between the frame's root displacement and the heading asked for
  // (pi when the root did not move), summed over the frames after the first (frame 0 advances by
  // 0 s); its maximum is steps - 1.
  double reward = 0.0;
};

// Runs `method` (reset first; any MotionMethod reading a HeadingTask: motion matching, the latent
// controller) posing `skeleton` for options.steps frames from the origin facing the script's first
// heading; the root integrates the method's deltas as the frame pipeline does.
Result<RolloutResult> rollout(MotionMethod& method, const Skeleton& skeleton,
                              const std::vector<HeadingChange>& script,
                              const RolloutOptions& options, const std::string& name = "rollout");

}  // namespace anima::bake::matching
