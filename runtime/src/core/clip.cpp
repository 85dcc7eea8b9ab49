#include "anima/core/clip.h"

#include <cassert>
#include <cmath>

namespace anima {
namespace {

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Frame index and blend weight for `time`, clamped or wrapped.
void locate(const Clip& clip, float time, int& f0, int& f1, float& w, int& cycles) {
  cycles = 0;
  const int n = clip.frame_count();
  if (n <= 1 || !std::isfinite(time)) {
    f0 = f1 = 0;
    w = 0.0f;
    return;
  }
  const float duration = clip.duration();
  if (clip.looping()) {
    const float c = std::floor(time / duration);
    cycles = static_cast<int>(c);
    time -= c * duration;
  } else {
    time = std::fmin(std::fmax(time, 0.0f), duration);
  }
  const float x = time * clip.sample_rate();
  f0 = std::min(static_cast<int>(x), n - 1);
  f1 = std::min(f0 + 1, n - 1);
  w = std::fmin(std::fmax(x - static_cast<float>(f0), 0.0f), 1.0f);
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
  for (size_t i = 0; i < frames.size(); ++i) {
    Transform& t = frames[i];
    const float len = glm::length(t.rotation);
    if (!finite(t.translation) || !finite(t.scale) || !std::isfinite(len) ||
        std::fabs(len - 1.0f) > 1e-3f) {
      return make_error(who + ": frame " + std::to_string(i / joint_count) + " joint " +
                        std::to_string(i % joint_count) +
                        " has a non-finite value or a non-unit rotation");
    }
    t.rotation /= len;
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
  if (cycles != 0) {
    // Each whole cycle applies the loop's own displacement again, in the heading frame reached.
    const RootSample& first = track.front();
    const RootSample& last = track.back();
    const float dyaw = last.yaw - first.yaw;
    const glm::vec2 d = last.position - first.position;
    // Displacement of one loop expressed in the heading frame of the first sample.
    const float c0 = std::cos(-first.yaw), s0 = std::sin(-first.yaw);
    const glm::vec2 local(c0 * d.x + s0 * d.y, -s0 * d.x + c0 * d.y);
    glm::vec2 origin(0.0f);
    float yaw = 0.0f;  // accumulated extra heading
    const int n = cycles > 0 ? cycles : -cycles;
    for (int i = 0; i < n && i < 1 << 20; ++i) {
      const float step_yaw = cycles > 0 ? dyaw : -dyaw;
      if (cycles > 0) {
        const float h = first.yaw + yaw;
        origin += glm::vec2(std::cos(h) * local.x + std::sin(h) * local.y,
                            -std::sin(h) * local.x + std::cos(h) * local.y);
        yaw += step_yaw;
      } else {
        yaw += step_yaw;
        const float h = first.yaw + yaw;
        origin -= glm::vec2(std::cos(h) * local.x + std::sin(h) * local.y,
                            -std::sin(h) * local.x + std::cos(h) * local.y);
      }
    }
    // Rotate the in-cycle sample about the first sample by the accumulated yaw, then offset.
    const glm::vec2 rel = r.position - first.position;
    const float c = std::cos(yaw), s = std::sin(yaw);
    r.position = first.position + origin + glm::vec2(c * rel.x + s * rel.y, -s * rel.x + c * rel.y);
    r.yaw += yaw;
  }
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
  std::vector<Transform> data;
  data.reserve(static_cast<size_t>(frames) * skeleton.joint_count());
  for (int f = 0; f < frames; ++f) {
    data.insert(data.end(), skeleton.rest_pose().begin(), skeleton.rest_pose().end());
  }
  return std::move(Clip::create(std::move(name), rate, skeleton.joint_count(), std::move(data))).value();
}

}  // namespace anima
