#include "hud.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>
#include <imgui_internal.h>  // ImGuiContext::LogBuffer (capture_status_text)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <string_view>

namespace game {
namespace {

void check_vk(VkResult r) {
  if (r != VK_SUCCESS) std::fprintf(stderr, "anima-game: imgui vulkan: %s\n", vk_result_name(r));
}

ImU32 clip_colour(int clip) {
  static const ImU32 kColours[] = {IM_COL32(230, 90, 70, 255),   IM_COL32(70, 150, 230, 255),
                                   IM_COL32(90, 200, 90, 255),   IM_COL32(230, 190, 60, 255),
                                   IM_COL32(170, 110, 220, 255), IM_COL32(80, 210, 210, 255),
                                   IM_COL32(230, 130, 170, 255), IM_COL32(160, 160, 170, 255)};
  return kColours[static_cast<size_t>(clip < 0 ? 0 : clip) % std::size(kColours)];
}

}  // namespace

anima::Result<std::unique_ptr<Hud>> Hud::create(Renderer& renderer, GLFWwindow* window) {
  std::unique_ptr<Hud> hud(new Hud());
  hud->renderer_ = &renderer;
  VulkanContext& ctx = renderer.context();
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4};
  VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pci.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pci.maxSets = 4;
  pci.poolSizeCount = 1;
  pci.pPoolSizes = &size;
  GAME_VK_TRY(vkCreateDescriptorPool(ctx.device(), &pci, nullptr, &hud->pool_));

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini next to wherever the game was started
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  // Square, borderless panels without anti-aliased edges: their backgrounds are opaque
  // rectangles drawn by the renderer (panel_background), and on a CPU rasterizer every
  // anti-aliasing fringe is more small triangles per frame.
  style.WindowRounding = 0.0f;
  style.WindowBorderSize = 0.0f;
  style.FrameRounding = 0.0f;
  style.AntiAliasedLines = false;
  style.AntiAliasedFill = false;
  if (window) {
    if (!ImGui_ImplGlfw_InitForVulkan(window, true)) {
      return anima::make_error("imgui: GLFW backend failed to initialise");
    }
    hud->glfw_ = true;
  } else {
    io.DisplaySize = ImVec2(float(renderer.width()), float(renderer.height()));
  }
  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = ctx.instance();
  info.PhysicalDevice = ctx.physical();
  info.Device = ctx.device();
  info.QueueFamily = ctx.queue_family();
  info.Queue = ctx.queue();
  info.DescriptorPool = hud->pool_;
  info.Subpass = 0;
  info.MinImageCount = 2;
  // The backend rotates its vertex buffers per call; at least one per frame in flight.
  info.ImageCount = std::max<uint32_t>(renderer.image_count(), Renderer::kFramesInFlight) + 1;
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = check_vk;
  if (!ImGui_ImplVulkan_Init(&info, renderer.main_pass())) {
    return anima::make_error("imgui: Vulkan backend failed to initialise");
  }
  auto r = ctx.run_once([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
  if (!r) return r.error();
  ImGui_ImplVulkan_DestroyFontUploadObjects();
  return hud;
}

Hud::~Hud() {
  if (!renderer_) return;
  renderer_->wait_idle();
  if (ImGui::GetCurrentContext()) {
    ImGui_ImplVulkan_Shutdown();
    if (glfw_) ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  if (pool_) vkDestroyDescriptorPool(renderer_->context().device(), pool_, nullptr);
}

bool Hud::wants_mouse() const { return ImGui::GetIO().WantCaptureMouse; }
bool Hud::wants_keyboard() const { return ImGui::GetIO().WantCaptureKeyboard; }

void Hud::build(World& world, const FrameStats& stats, const std::string& device_name) {
  ImGuiIO& io = ImGui::GetIO();
  ImGui_ImplVulkan_NewFrame();
  if (glfw_) {
    ImGui_ImplGlfw_NewFrame();
  } else {
    io.DisplaySize = ImVec2(float(renderer_->width()), float(renderer_->height()));
    io.DeltaTime = 1.0f / 60.0f;
  }
  ImGui::NewFrame();
  active_ = true;
  panel_count_ = 0;
  latent_info_.drawn = false;
  if (!world.hud_visible()) {
    ImGui::Render();
    return;
  }

  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.0f);
  ImGui::Begin("Anima", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                   ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoFocusOnAppearing);
  panel_background(false);
  if (capture_text_) ImGui::LogToBuffer();
  const float fps = stats.frame_ms > 0.0f ? 1000.0f / stats.frame_ms : 0.0f;
  ImGui::Text("%.0f fps  %.2f ms/frame", fps, stats.frame_ms);
  ImGui::Text("runtime update %.3f ms   (Character::update + skinning)", stats.runtime_ms);
  ImGui::Text("cpu frame %.2f ms   gpu wait %.2f ms", stats.cpu_ms, stats.gpu_wait_ms);
  ImGui::TextDisabled("%s  %ux%u", device_name.c_str(), renderer_->width(), renderer_->height());
  ImGui::TextDisabled("draws %u (+%u shadow), shadowed ground %u", stats.drawn_main,
                      stats.drawn_shadow, stats.shadow_receivers);
  ImGui::Separator();
  GameMode& mode = world.mode();
  ImGui::Text("mode  %s", mode.name());
  mode.hud_status(world);
  hud_bottom_ = ImGui::GetWindowPos().y + ImGui::GetWindowSize().y;
  if (capture_text_) {
    status_text_.clear();
    for (const char* c = GImGui->LogBuffer.c_str(); *c; ++c) {
      if (*c == '\n') {
        status_text_ += " | ";
      } else if (*c != '\r') {
        status_text_ += *c;
      }
    }
    ImGui::LogFinish();
  }
  ImGui::End();

  mode.hud_panels(world, *this);
  latent_panel(world);

  ImGui::SetNextWindowPos(ImVec2(10, io.DisplaySize.y - 10), ImGuiCond_Always, ImVec2(0, 1));
  ImGui::SetNextWindowBgAlpha(0.0f);
  ImGui::Begin("keys", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                   ImGuiWindowFlags_NoInputs);
  panel_background(false);
  ImGui::Text("%s  Tab %s  F1 HUD  Esc quit", mode.keys(), world.next_mode_name());
  ImGui::End();
  ImGui::Render();
}

void Hud::latent_panel(World& world) {
  const LatentSubject subject = world.mode().latent_subject(world);
  if (subject.asset < 0) return;
  CharacterAsset& a = world.content().characters[size_t(subject.asset)];
  if (a.latents.empty()) return;
  // The clip on show (the hero's current clip and time, or the viewer's).
  const std::string_view clip = subject.clip;  // the model's clip name: no copy per frame
  const float time = subject.time;
  // A latent controller's model, else the model trained on the clip, else the one shown last.
  glm::vec2 cur;
  bool found = false;
  const bool controller =
      subject.latent_model >= 0 && subject.latent_model < int(a.latents.size());
  if (controller) a.latent_shown = subject.latent_model;
  for (size_t i = 0; i < a.latents.size() && !clip.empty() && !controller; ++i) {
    if (a.latents[i]->locate(clip, time, cur)) {
      a.latent_shown = int(i);
      found = true;
      break;
    }
  }
  a.latent_shown = std::clamp(a.latent_shown, 0, int(a.latents.size()) - 1);
  LatentView& lv = *a.latents[size_t(a.latent_shown)];
  lv.refine(lv.cells_per_frame());
  ImGuiIO& io = ImGui::GetIO();
  if (subject.place == LatentSubject::kBelowStatus) {
    ImGui::SetNextWindowPos(ImVec2(10, hud_bottom_ + 10), ImGuiCond_Always);
  } else {
    // Above the key line, which may be wider than the space left of the panel.
    ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - 10, io.DisplaySize.y - 46), ImGuiCond_Always,
                            ImVec2(1, 1));
  }
  ImGui::SetNextWindowBgAlpha(0.0f);
  if (!ImGui::Begin("Latent view", nullptr,
                    ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoMove)) {
    ImGui::End();  // collapsed: only the title bar
    return;
  }
  panel_background(true);
  if (!subject.caption.empty()) {
    ImGui::Text("%.*s", int(subject.caption.size()), subject.caption.data());
  }
  ImGui::TextDisabled("%s", lv.description().c_str());
  if (a.latents.size() > 1) {
    ImGui::TextDisabled(controller ? "model %d of %zu (the running controller's)"
                                   : "model %d of %zu (the one trained on the clip on show)",
                        a.latent_shown + 1, a.latents.size());
  }
  const glm::vec2 lo = lv.lo(), hi = lv.hi();
  const float size = 220.0f;
  const ImVec2 o = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  auto to_screen = [&](const glm::vec2& p) {
    const glm::vec2 t = (p - lo) / (hi - lo);
    return ImVec2(o.x + t.x * size, o.y + (1.0f - t.y) * size);
  };
  // Variance background and points: one opaque image (update_plot), drawn in the window's
  // draw order by a callback, then ImGui's own state is restored for the marker and the rest.
  // In framebuffer pixels (the window's on a high-DPI screen may be fewer).
  const float scale = io.DisplayFramebufferScale.x > 0.0f ? io.DisplayFramebufferScale.x : 1.0f;
  update_plot(lv, int(std::lround(size * scale)));
  plot_x_ = int(std::lround(o.x * scale)), plot_y_ = int(std::lround(o.y * scale));
  dl->AddCallback(&Hud::plot_callback, this);
  dl->AddCallback(ImDrawCallback_ResetRenderState, nullptr);
  // Each frame slot has its own image buffer: copied into only when it holds an older plot.
  uint32_t& held = slot_plot_version_[renderer_->frame_slot()];
  std::span<uint32_t> dst = renderer_->image_pixels();
  if (held != plot_version_ && dst.size() >= plot_.size()) {
    std::copy(plot_.begin(), plot_.end(), dst.begin());
    held = plot_version_;
  }
  // The marker: the training frame of the clip on show.
  if (found) dl->AddCircle(to_screen(cur), 6.0f, IM_COL32(255, 255, 255, 255), 12, 2.0f);
  // A controller's state: its trail, the candidates of its last step (the chosen one ringed),
  // and the state as a yellow disc.
  latent_info_.state = controller;
  latent_info_.candidates = 0;
  if (controller) {
    dl->PushClipRect(o, ImVec2(o.x + size, o.y + size), true);
    for (size_t i = 1; i < subject.trail.size(); ++i) {
      dl->AddLine(to_screen(subject.trail[i - 1]), to_screen(subject.trail[i]),
                  IM_COL32(255, 140, 0, 255), 1.5f);
    }
    for (size_t i = 0; i < subject.candidates.size(); ++i) {
      const ImVec2 p = to_screen(subject.candidates[i]);
      dl->AddRectFilled(ImVec2(p.x - 2.0f, p.y - 2.0f), ImVec2(p.x + 2.0f, p.y + 2.0f),
                        IM_COL32(0, 255, 255, 255));
      if (int(i) == subject.chosen) dl->AddCircle(p, 4.5f, IM_COL32(0, 255, 255, 255), 10, 1.5f);
    }
    latent_info_.candidates = int(subject.candidates.size());
    const ImVec2 p = to_screen(subject.state);
    dl->AddCircleFilled(p, 5.0f, IM_COL32(255, 255, 0, 255), 12);
    latent_info_.state_x = p.x, latent_info_.state_y = p.y;
    dl->PopClipRect();
  }
  latent_info_.drawn = true;
  latent_info_.description = lv.description();
  latent_info_.models = int(a.latents.size());
  latent_info_.x0 = o.x, latent_info_.y0 = o.y;
  latent_info_.x1 = o.x + size, latent_info_.y1 = o.y + size;
  latent_info_.marker = found;
  if (found) latent_info_.marker_x = to_screen(cur).x, latent_info_.marker_y = to_screen(cur).y;
  latent_info_.cells_done = lv.cells_done();
  latent_info_.cells_total = LatentView::kGrid * LatentView::kGrid;
  ImGui::Dummy(ImVec2(size, size));
  if (controller) {
    ImGui::TextDisabled("yellow: controller state, orange: its trail, cyan: %zu candidates",
                        subject.candidates.size());
  } else if (!found) {
    ImGui::TextDisabled("'%.*s' is in no latent model's training set", int(clip.size()),
                        clip.data());
  }
  // Legend in two columns (colours repeat after eight clips).
  ImGui::Columns(2, nullptr, false);
  for (size_t c = 0; c < lv.clip_names().size() && c < 24; ++c) {
    ImGui::PushID(int(c));
    ImGui::ColorButton("##c", ImGui::ColorConvertU32ToFloat4(clip_colour(int(c))),
                       ImGuiColorEditFlags_NoTooltip, ImVec2(9, 9));
    ImGui::PopID();
    ImGui::SameLine();
    ImGui::TextUnformatted(lv.clip_names()[c].c_str());
    ImGui::NextColumn();
  }
  ImGui::Columns(1);
  ImGui::End();
}

