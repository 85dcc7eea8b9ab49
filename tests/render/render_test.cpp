// Render tests: anima-game is run as a player would run it (headless, scripted input) and its
// output is checked: the screenshot shows the character where the game says it stands, the ground
// and the sky; bad packs and flags fail with one clear line and a non-zero status; a run under
// Vulkan's validation layer ends cleanly with no errors.
//
// Scenes use the default content (build/packs/humanoid.anpk) when it has been baked, else the
// built-in test rig, and say which in the test output.
#include <cmath>
#include <cstdio>

#include "render_util.h"

using namespace anima::render_test;

TEST_CASE("a scripted headless scene shows the character at its projected root, ground and sky") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path dir = anima::test::scratch_dir("render_scene");
  const Shot shot = headless_shot(dir, "scene", content_args() + " --no-hud" + script_args(120, "walk.txt"),
                                  640, 360);
  const auto& kv = shot.report;
  const Image& img = shot.img;
  REQUIRE(kv.count("hero_root_px"));

  // The script walked the hero forward, then stopped.
  CHECK(std::stof(kv.at("hero_z")) > 1.0f);
  CHECK(kv.at("hero_state") == "idle");

  // Not blank, not uniform: luminance varies and many distinct colours appear.
  double sum = 0.0, sum2 = 0.0;
  std::vector<uint32_t> colours;
  for (int y = 0; y < img.h; y += 2) {
    for (int x = 0; x < img.w; x += 2) {
      const glm::vec3 c = img.at(x, y);
      const double l = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
      sum += l, sum2 += l * l;
      const unsigned char* p = &img.px[size_t(y * img.w + x) * 3];
      colours.push_back(uint32_t(p[0]) << 16 | uint32_t(p[1]) << 8 | p[2]);
    }
  }
  const double n = double(colours.size());
  const double stddev = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
  std::sort(colours.begin(), colours.end());
  const size_t distinct = size_t(std::unique(colours.begin(), colours.end()) - colours.begin());
  CHECK(stddev > 0.03);
  CHECK(distinct > 200);

  // Sky at the top (blue over red), ground at the bottom (grey: no strong blue cast), and they
  // differ.
  const glm::vec3 sky = mean(img, 0, 0, img.w, img.h / 12);
  const glm::vec3 ground = mean(img, 0, img.h * 11 / 12, img.w, img.h);
  CAPTURE(sky);
  CAPTURE(ground);
  CHECK(sky.z - sky.x > 0.08f);
  CHECK(std::fabs(ground.z - ground.x) < 0.1f);
  CHECK(glm::length(sky - ground) > 0.1f);

  // The character: around its projected root, between the root and the top of its head, many
  // pixels differ from the ground; beside it, on the same rows, far fewer do.
  const float rx = std::stof(kv.at("hero_root_px")), ry = std::stof(kv.at("hero_root_py"));
  const float tx = std::stof(kv.at("hero_top_px")), ty = std::stof(kv.at("hero_top_py"));
  CAPTURE(rx);
  CAPTURE(ry);
  REQUIRE(rx > 0.0f);
  REQUIRE(rx < float(img.w));
  REQUIRE(ry > 0.0f);
  REQUIRE(ry < float(img.h));
  REQUIRE(ry - ty > 30.0f);  // the character is tall enough on screen to measure
  const float height = ry - ty;
  const int x0 = int(0.5f * (rx + tx) - 0.2f * height), x1 = int(0.5f * (rx + tx) + 0.2f * height);
  const int y0 = int(ty), y1 = int(ry);
  const glm::vec3 ref = mean(img, x0 - int(height), y1 + 2, x1 + int(height), y1 + 12);
  const float body = differing(img, x0, y0, x1, y1, ref, 0.12f);
  const int w = x1 - x0;
  const float left = differing(img, x0 - 2 * w, y0 + int(0.5f * height), x0 - w, y1, ref, 0.12f);
  const float right = differing(img, x1 + w, y0 + int(0.5f * height), x1 + 2 * w, y1, ref, 0.12f);
  CAPTURE(body);
  CAPTURE(left);
  CAPTURE(right);
  CHECK(body > 0.15f);
  CHECK(body > 2.0f * std::min(left, right));

  // The hero's shadow darkens the ground (the shadow lookup runs where a caster's shadow can
  // fall, see Renderer::draw_ground): the ground under the shadow of its middle is darker than
  // the ground 1.2 m to either side of it, across the light.
  auto luminance_at = [&](float x, float y) {
    const glm::vec3 c = mean(img, int(x) - 2, int(y) - 2, int(x) + 3, int(y) + 3);
    return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
  };
  auto point = [&](const std::string& key) {
    const std::string v = kv.at(key);
    return glm::vec2(std::stof(v.substr(0, v.find(','))), std::stof(v.substr(v.find(',') + 1)));
  };
  const float sx = std::stof(kv.at("hero_shadow_px")), sy = std::stof(kv.at("hero_shadow_py"));
  const glm::vec2 a = point("beside_shadow_a"), b = point("beside_shadow_b");
  REQUIRE(sx > 3.0f);
  REQUIRE(sx < float(img.w - 3));
  REQUIRE(sy > 3.0f);
  REQUIRE(sy < float(img.h - 3));
  const float in_shadow = luminance_at(sx, sy);
  const float beside = std::max(luminance_at(a.x, a.y), luminance_at(b.x, b.y));
  CAPTURE(in_shadow);
  CAPTURE(beside);
  CHECK(in_shadow < 0.8f * beside);
}

