// Bake-time clip builders declared in anima/core/clip.h: resampling, quaternion sign continuity,
// root-motion extraction and mirroring. Each one reads a valid Clip and builds a new one; they
// allocate and are not meant for the per-frame path.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "anima/core/clip.h"

namespace anima {
namespace {

// Builds the result through Clip::create so every builder output obeys the same invariants as a
// clip read from a pack. The inputs come from a valid clip and stay finite and unit, so create()
// cannot fail; should it ever, the source clip is returned rather than crashing in a tool.
Clip rebuild(const Clip& source, std::string name, float rate, std::vector<Transform> frames,
             std::vector<RootSample> root, bool looping) {
  Result<Clip> out = Clip::create(std::move(name), rate, source.joint_count(), std::move(frames),
                                  std::move(root), looping);
  assert(out.ok());
  return out.ok() ? std::move(out).value() : source;
}

std::vector<RootSample> copy_root(const Clip& clip) {
  return {clip.root_track().begin(), clip.root_track().end()};
}

std::vector<Transform> copy_frames(const Clip& clip) {
  return {clip.frames().begin(), clip.frames().end()};
}

// Reflection through the YZ plane, M = diag(-1, 1, 1), applied to a rigid transform as M T M so
// that the result is again a proper rotation: translation (x, y, z) -> (-x, y, z); a rotation by
// angle a about axis u becomes a rotation by a about -M u = (u.x, -u.y, -u.z), i.e. the quaternion
// (x, y, z, w) -> (x, -y, -z, w). Scale is a per-axis magnitude and is unchanged.
Transform mirror_transform(const Transform& t) {
  Transform m = t;
  m.translation.x = -t.translation.x;
  m.rotation = glm::quat(t.rotation.w, t.rotation.x, -t.rotation.y, -t.rotation.z);
  return m;
}

// Heading of a world-space root rotation; keeps `previous` when the forward axis is (nearly)
// vertical, where atan2 of the ground projection is noise.
float root_heading(const glm::quat& q, float previous) {
  const glm::vec3 f = q * glm::vec3(0.0f, 0.0f, 1.0f);
  if (f.x * f.x + f.z * f.z < 1e-8f) return previous;
  return quat_heading(q);
}

}  // namespace

Clip clip_resample(const Clip& clip, float rate) {
  const int n = clip.frame_count();
  if (n == 0) return clip;  // a default-constructed clip has nothing to resample
  if (!(rate > 0.0f && rate <= 1000.0f)) rate = Clip::kDefaultSampleRate;
  const int joints = clip.joint_count();

  // Frame count round(duration * rate) + 1. A multi-frame clip keeps at least two frames, so the
  // duration (and the final pose) survive even when duration * rate rounds to zero. The stored
  // rate is then (m - 1) / duration: exactly `rate` whenever duration * rate is whole, and
  // otherwise the nearest rate that keeps the duration unchanged.
  int m = 1;
  double new_rate = rate;
  if (n > 1) {
    const double old_rate = clip.sample_rate();
    const double duration = (n - 1) / old_rate;
    const double count = std::round(duration * rate);
    m = static_cast<int>(std::clamp(count, 1.0, double(Clip::kMaxFrames - 1))) + 1;
    // Rounding up can push the effective rate past Clip::create's limit on very short clips.
    while (m > 2 && (m - 1) * old_rate / (n - 1) > 1000.0) --m;
    new_rate = (m - 1) * old_rate / (n - 1);
    if (std::fabs(new_rate - rate) <= 1e-5 * rate) new_rate = rate;
  }

  const bool has_root = clip.has_root_motion();
  const auto track = clip.root_track();
  std::vector<Transform> frames(static_cast<size_t>(m) * joints);
  std::vector<RootSample> root(has_root ? m : 0);
  for (int i = 0; i < m; ++i) {
    // Source frame coordinate; computed as i * (n - 1) / (m - 1) so that output frames that fall
    // on source frames (every 4th at 120 -> 30 Hz) copy them exactly.
    const double x =
        m > 1 ? (i == m - 1 ? n - 1.0 : static_cast<double>(i) * (n - 1) / (m - 1)) : 0.0;
    const int f0 = std::min(static_cast<int>(x), n - 1);
    const int f1 = std::min(f0 + 1, n - 1);
    const float w = static_cast<float>(x - f0);
    const auto a = clip.frame(f0);
    const auto b = clip.frame(f1);
    Transform* out = frames.data() + static_cast<size_t>(i) * joints;
    for (int j = 0; j < joints; ++j) {
      if (w == 0.0f) {
        out[j] = a[j];
        continue;
      }
      out[j].translation = glm::mix(a[j].translation, b[j].translation, w);
      out[j].rotation = quat_slerp(a[j].rotation, b[j].rotation, w);
      out[j].scale = glm::mix(a[j].scale, b[j].scale, w);
    }
    if (has_root) {
      // Yaw is unwrapped, so plain linear interpolation follows the turn the clip made.
      root[i].position = glm::mix(track[f0].position, track[f1].position, w);
      root[i].yaw = track[f0].yaw + (track[f1].yaw - track[f0].yaw) * w;
    }
  }
  return rebuild(clip, clip.name(), static_cast<float>(new_rate), std::move(frames),
                 std::move(root), clip.looping());
}

Clip clip_make_sign_continuous(const Clip& clip) {
  if (clip.frame_count() == 0) return clip;
  std::vector<Transform> frames = copy_frames(clip);
  const size_t joints = static_cast<size_t>(clip.joint_count());
  // Compare with the previous frame as already flipped, so a run of flips propagates.
  for (size_t i = joints; i < frames.size(); ++i) {
    frames[i].rotation = quat_align(frames[i].rotation, frames[i - joints].rotation);
  }
  return rebuild(clip, clip.name(), clip.sample_rate(), std::move(frames), copy_root(clip),
                 clip.looping());
}

Clip clip_extract_root_motion(const Clip& clip) {
  if (clip.has_root_motion() || clip.frame_count() == 0) return clip;
  // The root joint (joint 0) is in the clip's world space. Per frame, the heading frame H is the
  // root's ground projection P = (x, 0, z) turned by the root's heading yaw about +Y. The root's
  // new local transform is H^-1 * T: rotation quat_from_yaw(-yaw) * q, and translation
  // R(-yaw) * (t - P) = R(-yaw) * (0, y, 0) = (0, y, 0) exactly, because a yaw leaves the vertical
  // axis alone. So H * (new root) reproduces T, and with it the whole world pose under FK; the
  // root keeps its height, pitch and roll while horizontal travel and turning move to the track.
  std::vector<Transform> frames = copy_frames(clip);
  const size_t joints = static_cast<size_t>(clip.joint_count());
  const int n = clip.frame_count();
  std::vector<RootSample> root(n);
  float previous = 0.0f;
  for (int f = 0; f < n; ++f) {
    Transform& t = frames[static_cast<size_t>(f) * joints];
    float yaw = root_heading(t.rotation, f == 0 ? 0.0f : previous);
    if (f > 0) {
      // Unwrap: step by the shortest turn from the previous frame, so yaw can pass +-pi freely.
      const double step = std::remainder(double(yaw) - previous, 2.0 * std::numbers::pi);
      yaw = static_cast<float>(previous + step);
    }
    previous = yaw;
    root[f].position = glm::vec2(t.translation.x, t.translation.z);
    root[f].yaw = yaw;
    t.rotation = glm::normalize(quat_from_yaw(-yaw) * t.rotation);
    t.translation = glm::vec3(0.0f, t.translation.y, 0.0f);
  }
  return rebuild(clip, clip.name(), clip.sample_rate(), std::move(frames), std::move(root),
                 clip.looping());
}

Clip clip_mirror(const Clip& clip, const Skeleton& skeleton, std::string name) {
  if (clip.frame_count() == 0) return clip;
  const int joints = clip.joint_count();
  // A skeleton that does not match the clip cannot say which joints pair up; every joint is then
  // reflected in place.
  const auto map = skeleton.mirror();
  const bool use_map = skeleton.joint_count() == joints;
  std::vector<Transform> frames(clip.frames().size());
  for (int f = 0; f < clip.frame_count(); ++f) {
    const auto in = clip.frame(f);
    Transform* out = frames.data() + static_cast<size_t>(f) * joints;
    // Joint j of the mirrored pose is the reflection of what its counterpart did.
    for (int j = 0; j < joints; ++j) out[j] = mirror_transform(in[use_map ? map[j] : j]);
  }
  // The heading frame reflects like any transform: position x -> -x, rotation about +Y by yaw
  // becomes rotation about +Y by -yaw.
  std::vector<RootSample> root = copy_root(clip);
  for (RootSample& r : root) {
    r.position.x = -r.position.x;
    r.yaw = -r.yaw;
  }
  return rebuild(clip, std::move(name), clip.sample_rate(), std::move(frames), std::move(root),
                 clip.looping());
}

}  // namespace anima
