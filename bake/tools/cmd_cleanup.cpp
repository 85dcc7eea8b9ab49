// anima-bake cleanup: foot-skate cleanup of a pack's clips (anima/bake/cleanup.h), so imported
// capture is cleaned once in the pipeline (docs/constraints.md).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "anima/bake/cleanup.h"
#include "commands.h"

namespace anima::tools {
namespace {

struct CleanupArgs {
  std::string input;
  std::string output;
  std::vector<std::string> clips;
  double ground = NAN;
  double contact_height = NAN, contact_speed = NAN, release_speed = NAN, release_cone_deg = NAN,
         blend_out = NAN;
  bool quiet = false;
};

void run_cleanup(const CleanupArgs& a) {
  bake::CleanupOptions options;
  options.clips = a.clips;
  constraints::FootCleanupParams& p = options.params;
  const auto set = [&](double value, const char* flag, double lo, double hi, float& out) {
    if (std::isnan(value)) return true;
    if (!(value >= lo && value <= hi)) {
      fail("cleanup", std::string(flag) + ": expected a value in [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "], got " + std::to_string(value));
      return false;
    }
    out = static_cast<float>(value);
    return true;
  };
  float cone_deg = 0.0f;
  if (!set(a.contact_height, "--contact-height", 0.0, 1.0, p.contact_height) ||
      !set(a.contact_speed, "--contact-speed", 0.0, 10.0, p.contact_speed) ||
      !set(a.release_speed, "--release-speed", 0.0, 10.0, p.release_speed) ||
      !set(a.release_cone_deg, "--release-cone", 0.0, 90.0, cone_deg) ||
      !set(a.blend_out, "--blend-out", 0.0, 5.0, p.blend_out) ||
      !set(a.ground, "--ground", -1000.0, 1000.0, p.ground_height)) {
    return;
  }
  if (!std::isnan(a.release_cone_deg)) p.release_cone = cone_deg * 3.14159265f / 180.0f;
  options.estimate_ground = std::isnan(a.ground);
  std::vector<bake::CleanupClipReport> report;
  if (auto r = bake::bake_cleanup_file(a.input, a.output, options, &report); !r) {
    fail("cleanup", r.error().message);
    return;
  }
  if (a.quiet) return;
  for (const auto& c : report) {
    std::printf("%-28s %5d frames  floor %+.3f m (slope %+.4f %+.4f)  locked %5.1f%%  unreached %d\n", c.clip.c_str(),
                c.frames, c.stats.ground_height, c.stats.ground_slope.x, c.stats.ground_slope.y, 100.0 * c.stats.contact_frames / std::max(c.frames, 1),
                c.stats.unreached_frames);
  }
}

}  // namespace

void register_cleanup(CLI::App& app) {
  auto args = std::make_shared<CleanupArgs>();
  auto* cmd = app.add_subcommand("cleanup", "Foot-skate cleanup of a pack's clips (feet pinned while in contact)");
  cmd->add_option("pack", args->input, "pack with a skeleton and clips")->required();
  cmd->add_option("-o,--output", args->output, "pack to write (every other section copied)")->required();
  cmd->add_option("--clip", args->clips, "clip to clean (repeat; default: all)");
  cmd->add_option("--ground", args->ground, "floor height in metres (default: estimated per clip)");
  cmd->add_option("--contact-height", args->contact_height, "contact starts below this height, m (0.03)");
  cmd->add_option("--contact-speed", args->contact_speed, "contact starts below this speed, m/s (0.45)");
  cmd->add_option("--release-speed", args->release_speed, "release needs an input speed above this, m/s (0.50)");
  cmd->add_option("--release-cone", args->release_cone_deg, "release cone half-angle from vertical, deg (69)");
  cmd->add_option("--blend-out", args->blend_out, "release blend time, s (0.2)");
  cmd->add_flag("-q,--quiet", args->quiet, "print nothing on success");
  cmd->callback([args] { run_cleanup(*args); });
}

}  // namespace anima::tools