TEST_CASE("the pack viewer renders a clip with the skeleton overlay") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path dir = anima::test::scratch_dir("render_viewer");
  const Shot shot = headless_shot(dir, "viewer", content_args() + " --viewer --no-hud --frames 20", 480, 270);
  CHECK(shot.report.at("mode") == "viewer");
  // The overlay's bone colour (display space, drawn over everything) appears.
  const int bone = count_pixels(shot.img, [](glm::vec3 c, int, int) { return c.x > 0.85f && c.y > 0.7f && c.z < 0.35f; });
  CHECK(bone > 20);
}

TEST_CASE("a missing pack fails with one line naming it") {
  const fs::path dir = anima::test::scratch_dir("render_missing_pack");
  const std::string missing = (dir / "no-such.anpk").string();
  const Run r = run_game("--headless --frames 2 --pack " + quote(missing), dir);
  check_one_line_error(r, missing);
}

TEST_CASE("a corrupt pack fails with one line naming it") {
  const fs::path dir = anima::test::scratch_dir("render_corrupt_pack");
  const fs::path bad = dir / "garbage.anpk";
  {
    std::ofstream f(bad, std::ios::binary);
    f << "ANPK this is not a pack at all, just text that starts like one";
  }
  Run r = run_game("--headless --frames 2 --pack " + quote(bad.string()), dir);
  check_one_line_error(r, bad.string());

  // A real pack with one byte flipped in its payload fails its hash check.
  const fs::path good = fs::path(ANIMA_PACKS_DIR) / "humanoid.anpk";
  if (!fs::exists(good)) {
    ANIMA_SKIP(good.string() << " is not baked: the flipped-byte case cannot run");
  }
  std::string bytes = slurp(good);
  REQUIRE(bytes.size() > 256);
  bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 0x5a);
  const fs::path flipped = dir / "flipped.anpk";
  std::ofstream(flipped, std::ios::binary) << bytes;
  r = run_game("--headless --frames 2 --pack " + quote(flipped.string()), dir);
  check_one_line_error(r, flipped.string());
}

TEST_CASE("bad command lines fail with status 2") {
  const fs::path dir = anima::test::scratch_dir("render_bad_flags");
  for (const char* args : {"--frames 0", "--frames many", "--crowd -3", "--bogus",
                           "--screenshot x.png", "--width", "--present mirror"}) {
    CAPTURE(args);
    const Run r = run_game(std::string("--builtin ") + args, dir);
    CHECK(r.status == 2);
    CHECK(r.err.rfind("anima-game: ", 0) == 0);
  }
  // A broken input script names its line.
  const fs::path script = dir / "bad.txt";
  std::ofstream(script) << "0.5 key w down\n1.0 key banana down\n";
  const Run r = run_game("--builtin --headless --frames 2 --input " + quote(script.string()), dir);
  check_one_line_error(r, script.string() + ":2:");
}

TEST_CASE("no display or no Vulkan device fails with one line") {
  const fs::path dir = anima::test::scratch_dir("render_no_device");
  Run r = run_game("--builtin --frames 2", dir, "env -u DISPLAY -u WAYLAND_DISPLAY");
  check_one_line_error(r, "no display");
  // An ICD list naming no driver: the loader finds no device.
  r = run_game("--builtin --headless --frames 2", dir,
               "env VK_ICD_FILENAMES=" + quote((dir / "none.json").string()) +
                   " VK_DRIVER_FILES=" + quote((dir / "none.json").string()));
  check_one_line_error(r, "Vulkan");
}

TEST_CASE("the game quits cleanly after N frames with no Vulkan validation errors") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path layer = "/usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json";
  if (!fs::exists(layer)) {
    ANIMA_SKIP(layer.string() << " is absent (Debian: vulkan-validationlayers)");
  }
  const fs::path dir = anima::test::scratch_dir("render_validation");
  // HUD on, a small crowd, a strike and a switch to the viewer and back: every pipeline and pass.
  const fs::path script = dir / "tour.txt";
  std::ofstream(script) << "0.0 key w down\n0.3 key j tap\n0.5 key tab tap\n0.7 key tab tap\n";
  const Run r =
      run_game(content_args() +
                   " --headless --validate --crowd 3 --frames 60 --width 480 --height 270 "
                   "--input " +
                   quote(script.string()) + " --screenshot " + quote((dir / "v.png").string()),
               dir);
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(r.out.find("vulkan validation: 0 errors, 0 warnings") != std::string::npos);
  CHECK(r.err.find("validation") == std::string::npos);
}

