// Clip: local joint transforms at a fixed sample rate, plus an optional root-motion track.
//
// Layout: frame-major, frames()[f * joint_count + j]. A clip of n frames lasts (n - 1) / rate
// seconds. A looping clip's last frame repeats its first pose (the root track keeps advancing).
//
// Root motion (after clip_extract_root_motion): root_track()[f] holds the character's heading
// frame in the clip's world: horizontal position (x, z) and yaw about +Y, yaw unwrapped so that
// consecutive samples differ by at most pi. The heading frame's origin is the root's ground
// projection and its +Z axis the root's forward direction on the ground; a point (x, z) in it lies
// at world (c*x + s*z, -s*x + c*z) + position, c = cos(yaw), s = sin(yaw), the rotation
// quat_from_yaw(yaw). The root joint's own transform is then expressed in that heading-local
// frame: its translation is (0, height, 0) and its rotation keeps pitch and roll, while horizontal
// travel and turning live in the track; heading * root reproduces the world root exactly.
// clip_root_delta() gives displacement between two times in the heading-local frame of the first,
// which is what a character controller integrates.
//
// Costs: clip_sample, clip_sample_root and clip_root_delta are O(joint count) / O(1) for any time
// (a looping clip's cycles are composed in closed form), allocation-free and deterministic. The
// clip_* builders below allocate and are meant for bake time.
//
// Sampling layout: Clip::create (load time) also builds a second, sampling-only copy of the keys,
// frame-major and joint-SoA in blocks of four joints (tx[4] ty[4] tz[4] qx[4] .. qw[4], then
// sx[4] sy[4] sz[4] only when some scale differs from 1), so that clip_sample reads two contiguous
// streams and interpolates four joints per SSE instruction. frames() keeps the keys as given.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "anima/core/result.h"
#include "anima/core/skeleton.h"
#include "anima/core/transform.h"

namespace anima {

struct RootSample {
  glm::vec2 position{0.0f};  // world x, z in metres
  float yaw = 0.0f;          // radians about +Y, unwrapped
};

struct RootDelta {
  glm::vec2 translation{0.0f};  // x (right-handed: +X left of +Z forward), z (forward), metres
  float yaw = 0.0f;             // radians
};

class Clip {
 public:
  static constexpr float kDefaultSampleRate = 30.0f;
  static constexpr int kMaxFrames = 1 << 20;

  Clip() = default;
  // Validates: rate in (0, 1000] with a finite duration, 1 <= frames <= kMaxFrames,
  // frames.size() == frame_count * joint_count, finite values, unit rotations (within 1e-3;
  // renormalized when off by more than 1e-6, so rebuilding a clip keeps its values bit for bit),
  // root track empty or frame_count long.
  static Result<Clip> create(std::string name, float sample_rate, int joint_count,
                             std::vector<Transform> frames, std::vector<RootSample> root_track = {},
                             bool looping = false);

  const std::string& name() const { return name_; }
  float sample_rate() const { return rate_; }
  int frame_count() const { return frame_count_; }
  int joint_count() const { return joint_count_; }
  float duration() const { return duration_; }
  bool looping() const { return looping_; }
  bool has_root_motion() const { return !root_.empty(); }
  std::span<const Transform> frames() const { return frames_; }
  std::span<const Transform> frame(int f) const;
  std::span<const RootSample> root_track() const { return root_; }
  // True when every key's scale is exactly (1, 1, 1): sampling then skips the scale streams.
  bool unit_scale() const { return unit_scale_; }
  // 1 / duration() in double (0 for a single frame), so that sampling a looping clip multiplies.
  double inverse_duration() const { return inv_duration_; }

  // Sampling layout (see the top of this file): floats per four-joint block and per frame, and the
  // whole stream, frame_count() * sample_frame_stride() floats.
  int sample_block_floats() const { return unit_scale_ ? 28 : 40; }
  int sample_frame_stride() const { return ((joint_count_ + 3) / 4) * sample_block_floats(); }
  std::span<const float> sample_stream() const { return soa_; }