void Hud::update_plot(const LatentView& lv, int size) {
  if (plot_of_ == &lv && plot_size_ == size && plot_cells_ == lv.cells_done()) return;
  plot_of_ = &lv, plot_size_ = size, plot_cells_ = lv.cells_done();
  ++plot_version_;
  plot_.assign(size_t(size) * size_t(size), IM_COL32(60, 60, 70, 255));
  // Variance: dark where the model reconstructs poses confidently, light where not; bilinear
  // between the cell centres, cells not computed yet in a flat grey.
  const auto& var = lv.variance();
  float vmin = 1e30f, vmax = -1e30f;
  for (float v : var) {
    if (std::isfinite(v)) vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  }
  const int n = LatentView::kGrid;
  auto grey = [&](int gx, int gy) {
    const float v = var[size_t(std::clamp(gy, 0, n - 1) * n + std::clamp(gx, 0, n - 1))];
    return std::isfinite(v) && vmax > vmin ? 25.0f + 150.0f * std::sqrt((v - vmin) / (vmax - vmin))
                                           : -1.0f;
  };
  for (int py = 0; py < size; ++py) {
    // Grid row 0 is the bottom of the plot.
    const float gy = (float(size - 1 - py) + 0.5f) / float(size) * float(n) - 0.5f;
    const int y0 = int(std::floor(gy));
    const float fy = gy - float(y0);
    for (int px = 0; px < size; ++px) {
      const float gx = (float(px) + 0.5f) / float(size) * float(n) - 0.5f;
      const int x0 = int(std::floor(gx));
      const float fx = gx - float(x0);
      const float a = grey(x0, y0), b = grey(x0 + 1, y0), c = grey(x0, y0 + 1),
                  d = grey(x0 + 1, y0 + 1);
      if (a < 0.0f || b < 0.0f || c < 0.0f || d < 0.0f) continue;
      const float g = (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
      const int gi = int(g + 0.5f);
      plot_[size_t(py * size + px)] = IM_COL32(gi, gi, std::min(gi + 20, 255), 255);
    }
  }
  // The training frames as anti-aliased dots in their clip's colour.
  const glm::vec2 lo = lv.lo(), hi = lv.hi();
  const auto& pts = lv.points();
  const auto& clips = lv.point_clips();
  constexpr float kRadius = 2.3f;
  for (size_t i = 0; i < pts.size(); ++i) {
    const glm::vec2 t = (pts[i] - lo) / (hi - lo);
    const float cx = t.x * float(size), cy = (1.0f - t.y) * float(size);
    const ImU32 col = clip_colour(clips[i]);
    for (int py = int(cy - kRadius - 1); py <= int(cy + kRadius + 1); ++py) {
      for (int px = int(cx - kRadius - 1); px <= int(cx + kRadius + 1); ++px) {
        if (px < 0 || py < 0 || px >= size || py >= size) continue;
        const float dist = std::hypot(float(px) + 0.5f - cx, float(py) + 0.5f - cy);
        const float cover = std::clamp(kRadius + 0.5f - dist, 0.0f, 1.0f);
        if (cover <= 0.0f) continue;
        uint32_t& dst = plot_[size_t(py * size + px)];
        uint32_t out = IM_COL32(0, 0, 0, 255);
        for (int ch = 0; ch < 3; ++ch) {
          const float a = float((dst >> (8 * ch)) & 255u), b = float((col >> (8 * ch)) & 255u);
          out |= uint32_t(a + (b - a) * cover + 0.5f) << (8 * ch);
        }
        dst = out;
      }
    }
  }
}

void Hud::panel_background(bool title_bar) {
  if (panel_count_ == panels_.size()) return;
  const ImGuiIO& io = ImGui::GetIO();
  const float scale = io.DisplayFramebufferScale.x > 0.0f ? io.DisplayFramebufferScale.x : 1.0f;
  const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
  const float top = title_bar ? ImGui::GetFrameHeight() : 0.0f;
  Panel& p = panels_[panel_count_++];
  p.hud = this;
  p.x = int(std::lround(pos.x * scale)), p.y = int(std::lround((pos.y + top) * scale));
  p.w = int(std::lround(size.x * scale)), p.h = int(std::lround((size.y - top) * scale));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddCallback(&Hud::panel_callback, &p);
  dl->AddCallback(ImDrawCallback_ResetRenderState, nullptr);
}

void Hud::panel_callback(const ImDrawList*, const ImDrawCmd* cmd) {
  const Panel& p = *static_cast<const Panel*>(cmd->UserCallbackData);
  p.hud->renderer_->draw_rect(p.hud->recording_, p.x, p.y, p.w, p.h,
                              glm::vec4(0.15f, 0.16f, 0.18f, 1.0f));
}

void Hud::plot_callback(const ImDrawList*, const ImDrawCmd* cmd) {
  Hud* hud = static_cast<Hud*>(cmd->UserCallbackData);
  hud->renderer_->draw_image(hud->recording_, hud->plot_x_, hud->plot_y_, hud->plot_size_,
                             hud->plot_size_);
}

void Hud::draw(VkCommandBuffer cmd) {
  if (!active_) return;
  recording_ = cmd;
  if (ImDrawData* d = ImGui::GetDrawData()) ImGui_ImplVulkan_RenderDrawData(d, cmd);
  recording_ = VK_NULL_HANDLE;
  active_ = false;
}

}  // namespace game