TEST_CASE("in a window the game shows its frames through X11 shared memory or the swapchain") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  if (!fs::exists("/usr/bin/xvfb-run")) {
    ANIMA_SKIP("xvfb-run is absent (Debian: xvfb)");
  }
  const bool validate =
      fs::exists("/usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json");
  const fs::path dir = anima::test::scratch_dir("render_window");
  for (const std::string present : {"auto", "swapchain"}) {
    CAPTURE(present);
    const fs::path report = dir / ("report-" + present + ".txt");
    const Run r =
        run_game(content_args() + " --frames 40 --width 480 --height 270 --present " + present +
                     (validate ? " --validate" : "") + " --report " + quote(report.string()),
                 dir, "xvfb-run -a -s '-screen 0 480x270x24'");
    INFO(r.err);
    REQUIRE(r.status == 0);
    if (validate) CHECK(r.out.find("vulkan validation: 0 errors, 0 warnings") != std::string::npos);
    const auto kv = read_report(report);
    CHECK(kv.at("frames") == "40");
    const bool cpu_driver = kv.at("device").find("llvmpipe") != std::string::npos;
    if (present == "swapchain" || !cpu_driver) {
      CHECK(kv.at("present") == "swapchain");
    } else {
      // lavapipe: every frame but the last is shown from its readback (one frame late).
      CHECK(kv.at("present") == "shm");
      CHECK(r.out.find("X11 shared memory") != std::string::npos);
      CHECK(std::stoi(kv.at("shm_frames")) == 39);
    }
  }
}

namespace {

// Trains a small latent model pack of `clips` of the humanoid with anima-bake embed (well under a
// second for a few clips and 20 iterations) into dir/NAME.anpk.
fs::path make_latent_model(const fs::path& humanoid, const fs::path& dir, const std::string& name,
                           const std::string& clips) {
  const fs::path model = dir / (name + ".anpk");
  const fs::path log = dir / (name + "-embed.txt");
  const std::string cmd = quote(anima::test::bin_dir() + "/anima-bake") + " embed " +
                          quote(humanoid.string()) + " --clips " + clips +
                          " --iterations 20 --quiet -o " + quote(model.string()) + " >" +
                          quote(log.string()) + " 2>&1";
  REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, slurp(log));
  return model;
}

// The baked humanoid the latent-view tests train their models from.
fs::path humanoid_for_latent_tests() { return fs::path(ANIMA_PACKS_DIR) / "humanoid.anpk"; }

// Why the latent-view tests cannot run (they need the baked humanoid and the bake tool), or "".
std::string latent_tests_missing() {
  const std::string bake = anima::test::bin_dir() + "/anima-bake";
  if (!fs::exists(humanoid_for_latent_tests()) || !fs::exists(bake)) {
    return "needs " + humanoid_for_latent_tests().string() + " and " + bake;
  }
  return "";
}

}  // namespace

TEST_CASE("a latent model pack shows the latent view: clip-coloured points, variance, marker") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  if (const std::string why = latent_tests_missing(); !why.empty()) ANIMA_SKIP(why);
  const fs::path humanoid = humanoid_for_latent_tests();
  const fs::path dir = anima::test::scratch_dir("render_latent");
  const fs::path model =
      make_latent_model(humanoid, dir, "walk-model", "walk,walk_turn_left_gentle");

  // The hero walks (a clip the model was trained on) with the HUD on.
  const std::string scene = script_args(60, "walk.txt");
  const Shot with = headless_shot(dir, "with", "--pack " + quote(humanoid.string()) + " --pack " +
                                                   quote(model.string()) + scene,
                                  1280, 720);
  CHECK(with.run.out.find("latent model 'walk-model' for humanoid: ") != std::string::npos);
  const auto& kv = with.report;
  CHECK(kv.at("hero_clip").rfind("walk", 0) == 0);
  REQUIRE(kv.at("latent").rfind("'walk-model' for humanoid: ", 0) == 0);
  CHECK(kv.at("latent").find("2 clips") != std::string::npos);
  CHECK(kv.at("latent_models") == "1");
  CHECK(kv.at("latent_cells") == "400/400");  // the variance image is complete after 60 frames
  const std::vector<float> plot = numbers(kv.at("latent_plot"));
  REQUIRE(plot.size() == 4);
  const std::vector<float> marker = numbers(kv.at("latent_marker"));
  REQUIRE(marker.size() == 2);
  const int x0 = int(plot[0]), y0 = int(plot[1]), x1 = int(plot[2]), y1 = int(plot[3]);
  CAPTURE(kv.at("latent_plot"));
  REQUIRE(x0 >= 0);
  REQUIRE(y0 >= 0);
  REQUIRE(x1 <= 1280);
  REQUIRE(y1 <= 720);
  REQUIRE(x1 - x0 > 100);
  CHECK(marker[0] >= plot[0]);
  CHECK(marker[0] <= plot[2]);
  CHECK(marker[1] >= plot[1]);
  CHECK(marker[1] <= plot[3]);

  const Image& img = with.img;
  // Points coloured by clip: walk red, walk_turn_left_gentle blue (hud.cpp's first two colours).
  const glm::ivec3 walk(230, 90, 70), turn(70, 150, 230);
  const int walk_px = count_colour(img, x0, y0, x1, y1, walk, 12);
  const int turn_px = count_colour(img, x0, y0, x1, y1, turn, 12);
  CAPTURE(walk_px);
  CAPTURE(turn_px);
  CHECK(walk_px > 100);
  CHECK(turn_px > 100);
  // The variance background: blue-grey cells (g, g, g + 20) of several levels, i.e. computed and
  // not uniform (an unfilled grid is one flat grey).
  std::vector<int> levels(256, 0);
  const int background = count_pixels(
      img,
      [&](glm::vec3 c, int, int) {
        const glm::ivec3 p(glm::round(c * 255.0f));
        if (std::abs(p.x - p.y) > 1 || std::abs(p.z - p.x - 20) > 2) return false;
        ++levels[size_t(p.x)];
        return true;
      },
      x0, y0, x1, y1);
  int distinct = 0, lo = 255, hi = 0;
  for (int g = 0; g < 256; ++g) {
    if (levels[size_t(g)] < 50) continue;  // a level that fills at least part of one cell
    ++distinct, lo = std::min(lo, g), hi = std::max(hi, g);
  }
  CAPTURE(background);
  CAPTURE(distinct);
  CAPTURE(lo);
  CAPTURE(hi);
  CHECK(background > (x1 - x0) * (y1 - y0) / 2);
  CHECK(distinct >= 8);
  CHECK(hi - lo > 60);
  // The marker: a white ring around the reported point.
  const int mx = int(marker[0]), my = int(marker[1]);
  const int ring = count_colour(img, mx - 8, my - 8, mx + 9, my + 9, glm::ivec3(255), 20);
  CAPTURE(ring);
  CHECK(ring > 15);

  // Without the model pack: no panel, and the same box holds none of its colours.
  const Shot without = headless_shot(dir, "without", "--pack " + quote(humanoid.string()) + scene, 1280, 720);
  CHECK(without.report.at("latent") == "none");
  CHECK(without.run.out.find("latent model") == std::string::npos);
  const Image& plain = without.img;
  CHECK(count_colour(plain, x0, y0, x1, y1, walk, 12) < 10);
  CHECK(count_colour(plain, x0, y0, x1, y1, turn, 12) < 10);
  CHECK(count_colour(plain, mx - 8, my - 8, mx + 9, my + 9, glm::ivec3(255), 20) < 5);
}

