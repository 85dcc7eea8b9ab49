// anima-embed: the smallest host-engine integration, through the public character API. Loads a
// pack, makes one CharacterModel, steps N characters that each play one of its clips with root
// motion (the clip-playback method), in batches over the host's own worker threads, and prints
// what it cost. No graphics, no platform code: this is what an engine's animation system does
// between reading a pack and drawing skinned meshes.
//
//   anima-embed PACK [--characters N] [--seconds S] [--rate HZ] [--threads T]
//
// The frame loop runs twice, on 1 thread and on T threads (default 2), from the same start, and
// checks that both runs end in bit-identical poses.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "anima/character/batch.h"
#include "anima/character/character.h"
#include "anima/core/pack.h"
#include "anima/registry/registry.h"
#include "worker_pool.h"

namespace {

int usage(const char* why) {
  std::fprintf(stderr,
               "anima-embed: %s\nusage: anima-embed PACK [--characters N] [--seconds S] [--rate HZ] "
               "[--threads T]\n",
               why);
  return 2;
}

bool parse_number(const char* text, double lo, double hi, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0' && std::isfinite(out) && out >= lo && out <= hi;
}

struct Run {
  double seconds = 0.0;  // wall time of the frame loop
  std::vector<anima::Character> characters;
};

Run run(const anima::CharacterModel& model, int n, int frames, float dt, int threads) {
  Run r;
  const int clip_count = static_cast<int>(model.clips().size());
  r.characters.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    r.characters.emplace_back(model, anima::make_clip_playback(model, i % clip_count));
    r.characters.back().set_root(glm::vec2(2.0f * (i % 10), 2.0f * (i / 10)), 0.0f);
  }
  // Everything a frame touches is allocated here, once; the loop below does not allocate.
  const anima::Task task;
  std::vector<anima::FrameStatus> status(static_cast<size_t>(n));
  embed::WorkerPool pool(threads);
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) {
    const anima::FrameStatus s = anima::update_batch(r.characters, dt, std::span(&task, 1), status, pool);
    if (!s) {
      std::fprintf(stderr, "anima-embed: frame %d: %s (%s): %s\n", f, s.stage, anima::frame_error_name(s.error), s.what);
      std::exit(1);
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

bool same_poses(const Run& a, const Run& b) {
  for (size_t i = 0; i < a.characters.size(); ++i) {
    const auto x = a.characters[i].model_matrices(), y = b.characters[i].model_matrices();
    if (std::memcmp(x.data(), y.data(), x.size_bytes()) != 0) return false;
    if (a.characters[i].position() != b.characters[i].position()) return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  double characters = 1000, seconds = 10, rate = 60, threads = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    double* target = arg == "--characters" ? &characters
                     : arg == "--seconds"  ? &seconds
                     : arg == "--rate"     ? &rate
                     : arg == "--threads"  ? &threads
                                           : nullptr;
    if (target) {
      if (i + 1 >= argc) return usage(("missing value after " + arg).c_str());
      const double hi = target == &characters ? 100000 : target == &seconds ? 3600 : target == &rate ? 1000 : 64;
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

  // The pack's bytes (owned here; an engine may borrow its own memory with PackBuffer::borrow),
  // opened with every section kind the runtime knows, so each is validated once, now.
  auto buffer = anima::PackBuffer::read_file(path);
  if (!buffer) return std::fprintf(stderr, "anima-embed: %s\n", buffer.error().message.c_str()), 1;
  auto pack = buffer->open(&anima::default_section_registry());
  if (!pack) return std::fprintf(stderr, "anima-embed: %s: %s\n", path.c_str(), pack.error().message.c_str()), 1;
  auto model = anima::CharacterModel::from_pack(*pack);
  if (!model) return std::fprintf(stderr, "anima-embed: %s: %s\n", path.c_str(), model.error().message.c_str()), 1;

  const int n = static_cast<int>(characters);
  const float dt = static_cast<float>(1.0 / rate);
  const int frames = std::max(1, static_cast<int>(std::lround(seconds * rate)));
  std::printf("pack %s: %zu sections, character '%s' with %d joints, %zu clips\n", path.c_str(),
              pack->sections().size(), model->name().c_str(), model->skeleton().joint_count(),
              model->clips().size());

  const Run one = run(*model, n, frames, dt, 1);
  const Run many = run(*model, n, frames, dt, static_cast<int>(threads));
  const double per_one = 1e6 * one.seconds / (double(frames) * n);
  const double per_many = 1e6 * many.seconds / (double(frames) * n);
  std::printf("stepped %d characters for %d frames (%.1f s at %.0f Hz) through update_batch\n", n, frames,
              seconds, rate);
  std::printf("update cost: %.3f ms per frame for all characters, %.3f us per character (1 thread)\n",
              1e3 * one.seconds / frames, per_one);
  std::printf("update cost: %.3f ms per frame for all characters, %.3f us per character (%d threads), "
              "speed-up %.2fx\n",
              1e3 * many.seconds / frames, per_many, static_cast<int>(threads), one.seconds / many.seconds);
  if (!same_poses(one, many)) {
    std::fprintf(stderr, "anima-embed: 1-thread and %d-thread runs differ\n", static_cast<int>(threads));
    return 1;
  }
  std::printf("1-thread and %d-thread runs end in bit-identical poses\n", static_cast<int>(threads));
  const int show = std::min(n, 5);
  const int head = std::max(model->skeleton().find("Head"), 0);
  for (int i = 0; i < show; ++i) {
    const anima::Character& c = one.characters[static_cast<size_t>(i)];
    const anima::MethodStatus st = c.method().status();
    std::printf("character %d playing %-22s at (%.2f, %.2f) heading %.0f deg, head at height %.2f m\n", i,
                model->clips()[static_cast<size_t>(st.clip)].name().c_str(), c.position().x, c.position().y,
                c.yaw() * 180.0f / 3.14159265f, c.model_matrices()[static_cast<size_t>(head)][3].y);
  }
  return 0;
}
