// anima-embed: the smallest host-engine integration. Loads a pack, steps N characters that each
// play one of its clips with root motion, and prints what happened. No graphics, no platform code:
// this is what an engine's animation system does between reading a pack and drawing skinned meshes.
//
//   anima-embed PACK [--characters N] [--seconds S] [--rate HZ]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/pack.h"
#include "anima/core/pose.h"
#include "anima/core/sections.h"

namespace {

struct Instance {
  int clip = 0;
  float time = 0.0f;
  glm::vec2 position{0.0f};
  float yaw = 0.0f;
  float travelled = 0.0f;
};

int usage(const char* why) {
  std::fprintf(stderr, "anima-embed: %s\nusage: anima-embed PACK [--characters N] [--seconds S] [--rate HZ]\n", why);
  return 2;
}

bool parse_number(const char* text, double lo, double hi, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0' && std::isfinite(out) && out >= lo && out <= hi;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  double characters = 100, seconds = 10, rate = 60;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    double* target = arg == "--characters" ? &characters
                     : arg == "--seconds"  ? &seconds
                     : arg == "--rate"     ? &rate
                                           : nullptr;
    if (target) {
      if (i + 1 >= argc) return usage(("missing value after " + arg).c_str());
      const double hi = target == &characters ? 100000 : target == &seconds ? 3600 : 1000;
      if (!parse_number(argv[++i], 1, hi, *target)) {
        return usage(("bad value '" + std::string(argv[i]) + "' for " + arg).c_str());
      }
    } else if (!arg.empty() && arg[0] == '-') {
      return usage(("unknown option " + arg).c_str());
    } else if (path.empty()) {
      path = arg;
    } else {
      return usage("more than one pack given");
    }
  }
  if (path.empty()) return usage("no pack given");

  auto bytes = anima::read_file_bytes(path);
  if (!bytes) return std::fprintf(stderr, "anima-embed: %s\n", bytes.error().message.c_str()), 1;
  auto pack = anima::Pack::open(*bytes);
  if (!pack) return std::fprintf(stderr, "anima-embed: %s: %s\n", path.c_str(), pack.error().message.c_str()), 1;
  auto skeleton = anima::read_skeleton(*pack);
  if (!skeleton) return std::fprintf(stderr, "anima-embed: %s: %s\n", path.c_str(), skeleton.error().message.c_str()), 1;
  auto clips = anima::read_clip_set(*pack);
  if (!clips) return std::fprintf(stderr, "anima-embed: %s: %s\n", path.c_str(), clips.error().message.c_str()), 1;
  if (clips->clips.empty()) return std::fprintf(stderr, "anima-embed: %s: clip set is empty\n", path.c_str()), 1;
  for (const anima::Clip& c : clips->clips) {
    if (c.joint_count() != skeleton->joint_count()) {
      return std::fprintf(stderr, "anima-embed: %s: clip '%s' animates %d joints, skeleton has %d\n",
                          path.c_str(), c.name().c_str(), c.joint_count(), skeleton->joint_count()), 1;
    }
  }

  const int n = static_cast<int>(characters);
  const int joints = skeleton->joint_count();
  const int clip_count = static_cast<int>(clips->clips.size());
  std::printf("pack %s: %zu sections, skeleton '%s' with %d joints, %d clips\n", path.c_str(),
              pack->sections().size(), clips->skeleton.c_str(), joints, clip_count);

  // All per-character buffers are allocated here, once; the frame loop below does not allocate.
  std::vector<Instance> instances(n);
  std::vector<anima::Transform> local(static_cast<size_t>(n) * joints);
  std::vector<glm::mat4> model(static_cast<size_t>(n) * joints);
  for (int i = 0; i < n; ++i) {
    instances[i].clip = i % clip_count;
    instances[i].position = glm::vec2(2.0f * (i % 10), 2.0f * (i / 10));
  }

  const float dt = static_cast<float>(1.0 / rate);
  const int frames = static_cast<int>(std::lround(seconds * rate));
  double update_seconds = 0.0;
  for (int f = 0; f < frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      Instance& c = instances[i];
      const anima::Clip& clip = clips->clips[c.clip];
      const float next = clip.looping() ? c.time + dt : std::fmin(c.time + dt, clip.duration());
      const anima::RootDelta d = anima::clip_root_delta(clip, c.time, next);
      // Integrate root motion in the character's heading frame (x' = c x + s z, z' = -s x + c z).
      const float cs = std::cos(c.yaw), sn = std::sin(c.yaw);
      const glm::vec2 step(cs * d.translation.x + sn * d.translation.y,
                           -sn * d.translation.x + cs * d.translation.y);
      c.position += step;
      c.travelled += glm::length(step);
      c.yaw += d.yaw;
      // Non-looping clips restart once finished, as a game's idle variations would.
      c.time = (!clip.looping() && next >= clip.duration()) ? 0.0f : next;
      std::span<anima::Transform> pose(local.data() + static_cast<size_t>(i) * joints, joints);
      anima::clip_sample(clip, c.time, pose);
      anima::fk_matrices(*skeleton, pose, std::span<glm::mat4>(model.data() + static_cast<size_t>(i) * joints, joints));
    }
    update_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  std::printf("stepped %d characters for %d frames (%.1f s at %.0f Hz)\n", n, frames, seconds, rate);
  std::printf("update cost: %.3f ms per frame for all characters, %.2f us per character\n",
              1e3 * update_seconds / frames, 1e6 * update_seconds / (double(frames) * n));
  std::printf("%-26s %8s %8s %10s %12s\n", "clip", "frames", "loop", "net m/s", "turn deg/s");
  for (int k = 0; k < clip_count; ++k) {
    const anima::Clip& clip = clips->clips[k];
    const anima::RootDelta d = anima::clip_root_delta(clip, 0.0f, clip.duration());
    const float dur = clip.duration() > 0 ? clip.duration() : 1.0f;
    std::printf("%-26s %8d %8s %10.2f %12.1f\n", clip.name().c_str(), clip.frame_count(),
                clip.looping() ? "yes" : "no", glm::length(d.translation) / dur,
                d.yaw / dur * 180.0f / 3.14159265f);
  }
  // Net speed is start-to-end displacement over duration (a turning clip's chord, not its arc).
  const int head_index = skeleton->find("Head") >= 0 ? skeleton->find("Head") : joints - 1;
  const int show = n < 5 ? n : 5;
  for (int i = 0; i < show; ++i) {
    const Instance& c = instances[i];
    const glm::vec3 head = glm::vec3(model[static_cast<size_t>(i) * joints + head_index][3]);
    std::printf("character %d playing %-22s at (%.2f, %.2f) heading %.0f deg, travelled %.1f m, head at height %.2f m\n",
                i, clips->clips[c.clip].name().c_str(), c.position.x, c.position.y,
                std::remainder(c.yaw, 2.0f * 3.14159265f) * 180.0f / 3.14159265f, c.travelled, head.y);
  }
  return 0;
}