TEST_CASE("the latent view follows the viewer's clip, across several latent models") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  if (const std::string why = latent_tests_missing(); !why.empty()) ANIMA_SKIP(why);
  const fs::path humanoid = humanoid_for_latent_tests();
  const fs::path dir = anima::test::scratch_dir("render_latent_viewer");
  const fs::path walk = make_latent_model(humanoid, dir, "walk-model", "walk,run");
  const fs::path strike = make_latent_model(humanoid, dir, "strike-model", "punch_forward,kick");
  // The viewer starts on clip 0 (idle, in neither model); each S tap selects the next clip:
  // 1 walk, 9 punch_forward.
  auto view = [&](int taps, const std::string& name) {
    const fs::path script = tap_script(dir, name, std::string(size_t(taps), 's'));
    return headless_shot(dir, name, "--pack " + quote(humanoid.string()) + " --pack " + quote(walk.string()) +
                                         " --pack " + quote(strike.string()) + " --viewer --frames 75 --input " +
                                         quote(script.string()),
                         1280, 720)
        .report;
  };
  const auto idle = view(0, "idle");
  CHECK(idle.at("mode") == "viewer");
  CHECK(idle.at("latent_models") == "2");
  CHECK(idle.at("latent_marker").empty());  // idle is in neither training set
  const auto on_walk = view(1, "walk");
  CHECK(on_walk.at("latent").rfind("'walk-model' for humanoid", 0) == 0);
  CHECK_FALSE(on_walk.at("latent_marker").empty());
  const auto on_punch = view(9, "punch");
  CHECK(on_punch.at("latent").rfind("'strike-model' for humanoid", 0) == 0);
  CHECK_FALSE(on_punch.at("latent_marker").empty());
}

