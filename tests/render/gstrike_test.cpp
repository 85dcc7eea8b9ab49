// Free roam's strike controllers (samples/game/locomotion.h, modes/free_roam.cpp): a scripted
// headless run on the default content in which the hero walks to a target disc, stops and
// punches it. On the latent controllers the punch plays punch_policy (not the punch clips),
// aimed at the disc, and lands only when the right hand reaches it; the HUD names the strike
// controller, its task and the striking joint, and the latent view shows the strikes model.
#include "render_util.h"

using namespace anima::render_test;

TEST_CASE("free roam: the hero punches the target with the punch strike controller") {
  if (const std::string why = packs_missing({"humanoid.anpk", "walk_policy.anpk", "punch_policy.anpk"});
      !why.empty()) {
    ANIMA_SKIP(why);
  }
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path dir = anima::test::scratch_dir("render_gstrike");
  // Walks from 0.2 s to 3.4 s towards the disc ahead on the left, stops, punches at 3.8 s; the
  // screenshot at 4.17 s (frame 250) is mid-strike.
  const Shot shot = headless_shot(dir, "strike",
                                  "--packs " + quote(ANIMA_PACKS_DIR) + script_args(250, "strike.txt"),
                                  1280, 720);
  const auto& kv = shot.report;
  CHECK(kv.at("hero_locomotion") == "latent controller");
  CHECK(kv.at("hero_running") == "latent controller");  // a controller, not the punch clips
  CHECK(kv.at("hero_state") == "punch");
  CHECK(kv.at("hero_clip").empty());
  // The strike landed: the right hand came within reach of the disc (a clip punch would land
  // by time, but the clips are not running; without the strike the disc is not hit).
  CHECK(std::stoi(kv.at("prop_hits")) == 1);
  const std::string hud = kv.at("hud_status");
  CAPTURE(hud);
  CHECK(hud.find("running  latent controller 'punch_policy', step ") != std::string::npos);
  CHECK(hud.find("task  punch at target: ") != std::string::npos);
  CHECK(hud.find("striking joint RightHand  ") != std::string::npos);
  CHECK(hud.find(" of 17  score ") != std::string::npos);
  // The closest the hand came to the disc's centre (horizontal, m), as the HUD prints it.
  const size_t at = hud.find("striking joint RightHand  ");
  REQUIRE(at != std::string::npos);
  const float reach = std::stof(hud.substr(at + std::string("striking joint RightHand  ").size()));
  MESSAGE("right hand closest to the disc centre: " << reach << " m");
  CHECK(reach < 0.12f + 0.12f);  // the disc's radius for collisions plus the joint reach
  // The latent view shows the strikes model (the punch controller's) with its state.
  CHECK(kv.at("latent").rfind("'strikes' for humanoid: ", 0) == 0);
  CHECK(kv.at("latent_candidates") == "17");
  CHECK_FALSE(kv.at("latent_state").empty());
  // The screenshot shows the hero where the report says it stands.
  const Image& img = shot.img;
  const int rx = int(std::stof(kv.at("hero_root_px"))), ry = int(std::stof(kv.at("hero_root_py")));
  const int ty = int(std::stof(kv.at("hero_top_py")));
  REQUIRE(ry - ty > 60);
  // The body between root and head differs from the sky and ground beside it: count pixels of
  // the hero's column that are not the floor grey / sky blue of a column 130 px to the right (clear of the HUD
  // windows at this size).
  int differ = 0, total = 0;
  for (int y = ty; y < ry; y += 2) {
    for (int x = rx - 15; x <= rx + 15; x += 3) {
      ++total;
      const glm::vec3 d = glm::abs(img.at(x, y) - img.at(x + 130, y)) * 255.0f;
      if (std::max(d.x, std::max(d.y, d.z)) > 24.0f) ++differ;
    }
  }
  CHECK(differ > total / 3);
}
