#include "options.h"

#include <cmath>
#include <cstdlib>
#include <string>

#include "anima/bake/planner_scenario.h"
#include "mode.h"

namespace game {
namespace {

bool number(const std::string& s, double lo, double hi, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(out) && out >= lo && out <= hi;
}

}  // namespace

const char* usage_text() {
  static const std::string text =
      "usage: anima-game [options]\n"
         "  --headless             render offscreen, no window or display needed\n"
         "  --frames N             stop after N frames (headless default 120)\n"
         "  --input SCRIPT         timed key/stick/mouse events (see docs/game.md)\n"
         "  --screenshot FILE.png  write the last frame (headless)\n"
         "  --benchmark SECONDS    time frames, write --csv, print min/median/max\n"
         "  --csv FILE             benchmark CSV (default anima-game-benchmark.csv)\n"
         "  --report FILE          write a key=value summary of the run\n"
         "  --crowd N              add N wandering characters (0..1000)\n"
         "  --pack FILE            load this pack (repeatable); default: every pack in --packs\n"
         "  --packs DIR            folder of packs (default: <exe>/../packs)\n"
         "  --builtin              add the procedural test rig (no pack needed)\n"
         "  --character NAME       the hero's character (default humanoid)\n"
         "  --width W --height H   resolution (default 1280x720)\n"
         "  --shadow-size N        shadow map resolution (256..8192, default 1024)\n"
         "  --mode NAME            start in this mode: " + mode_names() + " (Tab cycles)\n"
         "  --viewer               start in the pack viewer (--mode viewer)\n"
         "  --no-hud               start with the HUD hidden (F1 toggles)\n"
         "  --hero-ai              the hero wanders by itself\n"
         "  --locomotion M         the hero's locomotion method in free roam: latent (the\n"
         "                         latent controllers, default when a walk policy is loaded),\n"
         "                         matching (motion matching) or clips (clip selection)\n"
         "  --crowd-locomotion M   the same for the crowd (default: as the hero)\n"
         "  --validate             enable VK_LAYER_KHRONOS_validation; errors fail the run\n"
         "  --gpu NAME             pick the Vulkan device whose name contains NAME\n"
         "  --no-vsync             present without waiting for vertical blank\n"
         "  --present MODE         auto (default), swapchain or shm: X11 shared memory, which\n"
         "                         auto picks for CPU drivers such as lavapipe\n"
         "  --dt SECONDS           fixed time step of headless runs (default 1/60)\n"
         "  --seed N               crowd seed\n"
         "  --scenario FILE.json   a planner scenario: the climbing gym's first course\n"
         "  --gamepad-db FILE      SDL gamecontrollerdb.txt mappings\n";
  return text.c_str();
}

anima::Result<Options> parse_options(int argc, char** argv) {
  Options o;
  bool frames_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) -> anima::Result<void> {
      if (i + 1 >= argc) return anima::make_error("missing value after " + a);
      out = argv[++i];
      if (out.empty()) return anima::make_error("empty value after " + a);
      return {};
    };
    auto num = [&](double lo, double hi, double& out) -> anima::Result<void> {
      std::string s;
      if (auto r = value(s); !r) return r;
      if (!number(s, lo, hi, out)) {
        return anima::make_error("bad value '" + s + "' for " + a + " (expected a number in [" +
                                 std::to_string(lo) + ", " + std::to_string(hi) + "])");
      }
      return {};
    };
    anima::Result<void> r;
    double d = 0.0;
    if (a == "--headless") {
      o.headless = true;
    } else if (a == "--frames") {
      r = num(1, 1e7, d), o.frames = int(d), frames_given = true;
    } else if (a == "--input") {
      r = value(o.input);
    } else if (a == "--screenshot") {
      r = value(o.screenshot);
    } else if (a == "--benchmark") {
      r = num(0.1, 3600, o.benchmark);
    } else if (a == "--csv") {
      r = value(o.csv);
    } else if (a == "--report") {
      r = value(o.report);
    } else if (a == "--crowd") {
      r = num(0, 1000, d), o.crowd = int(d);
    } else if (a == "--pack") {
      std::string p;
      r = value(p);
      o.packs.push_back(p);
    } else if (a == "--packs") {
      r = value(o.packs_dir);
    } else if (a == "--builtin") {
      o.builtin = true;
    } else if (a == "--character") {
      r = value(o.character);
    } else if (a == "--width") {
      r = num(16, 7680, d), o.width = int(d);
    } else if (a == "--height") {
      r = num(16, 4320, d), o.height = int(d);
    } else if (a == "--shadow-size") {
      r = num(256, 8192, d), o.shadow_size = int(d);
    } else if (a == "--mode") {
      r = value(o.mode);
      if (r && find_mode(o.mode) < 0) {
        r = anima::make_error("unknown mode '" + o.mode + "' for --mode (modes: " + mode_names() +
                              ")");
      }
    } else if (a == "--viewer") {
      o.mode = "viewer";
    } else if (a == "--no-hud") {
      o.hud = false;
    } else if (a == "--hero-ai") {
      o.hero_ai = true;
    } else if (a == "--locomotion" || a == "--crowd-locomotion") {
      std::string& out = a == "--locomotion" ? o.locomotion : o.crowd_locomotion;
      r = value(out);
      if (r && out != "latent" && out != "matching" && out != "clips") {
        r = anima::make_error(a + " takes latent, matching or clips, not '" + out + "'");
      }
    } else if (a == "--validate") {
      o.validate = true;
    } else if (a == "--gpu") {
      r = value(o.gpu);
    } else if (a == "--no-vsync") {
      o.vsync = false;
    } else if (a == "--present") {
      r = value(o.present);
      if (r && o.present != "auto" && o.present != "swapchain" && o.present != "shm") {
        r = anima::make_error("--present takes auto, swapchain or shm, not '" + o.present + "'");
      }
    } else if (a == "--dt") {
      r = num(1e-4, 0.25, o.dt);
    } else if (a == "--seed") {
      r = num(0, 4294967295.0, d), o.seed = unsigned(d);
    } else if (a == "--scenario") {
      r = value(o.scenario);
    } else if (a == "--gamepad-db") {
      r = value(o.gamepad_db);
    } else if (a == "--help" || a == "-h") {
      o.help = true;
    } else {
      return anima::make_error("unknown option '" + a + "' (see --help)");
    }
    if (!r) return r.error();
  }
  if (!o.screenshot.empty() && !o.headless) {
    return anima::make_error("--screenshot needs --headless");
  }
  if (o.headless && !frames_given && o.benchmark <= 0.0) o.frames = 120;
  if (!o.scenario.empty()) {
    if (auto f = anima::bake::load_planner_scenario(o.scenario); !f) return anima::make_error("--scenario: " + f.error().message);
  }
  return o;
}

}  // namespace game