TEST_CASE("the constraints mode shows its scenes on the walk and punch controllers' output") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path dir = anima::test::scratch_dir("render_constraints");
  // With the default content's walk_policy.anpk loaded the walking scenes run on the latent walk
  // controller, which draws its heading as an orange arrow; with punch_policy.anpk beside
  // humanoid.anpk the punches run on the punch controller, which draws its strike target as an
  // orange cross. Without them they play clips (and draw nothing orange).
  const fs::path policy = fs::path(ANIMA_PACKS_DIR) / "walk_policy.anpk";
  const fs::path punch = fs::path(ANIMA_PACKS_DIR) / "punch_policy.anpk";
  const bool controller = fs::exists(policy) && fs::exists(punch) && content_args() != "--builtin";
  const std::string content = content_args() + (controller ? " --pack " + quote(policy.string()) : "");
  if (!controller) {
    const char* ci = std::getenv("CI");
    if (ci && std::string(ci) == "true") FAIL("the default content (walk_policy.anpk, punch_policy.anpk) is not baked");
    MESSAGE("no " << policy.string() << " or " << punch.string() << ": the scenes play clips");
  }
  struct Counts {
    int magenta = 0, green = 0, orange = 0;
    Image img;
  };
  // `keys`: taps 0.1 s apart ("s": next scene, "q": cleanup, "e": the scene's constraint).
  const auto shot = [&](const char* name, const std::string& keys, int frames) {
    const fs::path script = tap_script(dir, name, keys);
    Counts c;
    const Shot s = headless_shot(dir, name,
                                 content + " --no-hud --mode constraints --frames " + std::to_string(frames) +
                                     " --input " + quote(script.string()),
                                 480, 270);
    CHECK(s.report.at("mode") == "constraints");
    c.img = s.img;
    const auto pixels = [&](auto pred) { return count_pixels(c.img, [&](glm::vec3 p, int, int) { return pred(p); }); };
    c.magenta = pixels([](glm::vec3 p) { return p.x > 0.8f && p.y < 0.4f && p.z > 0.7f; });  // props' wireframes
    c.green = pixels([](glm::vec3 p) { return p.x < 0.4f && p.y > 0.8f && p.z < 0.45f; });   // planted feet
    c.orange = pixels([](glm::vec3 p) { return p.x > 0.85f && p.y > 0.3f && p.y < 0.6f && p.z < 0.15f; });  // heading
    return c;
  };
  const auto changed = [](const Image& a, const Image& b) {
    int n = 0;
    for (int y = 0; y < a.h; ++y) {
      for (int x = 0; x < a.w; ++x) n += glm::length(a.at(x, y) - b.at(x, y)) > 0.2f;
    }
    return n;
  };
  // 1. Foot-skate cleanup on the controller's walk: planted-foot markers; Q removes them.
  const Counts cleanup = shot("cleanup", "", 90), raw = shot("cleanup_off", "q", 90);
  CAPTURE(cleanup.green);
  CAPTURE(cleanup.orange);
  CHECK(cleanup.green > 4);
  CHECK(raw.green < cleanup.green);
  if (controller) CHECK(cleanup.orange > 20);
  // 2. Hands on hips while the controller walks: E (constraint off) changes the character.
  const Counts hips = shot("hips", "s", 120), arms = shot("hips_off", "se", 120);
  const int moved = changed(hips.img, arms.img);
  CAPTURE(moved);
  if (controller) CHECK(hips.orange > 20);
  CHECK(moved > 60);
  // 3. Pointing at the circling target (drawn in magenta).
  const Counts point = shot("point", "ss", 90);
  CHECK(point.magenta > 20);
  if (controller) CHECK(point.orange > 20);
  // 4. The punch controller punching beside the pole with its left hand on the pole: the pole,
  // the strike target, and E (the hand free) changes the character.
  const Counts pole = shot("pole", "sss", 90), pole_free = shot("pole_off", "ssse", 90);
  const int gripped = changed(pole.img, pole_free.img);
  CAPTURE(pole.orange);
  CAPTURE(gripped);
  CHECK(pole.magenta > 100);
  CHECK(gripped > 60);
  // 5. The punch controller striking at the cylinder's axis: the wireframe and the target; with
  // E off the fist goes into the cylinder, so the character differs (the depth itself is measured
  // in tests/runtime/constraints/punch_stage_test.cpp: 16 cm without, under 2 mm with).
  const Counts cylinder = shot("cylinder", "ssss", 90), into = shot("cylinder_off", "sssse", 90);
  const int pushed = changed(cylinder.img, into.img);
  CAPTURE(cylinder.orange);
  CAPTURE(pushed);
  CHECK(cylinder.magenta > 200);
  CHECK(pushed > 60);
  if (controller) {
    CHECK(pole.orange > 20);
    CHECK(cylinder.orange > 20);
  } else {
    CHECK(cylinder.orange < 5);  // clip playback: no controller task drawn
  }
}

TEST_CASE("the doodle mode performs its scripted sketch: recognized gestures coloured, character drawn") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path dir = anima::test::scratch_dir("render_doodle");
  // 7 s of the demo sketch: walks, a leap and the start of a front flip have been drawn.
  const Shot shot = headless_shot(dir, "doodle", content_args() + " --mode doodle --no-hud --frames 420", 640, 360);
  CHECK(shot.report.at("mode") == "doodle");
  const Image& img = shot.img;
  // Gesture colours appear only once the recognizer has found gestures (unrecognized ink is
  // near-black): red, blue and green strokes on the sketch plane.
  const int red = count_pixels(img, [](glm::vec3 c, int, int) { return c.x > 0.85f && c.y < 0.5f && c.z < 0.45f; });
  const int blue =
      count_pixels(img, [](glm::vec3 c, int, int) { return c.z > 0.85f && c.x < 0.4f && c.y > 0.4f && c.y < 0.7f; });
  const int green = count_pixels(img, [](glm::vec3 c, int, int) { return c.y > 0.7f && c.x < 0.35f && c.z < 0.5f; });
  const int mesh = count_pixels(
      img,
      [](glm::vec3 c, int, int) {
        return c.x > 0.6f && std::fabs(c.x - c.y) < 0.08f && std::fabs(c.y - c.z) < 0.12f && c.x < 0.95f;
      },
      0, img.h / 4 + 1, img.w, img.h * 3 / 4);
  CAPTURE(red);
  CAPTURE(blue);
  CAPTURE(green);
  CHECK(red > 20);
  CHECK(blue > 20);
  CHECK(green > 20);
  CHECK(mesh > 200);
}

