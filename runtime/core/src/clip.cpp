#include "anima/core/clip.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace anima {
namespace {

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Frame index and blend weight for `time`, clamped or wrapped. Works in double so that the cycle
// count of a looping clip is exact for any time a float can hold, and clamps that count so a huge
// or hostile time never overflows an int.
void locate(const Clip& clip, float time, int& f0, int& f1, float& w, int& cycles) {
  cycles = 0;
  const int n = clip.frame_count();
  if (n <= 1 || !std::isfinite(time)) {
    f0 = f1 = 0;
    w = 0.0f;
    return;
  }
  // The float duration() callers see, so that time == duration() starts cycle 1.
  const double duration = clip.duration();
  double t = time;
  if (clip.looping()) {
    constexpr double kMaxCycles = 1 << 30;
    const double c = std::clamp(std::floor(t / duration), -kMaxCycles, kMaxCycles);
    cycles = static_cast<int>(c);
    t -= c * duration;
  }
  t = std::clamp(t, 0.0, duration);
  const double x = t * clip.sample_rate();
  if (!std::isfinite(x)) {
    f0 = f1 = 0;
    w = 0.0f;
    return;
  }
  f0 = std::min(static_cast<int>(x), n - 1);
  f1 = std::min(f0 + 1, n - 1);
  w = static_cast<float>(std::clamp(x - f0, 0.0, 1.0));
}

// Rotation of a ground vector (x, z) about +Y by `yaw`, the same rotation as quat_from_yaw(yaw):
// x' = c*x + s*z, z' = -s*x + c*z (so +Z turns towards +X for positive yaw).
glm::dvec2 rotate_yaw(const glm::dvec2& v, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * v.x + s * v.y, -s * v.x + c * v.y};
}

}  // namespace

Result<Clip> Clip::create(std::string name, float sample_rate, int joint_count,
                          std::vector<Transform> frames, std::vector<RootSample> root_track,
                          bool looping) {
  const std::string who = "clip '" + name + "'";
  if (!(sample_rate > 0.0f && sample_rate <= 1000.0f)) {
    return make_error(who + ": sample rate " + std::to_string(sample_rate) +
                      " Hz is outside (0, 1000]");
  }
  if (joint_count <= 0 || joint_count > Skeleton::kMaxJoints) {
    return make_error(who + ": joint count " + std::to_string(joint_count) + " is outside [1, " +
                      std::to_string(Skeleton::kMaxJoints) + "]");
  }
  if (frames.empty() || frames.size() % static_cast<size_t>(joint_count) != 0 ||
      frames.size() / joint_count > static_cast<size_t>(kMaxFrames)) {
    return make_error(who + ": " + std::to_string(frames.size()) +
                      " transforms is not a whole number of frames of " +
                      std::to_string(joint_count) + " joints (at most " +
                      std::to_string(kMaxFrames) + " frames)");
  }
  const int frame_count = static_cast<int>(frames.size() / joint_count);
  // A denormal rate passes the range check but overflows duration() to infinity, which would
  // turn the sampling arithmetic into NaN (found by fuzz-pack).
  if (!std::isfinite(static_cast<float>(frame_count - 1) / sample_rate)) {
    return make_error(who + ": sample rate is so small that " + std::to_string(frame_count) +
                      " frames last longer than a float can hold");
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    Transform& t = frames[i];
    const float len = glm::length(t.rotation);
    if (!finite(t.translation) || !finite(t.scale) || !std::isfinite(len) ||
        std::fabs(len - 1.0f) > 1e-3f) {
      return make_error(who + ": frame " + std::to_string(i / joint_count) + " joint " +
                        std::to_string(i % joint_count) +
                        " has a non-finite value or a non-unit rotation");
    }
    // Renormalize only what float rounding cannot explain, so that rebuilding a clip from an
    // existing one (the clip_* builders) keeps its rotations bit for bit.
    if (std::fabs(len - 1.0f) > 1e-6f) t.rotation /= len;
  }
  if (!root_track.empty()) {
    if (root_track.size() != frames.size() / joint_count) {
      return make_error(who + ": root track has " + std::to_string(root_track.size()) +
                        " samples for " + std::to_string(frame_count) + " frames");
    }
    for (const RootSample& r : root_track) {
      if (!std::isfinite(r.position.x) || !std::isfinite(r.position.y) || !std::isfinite(r.yaw)) {
        return make_error(who + ": root track has a non-finite sample");
      }
    }
  }
  Clip c;
  c.name_ = std::move(name);
  c.rate_ = sample_rate;
  c.frame_count_ = frame_count;
  c.joint_count_ = joint_count;
  c.looping_ = looping;
  c.frames_ = std::move(frames);
  c.root_ = std::move(root_track);
  return c;
}