 private:
  std::string name_;
  float rate_ = kDefaultSampleRate;
  int frame_count_ = 0;
  int joint_count_ = 0;
  bool looping_ = false;
  bool unit_scale_ = true;
  float duration_ = 0.0f;       // (frame_count - 1) / rate, 0 for a single frame
  double inv_duration_ = 0.0;   // 1 / double(duration_), 0 for a single frame
  std::vector<Transform> frames_;
  std::vector<float> soa_;      // sampling layout
  std::vector<RootSample> root_;
};

// Samples the clip at `time` seconds: lerp translations and scales, shortest-arc slerp rotations.
// Times outside [0, duration] clamp, or wrap when the clip loops. out.size() == joint_count
// (asserted; in a release build a shorter span gets its first out.size() joints and a longer one
// identity transforms past joint_count, never an out-of-bounds access).
//
// Rotations are computed as a corrected nlerp, not a trigonometric slerp: the lerp parameter is
// remapped by t' = t + (W^2 / 3) t (t - 1) (t - 1/2), W the quaternion half-angle between the keys
// (W^2 from a 3-term series in 1 - |dot|), which cancels nlerp's leading O(W^3) angular error. For
// keys up to 30 degrees apart the result is within 2.5e-6 rad of the exact slerp (4e-7 rad at
// 20 degrees, 1e-8 rad at 10 degrees) plus float rounding (a few 1e-7 rad); key pairs further apart
// (rare: over 30 degrees between two neighbouring frames) take the exact slerp. Normalisation uses
// IEEE sqrt and division, so the results are bit-identical on every x86-64 CPU.
void clip_sample(const Clip& clip, float time, std::span<Transform> out);
// Root heading frame at `time`. Past either end of a looping clip, each whole cycle applies the
// loop's rigid ground displacement (last sample relative to first) again: O(1) for any count.
RootSample clip_sample_root(const Clip& clip, float time);
// Displacement from t0 to t1 in the heading-local frame at t0. Zero without a root track.
RootDelta clip_root_delta(const Clip& clip, float t0, float t1);

// Resamples to `rate` Hz (default 30): frame count round(duration * rate) + 1 (at least 2 for a
// multi-frame clip), same duration, so the stored rate is (frames - 1) / duration: exactly `rate`
// when duration * rate is whole. Lerp/shortest-arc slerp between source frames; output frames at
// source frame times copy them exactly; the root track is resampled linearly (yaw is unwrapped).
// A rate outside (0, 1000] falls back to the default.
Clip clip_resample(const Clip& clip, float rate = Clip::kDefaultSampleRate);
// Flips quaternion signs so that each joint's rotation keeps dot >= 0 with the previous frame
// (frame 0 is kept as is).
Clip clip_make_sign_continuous(const Clip& clip);
// Moves the root joint's horizontal position and yaw into the root track (see above); the root's
// +Z axis is taken as the character's forward, and a frame whose forward axis is vertical keeps
// the previous frame's yaw. A clip that already has root motion is returned unchanged.
Clip clip_extract_root_motion(const Clip& clip);
// Mirrors across the character's YZ plane (x -> -x): each joint takes its mirror()-counterpart's
// transform reflected as translation (x, y, z) -> (-x, y, z), quaternion (x, y, z, w) ->
// (x, -y, -z, w); the root track's x and yaw change sign. Mirroring twice gives the original.
// A skeleton with a different joint count reflects every joint in place.
Clip clip_mirror(const Clip& clip, const Skeleton& skeleton, std::string name);

// The local pose of a skeleton's rest pose repeated for `frames` frames, handy in tests and tools.
Clip clip_from_rest_pose(const Skeleton& skeleton, std::string name, int frames, float rate);

}  // namespace anima