TEST_CASE("the doodle mode in 3D maps a sketch drawn over the scene onto ground and vertical planes") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path dir = anima::test::scratch_dir("render_doodle_3d");
  const fs::path script = dir / "input.txt";
  // Z: 3D; Space: the demo sketch, projected through the camera and processed like pen input.
  anima::test::write_text(script, "0.1 key z tap\n0.4 key space tap\n");
  const Shot shot = headless_shot(
      dir, "doodle3d", content_args() + " --mode doodle --no-hud --frames 700 --input " + quote(script.string()), 640,
      360);
  // The sketch back-projected onto the vertical planes (orange) and the ground path of the
  // gestures' start and end points (blue) are drawn.
  const int orange = count_pixels(
      shot.img, [](glm::vec3 c, int, int) { return c.x > 0.85f && c.y > 0.3f && c.y < 0.6f && c.z < 0.35f; });
  const int blue = count_pixels(
      shot.img, [](glm::vec3 c, int, int) { return c.z > 0.85f && c.x < 0.35f && c.y > 0.25f && c.y < 0.55f; });
  CAPTURE(orange);
  CAPTURE(blue);
  CHECK(orange > 100);
  CHECK(blue > 50);
}

TEST_CASE("the doodle mode performs with a drawn character: its strokes drawn on its armature") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path dir = anima::test::scratch_dir("render_doodle_drawn");
  const fs::path script = dir / "input.txt";
  // X starts drawing a character; X again with no strokes builds the demo character's armature,
  // which then performs the demo sketch.
  anima::test::write_text(script, "0.1 key x tap\n0.3 key x tap\n");
  const Shot shot = headless_shot(
      dir, "drawn", content_args() + " --mode doodle --no-hud --frames 420 --input " + quote(script.string()), 640, 360);
  // The annotations (cyan, a colour only the drawn character uses) and the link strokes
  // (near-white) of the drawn character are drawn.
  const int cyan = count_pixels(shot.img, [](glm::vec3 c, int, int) { return c.x < 0.35f && c.y > 0.75f && c.z > 0.75f; });
  const int white = count_pixels(
      shot.img, [](glm::vec3 c, int, int) { return c.x > 0.9f && c.y > 0.9f && c.z > 0.85f; }, 0, shot.img.h / 3 + 1);
  CAPTURE(cyan);
  CAPTURE(white);
  CHECK(cyan > 5);
  CHECK(white > 60);
}

TEST_CASE("path following: the character walks the drawn path, interpreted live by segments") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path dir = anima::test::scratch_dir("render_path_follow");
  // 10 s: the auto pen has drawn 12 m of S curve; the character trails it by about 3 s.
  const Shot shot = headless_shot(dir, "path_follow", content_args() + " --mode path_follow --no-hud --frames 600",
                                  480, 270);
  CHECK(shot.report.at("mode") == "path_follow");
  const Image& img = shot.img;
  // The path's yellow trail, and the character (its blue-white tint) at the centre of the view,
  // where the camera follows it: ground and props are grey, white, red or brown there.
  const int trail = count_pixels(img, [](glm::vec3 c, int, int) { return c.x > 0.8f && c.y > 0.6f && c.z < 0.4f; });
  const int body = count_pixels(
      img, [](glm::vec3 c, int, int) { return c.z > c.x + 0.35f; }, img.w / 2 - img.w / 5 + 1, img.h * 45 / 100 + 1,
      img.w / 2 + img.w / 5, img.h);
  MESSAGE("trail " << trail << ", body " << body);
  CHECK(trail > 60);  // 26 after 1 s, 166 after 10 s
  CHECK(body > 100);  // 21 before the first segment is committed, 283 after 10 s
}

TEST_CASE("dance partner: a CMU salsa leader plays and the synthetic follower dances with it") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  ANIMA_REQUIRE_MOTIONDATA(data);
  const fs::path dir = anima::test::scratch_dir("render_dance");
  const std::string p = data + "/pairs/salsa_";
  const fs::path pack = dir / "salsa.anpk";
  const auto bake = anima::test::run_bake(
      "segments --dance " + p + "01_leader_cmu60.bvh " + p + "01_follower_cmu61.bvh " + p +
          "02_leader_cmu60.bvh " + p + "02_follower_cmu61.bvh --scale 1.4 --mirror --demo " + p +
          "04_leader_cmu60.bvh -o " + pack.string(),
      dir);
  REQUIRE_MESSAGE(bake.status == 0, bake.err);
  auto count = [&](const std::string& packs, const std::string& name) {
    const Image img = headless_shot(dir, name, packs + " --mode dance --no-hud --frames 200", 480, 270).img;
    // The two dancers' tints near the centre of the view: warm (leader) and cool (follower); gold
    // is not the red targets (little green).
    const int x0 = img.w / 4, y0 = img.h * 3 / 10, x1 = img.w * 3 / 4, y1 = img.h * 9 / 10;
    const int warm = count_pixels(img, [](glm::vec3 c, int, int) { return c.x > c.z + 0.3f && c.y > 0.3f; }, x0, y0, x1, y1);
    const int cool = count_pixels(img, [](glm::vec3 c, int, int) { return c.z > c.x + 0.35f; }, x0, y0, x1, y1);
    MESSAGE(name << ": warm " << warm << ", cool " << cool);
    return std::pair<int, int>{warm, cool};
  };
  const auto with = count(content_args() + " --pack " + quote(pack.string()), "dance");
  const auto without = count(content_args(), "no_database");
  CHECK(with.first > without.first + 100);   // measured 178 against 27
  CHECK(with.second > without.second + 300);  // measured 751 against 142
}