std::span<const Transform> Clip::frame(int f) const {
  assert(f >= 0 && f < frame_count_);
  return std::span<const Transform>(frames_).subspan(static_cast<size_t>(f) * joint_count_,
                                                     joint_count_);
}

void clip_sample(const Clip& clip, float time, std::span<Transform> out) {
  assert(out.size() == static_cast<size_t>(clip.joint_count()));
  int f0, f1, cycles;
  float w;
  locate(clip, time, f0, f1, w, cycles);
  const auto a = clip.frame(f0);
  const auto b = clip.frame(f1);
  for (size_t j = 0; j < out.size(); ++j) {
    out[j].translation = glm::mix(a[j].translation, b[j].translation, w);
    out[j].rotation = quat_slerp(a[j].rotation, b[j].rotation, w);
    out[j].scale = glm::mix(a[j].scale, b[j].scale, w);
  }
}

RootSample clip_sample_root(const Clip& clip, float time) {
  if (!clip.has_root_motion()) return {};
  int f0, f1, cycles;
  float w;
  locate(clip, time, f0, f1, w, cycles);
  const auto track = clip.root_track();
  RootSample r;
  r.position = glm::mix(track[f0].position, track[f1].position, w);
  r.yaw = track[f0].yaw + (track[f1].yaw - track[f0].yaw) * w;
  if (cycles == 0) return r;

  // One loop is a rigid ground motion D = F^-1 L, where F and L are the heading frames of the
  // first and last samples. n cycles later the in-cycle frame H becomes F D^n F^-1 H: rotated by
  // n*dyaw about F's position and offset by the n-fold travel. As complex numbers (ground
  // rotations commute), the travel of D^n seen in world axes is the geometric series
  //   d * sum_{i<n} e^{i*k*dyaw} = d * sin(n*dyaw/2) / sin(dyaw/2) * e^{i*(n-1)*dyaw/2},
  // with d the world displacement of one loop. The formula holds for negative n as well (time
  // before the start runs the loop backwards) and needs no loop, so any cycle count costs O(1).
  // It is evaluated in double: a cycle count up to 2^30 times a yaw step would lose every digit
  // in float.
  const RootSample& first = track.front();
  const RootSample& last = track.back();
  const double dyaw = static_cast<double>(last.yaw) - first.yaw;
  const glm::dvec2 d = glm::dvec2(last.position) - glm::dvec2(first.position);
  const double n = cycles;
  const double half_sin = std::sin(0.5 * dyaw);
  const double gain = half_sin == 0.0 ? n : std::sin(0.5 * n * dyaw) / half_sin;
  const glm::dvec2 travel = gain * rotate_yaw(d, 0.5 * (n - 1.0) * dyaw);
  const glm::dvec2 rel = glm::dvec2(r.position) - glm::dvec2(first.position);
  const glm::dvec2 pos = glm::dvec2(first.position) + travel + rotate_yaw(rel, n * dyaw);
  r.position = glm::vec2(pos);
  r.yaw = static_cast<float>(static_cast<double>(r.yaw) + n * dyaw);
  return r;
}

RootDelta clip_root_delta(const Clip& clip, float t0, float t1) {
  if (!clip.has_root_motion()) return {};
  const RootSample a = clip_sample_root(clip, t0);
  const RootSample b = clip_sample_root(clip, t1);
  const glm::vec2 d = b.position - a.position;
  // World (x, z) into the heading frame at a: rotate by -yaw about +Y.
  const float c = std::cos(a.yaw), s = std::sin(a.yaw);
  RootDelta out;
  out.translation = glm::vec2(c * d.x - s * d.y, s * d.x + c * d.y);
  out.yaw = b.yaw - a.yaw;
  return out;
}

Clip clip_from_rest_pose(const Skeleton& skeleton, std::string name, int frames, float rate) {
  // Out-of-range arguments are clamped rather than rejected: this is a convenience for tests and
  // tools, and Clip::create must not fail on what it is handed here.
  frames = std::clamp(frames, 1, Clip::kMaxFrames);
  if (!(rate > 0.0f && rate <= 1000.0f)) rate = Clip::kDefaultSampleRate;
  const auto rest = skeleton.rest_pose();
  if (rest.empty()) return {};
  std::vector<Transform> data;
  data.reserve(static_cast<size_t>(frames) * rest.size());
  for (int f = 0; f < frames; ++f) data.insert(data.end(), rest.begin(), rest.end());
  Result<Clip> clip = Clip::create(std::move(name), rate, skeleton.joint_count(), std::move(data));
  return clip.ok() ? std::move(clip).value() : Clip{};
}

}  // namespace anima
