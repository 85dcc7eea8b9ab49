// A punch pressed while walking in free roam (samples/game/locomotion.cpp): the walk controller
// switches to the punch strike controller through the ControllerSwitcher's strike entry
// (runtime/control/include/anima/control/switcher.h) and the hand reaches the disc within
// 0.4 s of the press (by latent inversion of the walking pose it took 0.53-1.03 s).
#include "render_util.h"

using namespace anima::render_test;

TEST_CASE("free roam: a punch pressed while walking lands within 0.4 s") {
  if (const std::string why = packs_missing({"humanoid.anpk", "walk_policy.anpk", "punch_policy.anpk"});
      !why.empty()) {
    ANIMA_SKIP(why);
  }
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path dir = anima::test::scratch_dir("render_strikewalk");
  // J at 3.3 s (frame 198 at 60 Hz) while walking; the report at frame 222, 0.4 s later.
  const Shot shot = headless_shot(dir, "walk_punch",
                                  "--packs " + quote(ANIMA_PACKS_DIR) + script_args(222, "walk_punch.txt"),
                                  320, 180);
  const auto& kv = shot.report;
  CHECK(kv.at("hero_running") == "latent controller");
  CHECK(kv.at("hero_state") == "punch");
  const std::string hud = kv.at("hud_status");
  CAPTURE(hud);
  CHECK(hud.find("running  latent controller 'punch_policy', step ") != std::string::npos);
  // Switched from the walk controller (not started from idle): the HUD's switch line.
  CHECK(hud.find("switch  walk_policy -> punch_policy") != std::string::npos);
  CHECK(std::stoi(kv.at("prop_hits")) == 1);
}