TEST_CASE("the climbing gym shows its course, holds and the planned figure") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  const fs::path dir = anima::test::scratch_dir("render_climbing_gym");
  // 3 s of game time: the plan (about 0.1 s of work, on a worker thread) plays from 0.5 s.
  const Shot shot =
      headless_shot(dir, "gym", content_args() + " --mode climbing_gym --no-hud --frames 180 --dt 0.0166667", 480, 270);
  CHECK(shot.report.at("mode") == "climbing_gym");
  const auto pixels = [&](auto pred) { return count_pixels(shot.img, [&](glm::vec3 c, int, int) { return pred(c); }); };
  const int load = pixels([](glm::vec3 c) { return c.y > 0.7f && c.x < 0.5f && c.z < 0.5f; });  // load-bearing holds
  const int hybrid =
      pixels([](glm::vec3 c) { return c.x > 0.85f && c.y > 0.4f && c.y < 0.8f && c.z < 0.35f; });  // the wall's holds
  const int figure = pixels([](glm::vec3 c) { return c.x < 0.15f && c.y < 0.15f && c.z < 0.15f; });  // the planar figure
  CAPTURE(load);
  CAPTURE(hybrid);
  CAPTURE(figure);
  CHECK(load > 20);
  CHECK(hybrid > 10);
  CHECK(figure > 20);
  // A held-out course from the command line, played with the spline (the default) and switched
  // to the thesis's linear playback by X; the HUD compares their largest velocity jumps.
  const fs::path script = dir / "x-input.txt";
  anima::test::write_text(script, "1.2 key x tap\n");
  const Shot course = headless_shot(dir, "heldout",
                                    content_args() + " --mode climbing_gym --frames 120 --dt 0.0166667 --scenario " +
                                        quote(anima::test::source_dir() + "/content/planner/heldout/monkey_bars_1.json") +
                                        " --input " + quote(script.string()),
                                    480, 270);
  const std::string hud = course.report.at("hud_status");
  CAPTURE(hud);
  CHECK(hud.find("monkey_bars_1") != std::string::npos);
  CHECK(hud.find("playback  linear") != std::string::npos);
  const size_t at = hud.find("largest velocity jump  linear ");
  REQUIRE(at != std::string::npos);
  float linear = 0.0f, spline = 0.0f;
  REQUIRE(std::sscanf(hud.c_str() + at, "largest velocity jump  linear %f m/s (spline %f", &linear, &spline) == 2);
  CHECK(spline < 0.8f * linear);
  const Run bad = run_game("--builtin --headless --mode climbing_gym --frames 2 --scenario " + quote((dir / "missing.json").string()), dir);
  CHECK(bad.status != 0);
  CHECK(bad.err.find("--scenario") != std::string::npos);
}

namespace {

// The default content's walk policy (SKEL + LATM + PLCY), baked by `anima-bake build content`.
fs::path walk_policy_pack() { return fs::path(ANIMA_PACKS_DIR) / "walk_policy.anpk"; }

std::string free_roam_missing() {
  if (!fs::exists(humanoid_for_latent_tests()) || !fs::exists(walk_policy_pack())) {
    return "needs " + humanoid_for_latent_tests().string() + " and " + walk_policy_pack().string() +
           " (anima-bake build content -o build/packs)";
  }
  return "";
}

}  // namespace

