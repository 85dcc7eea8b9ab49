// anima-game: the Vulkan sample game. See docs/game.md for controls, modes and flags.
//
// Exit status: 0 success, 1 runtime failure (packs, Vulkan, display, files), 2 bad command line,
// 3 the run finished but the Vulkan validation layer reported errors (--validate).
#include <stb/stb_image_write.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "content.h"
#include "hud.h"
#include "input.h"
#include "options.h"
#include "platform.h"
#include "renderer.h"
#include "vk_context.h"
#include "world.h"
#include "x11_present.h"

namespace {

using Clock = std::chrono::steady_clock;

int fail(const std::string& message, int code = 1) {
  std::fprintf(stderr, "anima-game: %s\n", message.c_str());
  return code;
}

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string default_packs_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "packs";
  return (exe.parent_path().parent_path() / "packs").string();
}

anima::Result<void> load_content(const game::Options& o, game::Content& content,
                                 std::vector<std::string>& notes) {
  if (o.builtin) {
    if (auto r = game::add_builtin(content); !r) return r;
  }
  std::vector<std::string> packs = o.packs;
  const std::string dir = o.packs_dir.empty() ? default_packs_dir() : o.packs_dir;
  if (packs.empty() && !o.builtin) {
    packs = game::list_packs(dir);
    if (packs.empty()) {
      return anima::make_error("no packs in " + dir +
                               " (build them with `anima-bake build content -o " + dir +
                               "`, pass --pack FILE, or use --builtin)");
    }
  }
  for (const std::string& p : packs) {
    if (auto r = game::load_pack(p, content); !r) return r;
  }
  if (content.characters.empty()) return anima::make_error("no characters loaded");
  return game::finish_content(content, &notes);
}

struct Benchmark {
  std::vector<float> frame_ms, runtime_ms, cpu_ms, wait_ms, crowd_ms, crowd_cpu_ms;
};

