// MotionMethod: the pluggable method that turns a task into the next pose (the pipeline's first
// stage, frame.h).
//
// A Character owns one method object per instance (its per-character state lives inside); every
// method reads the shared immutable CharacterModel it was made for. Each frame advance() is
// called once and must
//   - write the local pose (skeleton joint count transforms, root in the heading-local frame),
//   - report the root displacement of this step in the heading-local frame at the step's start,
// without allocating, deterministically (same inputs and state -> bit-identical outputs). It
// reads the task parts it understands (task.h) and ignores the others. Swapping methods at
// runtime is allowed between frames; the new one starts from reset().
//
// Built in:
//  - clip selection (make_clip_selection) plays the model's idle, walk, turn and run clips chosen
//    from the HeadingTask with short cross-fades, carries the clips' root motion, adds a bounded
//    heading correction so the heading converges to the one asked for, and plays the punch, kick
//    and jump clips a StrikeTask asks for. Clips are found by role (CharacterModel::clip_for,
//    from the pack's ROLE section). Per update: two or three clip samples and one pose blend.
//  - clip playback (make_clip_playback) plays one clip with its root motion, looping or
//    restarting when it ends, and reads no task: the cheapest method (one clip sample), for
//    crowds, cut-scenes and benchmarks.
#pragma once

#include <memory>
#include <span>

#include "anima/character/character_model.h"
#include "anima/character/task.h"
#include "anima/core/clip.h"
#include "anima/core/transform.h"

namespace anima {

// Where the character stands when a step starts (world ground position x, z and yaw).
struct RootState {
  glm::vec2 position{0.0f};
  float yaw = 0.0f;
};

// What a method is doing, for HUDs and tests. Clip indices refer to CharacterModel::clips().
struct MethodStatus {
  const char* state = "";  // "idle", "walk", "run", "strike", "jump", "play", ...
  int clip = -1;           // the clip being faded in (or playing)
  float clip_time = 0.0f;  // seconds into it
  int previous_clip = -1;  // the clip being faded out, -1 when no fade runs
  float blend = 1.0f;      // weight of `clip` in the output pose, in [0, 1]
};

class MotionMethod {
 public:
  virtual ~MotionMethod() = default;
  virtual const char* name() const = 0;
  // Back to the initial state (standing, no fade, no action).
  virtual void reset() = 0;
  // dt in seconds, finite, in [0, kMaxFrameStep] (stage_advance checks and clamps);
  // local_pose.size() == joint count (checked by stage_advance). Returns false when it cannot
  // run (the pose and delta are then ignored).
  virtual bool advance(float dt, const Task& task, const RootState& root,
                       std::span<Transform> local_pose, RootDelta& delta) = 0;
  virtual MethodStatus status() const = 0;
};

// Tunables of the clip-selection method, with units.
struct ClipSelectionParams {
  float fade_time = 0.25f;         // s, cross-fade between locomotion clips
  float action_fade_time = 0.12f;  // s, into and out of punch, kick and jump clips
  float idle_speed = 0.2f;         // m/s, below this the character stands
  float turn_time = 0.6f;          // s, a heading error e asks for a turn rate e / turn_time
  float min_dwell = 0.3f;          // s, a locomotion clip plays at least this long
  float switch_margin = 0.2f;      // rad/s, a turn clip must beat the current one by this much
  float correction_time = 0.35f;   // s, time constant of the heading correction
  float max_correction = 1.5f;     // rad/s, the most the correction turns beyond the clip
  float aim_cone = 0.6f;           // rad, targets within this of forward use forward/high/low
  float high_target = 1.55f;       // m, target height above the ground for punch_high
  float low_target = 0.85f;        // m, target height below which punch_low is chosen
};

// The clip-selection method for `model` (which must outlive it).
std::unique_ptr<MotionMethod> make_clip_selection(const CharacterModel& model,
                                                  const ClipSelectionParams& params = {});
// Plays clip `clip` of `model` from `start_time` seconds; an index out of range plays clip 0.
std::unique_ptr<MotionMethod> make_clip_playback(const CharacterModel& model, int clip,
                                                 float start_time = 0.0f);

}  // namespace anima