TEST_CASE("free roam: the hero walks on the latent controller, HUD lines and the state on the latent view") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  if (const std::string why = free_roam_missing(); !why.empty()) ANIMA_SKIP(why);
  const fs::path dir = anima::test::scratch_dir("render_free_roam");
  const std::string packs = "--pack " + quote(humanoid_for_latent_tests().string()) + " --pack " +
                            quote(walk_policy_pack().string());
  // 2.5 s: walking since 0.2 s, veered right between 1.2 and 2.0 s.
  const std::string scene = script_args(150, "free_roam.txt");
  const Shot latent = headless_shot(dir, "latent", packs + scene, 1280, 720);
  CHECK(latent.run.out.find("latent controller 'walk_policy' for humanoid: ") != std::string::npos);
  CHECK(latent.run.out.find("motion matching for humanoid: built at load from ") != std::string::npos);
  const auto& kv = latent.report;
  // The default: the latent controller for hero and crowd, running now (not idle, not a strike).
  CHECK(kv.at("hero_locomotion") == "latent controller");
  CHECK(kv.at("crowd_locomotion") == "latent controller");
  CHECK(kv.at("hero_running") == "latent controller");
  CHECK(std::stof(kv.at("hero_z")) > 1.5f);  // it walked forward
  // The HUD's status window: the method, the task, the chosen action and its score.
  const std::string hud = kv.at("hud_status");
  CAPTURE(hud);
  CHECK(hud.find("running  latent controller 'walk_policy', step ") != std::string::npos);
  CHECK(hud.find("task  heading ") != std::string::npos);
  CHECK(hud.find(" of 17  score ") != std::string::npos);
  CHECK(hud.find("latent  (") != std::string::npos);
  CHECK(hud.find("strike target  ") != std::string::npos);
  // The latent view shows the controller's model with its state and 17 candidates.
  REQUIRE(kv.at("latent").rfind("'walk' for humanoid: ", 0) == 0);
  CHECK(kv.at("latent_models") == "1");  // the policy pack's copy of the model shows once
  CHECK(kv.at("latent_candidates") == "17");
  const std::vector<float> plot = numbers(kv.at("latent_plot"));
  const std::vector<float> state = numbers(kv.at("latent_state"));
  REQUIRE(plot.size() == 4);
  REQUIRE(state.size() == 2);
  CHECK(state[0] >= plot[0]);
  CHECK(state[0] <= plot[2]);
  CHECK(state[1] >= plot[1]);
  CHECK(state[1] <= plot[3]);
  const Image& img = latent.img;
  const int x0 = int(plot[0]), y0 = int(plot[1]), x1 = int(plot[2]), y1 = int(plot[3]);
  // The state: a yellow disc of radius 5 at the reported point (nothing else in the panel is
  // that colour); the candidates: cyan squares around it.
  const int sx = int(state[0]), sy = int(state[1]);
  const glm::ivec3 yellow(255, 255, 0), cyan(0, 255, 255);
  const int disc = count_colour(img, sx - 7, sy - 7, sx + 8, sy + 8, yellow, 16);
  const int cyan_px = count_colour(img, x0, y0, x1, y1, cyan, 16);
  CAPTURE(disc);
  CAPTURE(cyan_px);
  CHECK(disc > 40);
  CHECK(count_colour(img, x0, y0, x1, y1, yellow, 16) < disc + 40);
  CHECK(cyan_px > 20);

  // Clip selection for the hero: no controller state on the view, the clip's ring instead.
  const Shot clips = headless_shot(dir, "clips", packs + scene + " --locomotion clips", 1280, 720);
  const auto& kc = clips.report;
  CHECK(kc.at("hero_locomotion") == "clip selection");
  CHECK(kc.at("crowd_locomotion") == "clip selection");
  CHECK(kc.at("hero_running") == "clip selection");
  CHECK(kc.at("latent_state").empty());
  const Image& plain = clips.img;
  CHECK(count_colour(plain, x0, y0, x1, y1, yellow, 16) < 10);
  CHECK(count_colour(plain, x0, y0, x1, y1, cyan, 16) < 10);
}

TEST_CASE("free roam: motion matching runs the hero, switched to in the HUD with M") {
  if (!vulkan_missing().empty()) ANIMA_SKIP("no Vulkan device: " << vulkan_missing());
  if (const std::string why = free_roam_missing(); !why.empty()) ANIMA_SKIP(why);
  const fs::path dir = anima::test::scratch_dir("render_free_roam_mm");
  // M at 0.1 s: latent controller -> motion matching for the hero; the crowd stays latent.
  const fs::path script = dir / "mm.txt";
  anima::test::write_text(script, "0.1 key m tap\n" + slurp(fs::path(ANIMA_GAME_SCRIPTS) /
                                                             "free_roam.txt"));
  const Shot mm = headless_shot(dir, "mm",
                                "--pack " + quote(humanoid_for_latent_tests().string()) + " --pack " +
                                    quote(walk_policy_pack().string()) + " --frames 150 --crowd 3 --input " +
                                    quote(script.string()),
                                1280, 720);
  const auto& kv = mm.report;
  CHECK(kv.at("hero_locomotion") == "motion matching");
  CHECK(kv.at("crowd_locomotion") == "latent controller");
  CHECK(kv.at("hero_running") == "motion matching");
  CHECK(kv.at("hero_state") == "match");
  CHECK(std::stof(kv.at("hero_z")) > 1.5f);
  const std::string hud = kv.at("hud_status");
  CAPTURE(hud);
  CHECK(hud.find("running  motion matching, entry ") != std::string::npos);
  CHECK(kv.at("latent_state").empty());
  // The hero is drawn at its projected root (clear of the HUD at this size): many pixels there
  // differ from the ground below it.
  const Image& img = mm.img;
  const float rx = std::stof(kv.at("hero_root_px")), ry = std::stof(kv.at("hero_root_py"));
  const float ty = std::stof(kv.at("hero_top_py"));
  REQUIRE(ry - ty > 30.0f);
  const float height = ry - ty;
  const glm::vec3 ref = mean(img, int(rx - height), int(ry) + 2, int(rx + height), int(ry) + 12);
  const float body =
      differing(img, int(rx - 0.2f * height), int(ty), int(rx + 0.2f * height), int(ry), ref, 0.12f);
  CAPTURE(body);
  CHECK(body > 0.15f);
}
