// Command line of anima-game. parse_options() validates every flag and value (ranges below) and
// returns a one-line error naming the flag; nothing is opened or created while parsing.
#pragma once

#include <string>
#include <vector>

#include "anima/core/result.h"

namespace game {

struct Options {
  bool headless = false;
  int frames = 0;          // 0: until quit (windowed) / 120 (headless without --benchmark)
  std::string input;       // input script
  std::string screenshot;  // PNG written after the last frame (headless)
  double benchmark = 0.0;  // seconds of measured frames (after 30 warm-up frames)
  std::string csv = "anima-game-benchmark.csv";
  std::string report;  // key=value summary of the run (tests read it)
  int crowd = 0;
  std::vector<std::string> packs;  // --pack, repeatable
  std::string packs_dir;           // default: <exe>/../packs
  bool builtin = false;
  std::string character = "humanoid";
  int width = 1280, height = 720;
  int shadow_size = 1024;
  bool validate = false;
  std::string gpu;
  unsigned seed = 1;
  std::string scenario;  // --scenario FILE.json: the climbing gym's first course
  bool hud = true;
  std::string mode;  // --mode NAME (--viewer: "viewer"); empty: the first registered mode
  bool vsync = true;
  std::string present = "auto";  // auto | swapchain | shm (windowed runs)
  double dt = 1.0 / 60.0;        // fixed step of headless runs
  bool hero_ai = false;
  std::string locomotion, crowd_locomotion;  // latent | matching | clips; empty: the default
  std::string gamepad_db;
  bool help = false;
};

anima::Result<Options> parse_options(int argc, char** argv);
const char* usage_text();

}  // namespace game
