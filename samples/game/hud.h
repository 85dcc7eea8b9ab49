// Hud: the Dear ImGui overlay (frame rate and frame time, runtime update cost apart from
// rendering and the mode's name in the status window, then the mode's own lines and panels,
// GameMode::hud_status and hud_panels; the latent view panel when a latent model is loaded for
// the mode's LatentSubject; the mode's key line). Drawn through the Vulkan backend in the main render pass; in windowed
// mode the GLFW backend feeds it mouse and keyboard, headless it renders with a fixed display
// size so screenshots show it too.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mode.h"
#include "world.h"
#include "renderer.h"

struct GLFWwindow;
struct ImDrawList;
struct ImDrawCmd;

namespace game {

struct FrameStats {
  float frame_ms = 0.0f;     // wall time between frames (smoothed)
  float runtime_ms = 0.0f;   // Anima runtime: Character updates + skinning matrices
  float cpu_ms = 0.0f;       // game logic + frame building + command recording
  float gpu_wait_ms = 0.0f;  // waiting for the frame slot (GPU or lavapipe busy)
  uint32_t drawn_main = 0, drawn_shadow = 0;  // draws after culling
  uint32_t shadow_receivers = 0;              // ground rectangles with the shadow lookup
};

// Where the latent panel was drawn in the last built frame (pixels, top-left origin), for the
// --report summary and the render tests.
struct LatentPanelInfo {
  bool drawn = false;
  std::string description;               // of the model shown
  int models = 0;                        // latent models of the character
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // the embedding plot
  bool marker = false;                   // the ring on the frame on show
  float marker_x = 0, marker_y = 0;
  bool state = false;                    // a latent controller's state marker
  float state_x = 0, state_y = 0;
  int candidates = 0;                    // its last step's candidates drawn
  int cells_done = 0, cells_total = 0;  // variance image cells computed so far
};

// What a mode's HUD code gets besides Dear ImGui.
class HudContext {
 public:
  // Call right after ImGui::Begin: the window's background as one opaque rectangle drawn by the
  // renderer (ImGui's own is blended and textured per pixel, which a CPU rasterizer pays for
  // over the HUD's whole area). The windows themselves have a transparent background.
  virtual void panel_background(bool title_bar) = 0;

 protected:
  ~HudContext() = default;
};

class Hud final : public Overlay, public HudContext {
 public:
  // `window` is null when headless.
  static anima::Result<std::unique_ptr<Hud>> create(Renderer& renderer, GLFWwindow* window);
  ~Hud() override;

  // Builds this frame's UI (call between Renderer::begin_frame and end_frame).
  void build(World& world, const FrameStats& stats, const std::string& device_name);
  void draw(VkCommandBuffer cmd) override;
  bool wants_mouse() const;
  bool wants_keyboard() const;
  const LatentPanelInfo& latent_info() const { return latent_info_; }
  // Keep the text of the status window of the next built frame (lines joined by " | ") for the
  // --report summary and the render tests; off by default (it allocates).
  void capture_status_text(bool on) { capture_text_ = on; }
  const std::string& status_text() const { return status_text_; }

 private:
  Hud() = default;
  void latent_panel(World& world);
  // Redraws the latent plot's image (variance background and the training frames' points) when
  // the model shown or its computed variance cells changed since the last call.
  void update_plot(const LatentView& lv, int size);
  static void plot_callback(const ImDrawList* list, const ImDrawCmd* cmd);
  void panel_background(bool title_bar) override;
  static void panel_callback(const ImDrawList* list, const ImDrawCmd* cmd);
  struct Panel {
    Hud* hud = nullptr;
    int x = 0, y = 0, w = 0, h = 0;
  };
  std::array<Panel, 8> panels_{};
  size_t panel_count_ = 0;
  Renderer* renderer_ = nullptr;
  VkCommandBuffer recording_ = VK_NULL_HANDLE;  // the command buffer draw() records into
  // The latent plot, rasterised on the CPU (a few hundred points and cells would otherwise be a
  // triangle pair each, every frame) and drawn as one opaque rectangle by Renderer::draw_image.
  std::vector<uint32_t> plot_;
  int plot_size_ = 0, plot_cells_ = -1;
  uint32_t plot_version_ = 0;  // bumped by every redraw of plot_
  std::array<uint32_t, Renderer::kFramesInFlight> slot_plot_version_{};  // held by each slot
  const LatentView* plot_of_ = nullptr;
  int plot_x_ = 0, plot_y_ = 0;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  bool glfw_ = false;
  bool active_ = false;  // a frame was built and must be rendered
  LatentPanelInfo latent_info_;
  bool capture_text_ = false;
  std::string status_text_;
  float hud_bottom_ = 0.0f;  // lower edge of the status window
};

}  // namespace game
