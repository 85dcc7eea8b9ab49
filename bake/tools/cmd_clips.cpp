// anima-bake clips: selects, resamples and mirrors a character's clips into a clip set pack
// (anima/bake/clip_set.h); the step that manifest clip_sets expand to.
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "anima/bake/clip_set.h"
#include "commands.h"

namespace anima::tools {
namespace {

struct ClipsArgs {
  std::string input;
  std::string output;
  std::string name;
  std::vector<std::string> clips;
  double rate = 0.0;
  bool mirror = false;
};

void run_clips(const ClipsArgs& a) {
  bake::ClipSetOptions options;
  options.name = a.name.empty() ? std::filesystem::path(a.output).stem().string() : a.name;
  options.clips = a.clips;
  if (a.rate != 0.0 && !(a.rate > 0.0 && a.rate <= 1000.0)) {
    fail("clips", "--rate: expected a rate in (0, 1000] Hz, got " + std::to_string(a.rate));
    return;
  }
  options.rate = static_cast<float>(a.rate);
  options.mirror = a.mirror;
  if (auto r = bake::bake_clip_set_file(a.input, a.output, options); !r) {
    fail("clips", r.error().message);
  }
}

}  // namespace

void register_clips(CLI::App& app) {
  auto args = std::make_shared<ClipsArgs>();
  auto* cmd = app.add_subcommand(
      "clips", "Select, resample and mirror a character pack's clips into a clip set pack");
  cmd->add_option("pack", args->input, "character pack (skeleton + clips)")->required();
  cmd->add_option("-o,--output", args->output, "clip set pack to write")->required();
  cmd->add_option("--name", args->name, "clip set name (default: the output's file stem)");
  cmd->add_option("--clip", args->clips, "clip to keep, in order (repeat; default: all)");
  cmd->add_option("--rate", args->rate, "resample every clip to this rate in Hz");
  cmd->add_flag("--mirror", args->mirror, "append mirror images named <clip>_mirror");
  cmd->callback([args] { run_clips(*args); });
}

}  // namespace anima::tools