int write_benchmark(const Benchmark& b, const std::string& csv, double seconds,
                    const std::string& what) {
  std::ofstream f(csv);
  if (!f) return fail(csv + ": cannot write the benchmark CSV");
  f << "frame,frame_ms,runtime_ms,cpu_ms,gpu_wait_ms,crowd_ms,crowd_cpu_ms\n";
  for (size_t i = 0; i < b.frame_ms.size(); ++i) {
    f << i << ',' << b.frame_ms[i] << ',' << b.runtime_ms[i] << ',' << b.cpu_ms[i] << ','
      << b.wait_ms[i] << ',' << b.crowd_ms[i] << ',' << b.crowd_cpu_ms[i] << '\n';
  }
  if (b.frame_ms.empty()) return fail("benchmark recorded no frames");
  std::vector<float> s = b.frame_ms;
  std::sort(s.begin(), s.end());
  std::vector<float> r = b.runtime_ms;
  std::sort(r.begin(), r.end());
  const float median = s[s.size() / 2];
  std::printf("benchmark: %s, %zu frames in %.1f s\n", what.c_str(), s.size(), seconds);
  std::printf("frame time ms: min %.2f  median %.2f  max %.2f   (median %.1f fps)\n", s.front(),
              median, s.back(), 1000.0f / median);
  std::printf("runtime update ms: min %.3f  median %.3f  max %.3f\n", r.front(), r[r.size() / 2],
              r.back());
  // The crowd's update alone (every agent but the hero): wall and the thread's CPU time.
  auto summary = [](std::vector<float> v) {
    std::sort(v.begin(), v.end());
    double mean = 0.0;
    for (float x : v) mean += x;
    char line[120];
    std::snprintf(line, sizeof line, "mean %.3f  median %.3f  p95 %.3f  max %.3f",
                  mean / double(v.size()), v[v.size() / 2], v[v.size() * 95 / 100], v.back());
    return std::string(line);
  };
  std::printf("crowd update ms: %s\n", summary(b.crowd_ms).c_str());
  std::printf("crowd update cpu ms: %s\n", summary(b.crowd_cpu_ms).c_str());
  std::printf("csv: %s\n", csv.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef __GLIBC__
  // CPU Vulkan drivers (lavapipe) allocate and free vertex buffers of a few hundred KiB per
  // draw; above glibc's default 128 KiB mmap threshold each is a fresh mmap, page faults and an
  // munmap. Serving them from the heap cut lavapipe's frame time by a third with 50 characters.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
  auto parsed = game::parse_options(argc, argv);
  if (!parsed) {
    std::fprintf(stderr, "anima-game: %s\n%s", parsed.error().message.c_str(), game::usage_text());
    return 2;
  }
  const game::Options o = *parsed;
  if (o.help) {
    std::fputs(game::usage_text(), stdout);
    return 0;
  }

  // Content and scripts first: a bad pack must fail the same way with or without a GPU.
  game::Content content;
  std::vector<std::string> notes;  // locomotion methods that are unavailable, and why
  if (auto r = load_content(o, content, notes); !r) return fail(r.error().message);
  for (const game::CharacterAsset& a : content.characters) {
    for (const auto& v : a.latents) std::printf("latent model %s\n", v->description().c_str());
    for (const auto& c : a.controllers) {
      std::printf("latent controller '%s' for %s: %d samples (%s)\n", c.name.c_str(),
                  a.model->name().c_str(), c.policy->sample_count(), c.source.c_str());
    }
    if (a.matching) {
      std::printf("motion matching for %s: %s\n", a.model->name().c_str(),
                  a.matching_source.c_str());
    }
  }
  for (const std::string& n : notes) std::printf("anima-game: %s\n", n.c_str());
  std::optional<game::InputScript> script;
  if (!o.input.empty()) {
    auto s = game::InputScript::load(o.input);
    if (!s) return fail(s.error().message);
    script = std::move(s).value();
  }

  std::unique_ptr<game::Window> window;
  std::unique_ptr<game::ShmPresenter> shm;  // windowed on a CPU driver: see x11_present.h
  game::ContextOptions co;
  co.validation = o.validate;
  co.gpu = o.gpu;
  auto with_surface = [&] {
    co.make_surface = [&](VkInstance i, VkSurfaceKHR* s) { return window->create_surface(i, s); };
  };
  if (!o.headless) {
    auto w = game::Window::create(o.width, o.height, "Anima", o.gamepad_db);
    if (!w) return fail(w.error().message);
    window = std::move(w).value();
    co.instance_extensions = window->vulkan_extensions();
    if (o.present != "swapchain") {
      auto p = game::ShmPresenter::create(window->handle());
      if (p) {
        shm = std::move(p).value();
      } else if (o.present == "shm") {
        return fail("--present shm: " + p.error().message);
      }
    }
    if (!shm) with_surface();
  }
  auto ctx = game::VulkanContext::create(co);
  if (!ctx) return fail(ctx.error().message);
  if (shm && o.present == "auto" &&
      (*ctx)->properties().deviceType != VK_PHYSICAL_DEVICE_TYPE_CPU) {
    // A GPU driver presents without stalling: its swapchain, then.
    shm.reset();
    with_surface();
    ctx = game::VulkanContext::create(co);
    if (!ctx) return fail(ctx.error().message);
  }
  if (shm) std::printf("window: frames shown through X11 shared memory (CPU Vulkan driver)\n");
  const std::string device_name = (*ctx)->properties().deviceName;
  const std::string hud_device = shm ? device_name + "  X11 shm" : device_name;

  game::GameOptions go;
  go.character = o.character;
  go.crowd = o.crowd;
  go.seed = o.seed;
  go.hero_ai = o.hero_ai || (o.benchmark > 0.0 && o.input.empty());
  go.scenario = o.scenario;
  go.mode = o.mode;
  if (!o.locomotion.empty()) game::parse_locomotion(o.locomotion, go.hero_locomotion);
  go.crowd_locomotion = go.hero_locomotion;
  if (!o.crowd_locomotion.empty()) game::parse_locomotion(o.crowd_locomotion, go.crowd_locomotion);
  int status = 0;
  {
    game::RendererConfig rc;
    rc.width = uint32_t(o.width);
    rc.height = uint32_t(o.height);
    rc.vsync = o.vsync && o.benchmark <= 0.0;
    rc.copy_out = shm != nullptr;
    rc.shadow_size = uint32_t(o.shadow_size);
    uint32_t max_joints = 1;
    for (const auto& a : content.characters) {
      max_joints = std::max<uint32_t>(max_joints, uint32_t(a.model->skeleton().joint_count()));
    }
    rc.max_joints = 1 + max_joints * uint32_t(o.crowd + 2);
    auto renderer = game::Renderer::create(**ctx, rc);
    if (!renderer) return fail(renderer.error().message);
    game::Renderer& R = **renderer;

    const game::SceneGeometry geo = game::make_scene_geometry();
    game::World::SceneMeshes ids;
    for (auto [mesh, id] :
         {std::pair{&geo.ground, &ids.ground}, std::pair{&geo.cylinder, &ids.cylinder},
          std::pair{&geo.pole, &ids.pole}, std::pair{&geo.target, &ids.target},
          std::pair{&geo.crate, &ids.crate}}) {
      auto r = R.add_mesh(*mesh);
      if (!r) return fail(r.error().message);
      *id = *r;
    }
    for (auto& a : content.characters) {
      for (int lod = 0; lod < game::CharacterAsset::kLods; ++lod) {
        auto r = R.add_mesh(lod == 0 ? a.mesh : a.lods[lod - 1]);
        if (!r) return fail(a.source + ": " + r.error().message);
        a.gpu_mesh[lod] = *r;
      }
    }
    game::World g(content, go);
    g.set_scene_meshes(ids);
    if (!o.hud) {
      game::InputState toggle;
      toggle.press(game::Key::kF1, true);
      g.update(0.0f, toggle);
    }
    auto hud = game::Hud::create(R, window ? window->handle() : nullptr);
    if (!hud) return fail(hud.error().message);

    game::InputState input;
    game::FrameData frame;
    game::FrameStats stats;
    Benchmark bench;
    constexpr int kWarmup = 30;
    int frame_index = 0;
    auto last = Clock::now();
    Clock::time_point bench_start;
    double sim_time = 0.0;
    bool captured = false;
    int shm_frames = 0;  // frames shown through the ShmPresenter
    while (true) {
      const auto start = Clock::now();
      const double frame_ms = std::chrono::duration<double, std::milli>(start - last).count();
      last = start;
      input.begin_frame();
      if (window) {
        window->poll(input, (*hud)->wants_mouse(), (*hud)->wants_keyboard());
        if (window->should_close()) break;
      }
      if (script) script->apply(float(sim_time), input);
      const double dt = o.headless ? o.dt : std::clamp(frame_ms / 1000.0, 0.0, 0.1);

      uint32_t fw = R.width(), fh = R.height();
      if (window) window->framebuffer_size(fw, fh);
      const auto wait_start = Clock::now();
      auto ok = R.begin_frame(fw, fh);
      if (!ok) {
        status = fail(ok.error().message);
        break;
      }
      const double wait_ms = ms_since(wait_start);
      if (!*ok) continue;
      const auto cpu_start = Clock::now();
      g.update(float(dt), input);
      sim_time += dt;
      g.build_frame(frame, R.joints(), float(R.width()) / float(R.height()));
      const bool last_frame = (o.frames > 0 && frame_index + 1 >= o.frames) || g.quit_requested();
      const bool capture = (o.headless && !o.screenshot.empty() && last_frame) || shm;
      (*hud)->capture_status_text(last_frame && !o.report.empty());
      (*hud)->build(g, stats, hud_device);
      if (auto r = R.end_frame(frame, hud->get(), capture); !r) {
        status = fail(r.error().message);
        break;
      }
      captured = captured || capture;
      const double cpu_ms = ms_since(cpu_start) - 0.0;
      double present_ms = 0.0;
      if (shm) {
        // The previous frame, while this one renders (one frame of latency); waiting for it is
        // counted with the slot wait in gpu_wait_ms.
        const auto present_start = Clock::now();
        auto px = R.previous_frame_pixels();
        auto shown = !px                ? anima::Result<void>(px.error())
                     : px->bgra.empty() ? anima::Result<void>()
                                        : shm->present(px->bgra, px->width, px->height);
        if (!shown) {
          status = fail(shown.error().message);
          break;
        }
        present_ms = ms_since(present_start);
        if (!px->bgra.empty()) ++shm_frames;
      }

      // Smoothed numbers for the HUD; raw ones for the benchmark.
      const float k = 0.1f;
      if (frame_index > 0) stats.frame_ms += k * (float(frame_ms) - stats.frame_ms);
      stats.runtime_ms += k * (g.runtime_ms() - stats.runtime_ms);
      stats.cpu_ms += k * (float(cpu_ms) - stats.cpu_ms);
      stats.gpu_wait_ms += k * (float(wait_ms + present_ms) - stats.gpu_wait_ms);
      stats.drawn_main = R.drawn_main();
      stats.drawn_shadow = R.drawn_shadow();
      stats.shadow_receivers = R.shadow_receivers();
      if (o.benchmark > 0.0) {
        if (frame_index == kWarmup) bench_start = Clock::now();
        if (frame_index > kWarmup) {
          bench.frame_ms.push_back(float(frame_ms));
          bench.runtime_ms.push_back(g.runtime_ms());
          bench.cpu_ms.push_back(float(cpu_ms));
          bench.wait_ms.push_back(float(wait_ms + present_ms));
          bench.crowd_ms.push_back(g.crowd_ms());
          bench.crowd_cpu_ms.push_back(g.crowd_cpu_ms());
          if (ms_since(bench_start) >= o.benchmark * 1000.0) break;
        }
      }
      ++frame_index;
      if (last_frame) break;
    }
    R.wait_idle();
    if (status == 0 && !o.screenshot.empty()) {
      if (!captured) {
        status = fail("no frame was captured for the screenshot");
      } else if (auto px = R.read_pixels(); !px) {
        status = fail(px.error().message);
      } else {
        for (size_t i = 3; i < px->size(); i += 4) (*px)[i] = 255;
        if (!stbi_write_png(o.screenshot.c_str(), int(R.width()), int(R.height()), 4, px->data(),
                            int(R.width()) * 4)) {
          status = fail(o.screenshot + ": cannot write the PNG");
        } else {
          std::printf("screenshot: %s\n", o.screenshot.c_str());
        }
      }
    }
    if (status == 0 && o.benchmark > 0.0) {
      const std::string what = std::to_string(g.agents().size()) + " character(s) at " +
                               std::to_string(R.width()) + "x" + std::to_string(R.height()) +
                               " on " + device_name;
      status = write_benchmark(bench, o.csv, ms_since(bench_start) / 1000.0, what);
    }
    if (status == 0 && !o.report.empty()) {
      std::ofstream f(o.report);
      const game::Agent& h = g.hero();
      const game::AgentStatus st = g.status(h);
      const glm::vec3 root(st.position.x, 0.0f, st.position.y);
      const glm::vec2 px = g.project(root, float(R.width()), float(R.height()));
      const float height = content.characters[size_t(h.asset)].height;
      const glm::vec2 top =
          g.project(root + glm::vec3(0.0f, height, 0.0f), float(R.width()), float(R.height()));
      // Where the sun puts the shadow of the hero's middle on the ground, and two ground points
      // 1.2 m to either side of it, across the light (tests compare their brightness).
      const glm::vec3 sun = glm::normalize(g.lighting().sun_direction);
      const glm::vec3 shadow = root - glm::vec3(sun.x, 0.0f, sun.z) * (0.5f * height / sun.y);
      const glm::vec3 across = 1.2f * glm::normalize(glm::vec3(-sun.z, 0.0f, sun.x));
      const glm::vec2 spx = g.project(shadow, float(R.width()), float(R.height()));
      const glm::vec2 side_a = g.project(shadow + across, float(R.width()), float(R.height()));
      const glm::vec2 side_b = g.project(shadow - across, float(R.width()), float(R.height()));
      f << "hero_shadow_px=" << spx.x << "\nhero_shadow_py=" << spx.y
        << "\nbeside_shadow_a=" << side_a.x << ',' << side_a.y << "\nbeside_shadow_b=" << side_b.x
        << ',' << side_b.y << '\n';
      f << "frames=" << frame_index << "\nwidth=" << R.width() << "\nheight=" << R.height()
        << "\ndevice=" << device_name << "\nmode=" << g.mode().name()
        << "\nhero_x=" << root.x << "\nhero_z=" << root.z << "\nhero_yaw=" << st.yaw
        << "\nhero_root_px=" << px.x << "\nhero_root_py=" << px.y << "\nhero_top_px=" << top.x
        << "\nhero_top_py=" << top.y << "\nhero_state=" << st.state << "\nhero_clip=" << st.clip_name
        << "\ncharacters=" << g.agents().size() << "\nhero_locomotion=" << game::locomotion_name(g.locomotion(0))
        << "\ncrowd_locomotion=" << game::locomotion_name(g.locomotion(1))
        << "\nhero_running=" << (h.locomotion ? h.locomotion->active().name() : st.method)
        << "\nhero_switches=" << (h.locomotion ? h.locomotion->switches() : 0)
        << "\ninertialize=" << (g.inertialize() ? 1 : 0) << "\n";
      int hits = 0;
      for (const auto& p : g.props()) hits += p.hits;
      const auto& ha = content.characters[size_t(h.asset)];
      f << "hero_triangles=" << ha.triangles[0] << "/" << ha.triangles[1] << "/" << ha.triangles[2]
        << "/" << ha.triangles[3] << "\ndraws_main=" << R.drawn_main()
        << "\ndraws_shadow=" << R.drawn_shadow() << "\nshadow_receivers=" << R.shadow_receivers()
        << "\npresent="
        << (o.headless ? "none"
            : shm      ? "shm"
                       : "swapchain")
        << "\nshm_frames=" << shm_frames << "\n";
      const game::LatentPanelInfo& li = (*hud)->latent_info();
      if (li.drawn) {
        f << "latent=" << li.description << "\nlatent_models=" << li.models
          << "\nlatent_plot=" << li.x0 << ',' << li.y0 << ',' << li.x1 << ',' << li.y1
          << "\nlatent_cells=" << li.cells_done << '/' << li.cells_total << "\nlatent_marker=";
        if (li.marker) f << li.marker_x << ',' << li.marker_y;
        f << "\nlatent_state=";
        if (li.state) f << li.state_x << ',' << li.state_y;
        f << "\nlatent_candidates=" << li.candidates << "\n";
      } else {
        f << "latent=none\n";
      }
      f << "hud_status=" << (*hud)->status_text() << "\n";
      f << "prop_hits=" << hits
        << "\nshadow_filter=" << (R.shadow_filtered() ? "linear" : "nearest") << "\n";
      if (!f) status = fail(o.report + ": cannot write the report");
    }
    hud->reset();
  }
  if (o.validate) {
    const auto& c = (*ctx)->validation_counts();
    std::printf("vulkan validation: %d errors, %d warnings\n", c.errors.load(), c.warnings.load());
    if (c.errors.load() > 0 && status == 0) status = 3;
  }
  return status;
}
