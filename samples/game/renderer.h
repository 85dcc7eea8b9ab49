// Renderer: the sample's Vulkan 1.2 forward renderer (sky, ground grid, lit and shadowed meshes,
// GPU-skinned characters, debug lines, and an overlay hook the HUD draws through).
//
// Per frame: begin_frame() waits for the frame slot's fence (two frames in flight), then the
// caller writes skinning matrices straight into joints() (the slot's persistently mapped storage
// buffer) and fills a FrameData; end_frame() records a shadow pass (1024^2 depth, fitted around
// view.focus) and the main pass into the slot's command buffer, submits and presents. Meshes are
// uploaded once with add_mesh(). Nothing here allocates per frame: FrameData vectors are the
// caller's and keep their capacity; line and joint buffers are sized at creation and excess input
// is dropped (reported by dropped_lines()). Targets: an offscreen RGBA8 image (headless, with
// read_pixels() for screenshots), a B8G8R8A8 one read back every frame for a window shown through
// X11 shared memory (RendererConfig::copy_out), or a window swapchain recreated on resize.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <span>
#include <vector>

#include "anima/core/result.h"
#include "shadow_receivers.h"
#include "vk_context.h"

namespace game {

struct Vertex {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f, 1.0f, 0.0f};
  uint32_t color = 0xffffffffu;  // RGBA8, linear
  glm::u16vec4 joints{0};
  glm::vec4 weights{1.0f, 0.0f, 0.0f, 0.0f};
};

struct MeshData {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
};

enum DrawFlags : uint32_t { kDrawSkinned = 1, kDrawGround = 2, kDrawUnlit = 4 };

// Half the side of the square ground plane (metres). A kDrawGround item is drawn by the renderer
// as this square around the origin, with the shadow lookup only where a caster's shadow can fall
// (Renderer::draw_ground); its mesh is not read.
inline constexpr float kGroundHalfSize = 200.0f;

struct DrawItem {
  uint32_t mesh = 0;
  glm::mat4 model{1.0f};
  glm::vec4 tint{1.0f};  // rgb albedo multiplier, a: weight of the vertex colours
  uint32_t joint_base = 0;
  uint32_t flags = 0;
  float emissive = 0.0f;
  bool casts_shadow = true;
  glm::vec4 bounds{
      0.0f};  // world bounding sphere (centre, radius) for culling; radius 0: always drawn
  uint32_t shadow_mesh = UINT32_MAX;  // a coarser mesh for the shadow pass (UINT32_MAX: `mesh`)
};

struct LineVertex {
  glm::vec3 position;
  glm::vec4 color;  // display space, alpha blended
};

struct Lighting {
  glm::vec3 sun_direction = glm::normalize(glm::vec3(0.45f, 0.8f, 0.35f));  // towards the sun
  glm::vec3 sun_color{2.7f, 2.5f, 2.2f};
  glm::vec3 sky_zenith{0.2f, 0.38f, 0.75f};
  glm::vec3 sky_horizon{0.62f, 0.72f, 0.85f};
  glm::vec3 ground_bounce{0.2f, 0.18f, 0.15f};
  float fog_density = 0.005f;
  float exposure = 0.75f;
  float shadow_radius = 12.0f;  // metres around the focus covered by the shadow map
};

struct SceneView {
  glm::mat4 view{1.0f};
  glm::mat4 proj{1.0f};  // Vulkan clip space (y down, depth 0..1)
  glm::vec3 eye{0.0f};
  glm::vec3 focus{0.0f};  // the shadow map is centred here
  float time = 0.0f;
};

// The ray through pixel `px` of a `screen`-sized view (pixels, y down): its origin on the near
// plane and its unit direction, in the world. False for a degenerate view or an empty screen.
inline bool view_ray(const SceneView& v, glm::vec2 px, glm::vec2 screen, glm::vec3& origin,
                     glm::vec3& dir) {
  if (!(screen.x > 0.0f && screen.y > 0.0f)) return false;
  const glm::mat4 inv = glm::inverse(v.proj * v.view);
  const glm::vec2 ndc(2.0f * px.x / screen.x - 1.0f, 2.0f * px.y / screen.y - 1.0f);
  const glm::vec4 a = inv * glm::vec4(ndc, 0.0f, 1.0f), b = inv * glm::vec4(ndc, 1.0f, 1.0f);
  if (!(std::abs(a.w) >= 1e-9f && std::abs(b.w) >= 1e-9f)) return false;
  origin = glm::vec3(a) / a.w;
  const glm::vec3 d = glm::vec3(b) / b.w - origin;
  const float len = glm::length(d);
  if (!(len > 1e-9f)) return false;
  dir = d / len;
  return true;
}

struct FrameData {
  SceneView view;
  Lighting lighting;
  std::vector<DrawItem> draws;
  std::vector<LineVertex> lines;  // pairs (line list), drawn over the scene without depth test
  void clear() {
    draws.clear();
    lines.clear();
  }
};

// Drawn inside the main pass after the scene (the ImGui HUD).
class Overlay {
 public:
  virtual ~Overlay() = default;
  virtual void draw(VkCommandBuffer cmd) = 0;
};

struct RendererConfig {
  uint32_t width = 1280, height = 720;  // offscreen size, or the window's initial size
  bool vsync = true;                    // swapchain: FIFO, else MAILBOX/IMMEDIATE when offered
  uint32_t max_joints = 1 << 14;        // skinning matrices per frame
  uint32_t max_lines = 1 << 15;         // line vertices per frame
  uint32_t shadow_size = 1024;
  uint32_t max_image_pixels = 512 * 512;  // RGBA8 pixels of draw_image() per frame
  // Without a window surface: render into a B8G8R8A8 offscreen image that follows the window's
  // size and is read back every frame (previous_frame_pixels()), for ShmPresenter.
  bool copy_out = false;
};

class Renderer {
 public:
  static constexpr uint32_t kFramesInFlight = 2;

  static anima::Result<std::unique_ptr<Renderer>> create(VulkanContext& ctx,
                                                         const RendererConfig& config);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  anima::Result<uint32_t> add_mesh(const MeshData& mesh);

  // Waits for the slot, acquires the next target image. Returns false when the frame must be
  // skipped (window minimised, swapchain being recreated).
  anima::Result<bool> begin_frame(uint32_t window_width, uint32_t window_height);
  // This slot's skinning matrices, in world space (skinned draws ignore DrawItem::model in the
  // shaders); [0] is always identity.
  std::span<glm::mat4> joints();
  // Records and submits; with `capture`, the offscreen image is copied for read_pixels().
  anima::Result<void> end_frame(const FrameData& frame, Overlay* overlay, bool capture = false);
  // Waits for the GPU and returns the captured frame as tightly packed RGBA8 rows (top first).
  anima::Result<std::vector<uint8_t>> read_pixels();
  // With RendererConfig::copy_out: the frame submitted one end_frame() before the latest (the
  // latest one still renders meanwhile), waited for, as B8G8R8A8 rows (top first) of
  // width x height; empty when there is none yet. Valid until the next begin_frame().
  struct Pixels {
    std::span<const uint8_t> bgra;
    uint32_t width = 0, height = 0;
  };
  anima::Result<Pixels> previous_frame_pixels();
  void wait_idle();

  // This slot's image buffer (RGBA8, R in the low byte, rows top first): what draw_image()
  // shows this frame. Fill it between begin_frame() and end_frame(); it keeps its contents, so
  // a caller may track what each slot (frame_slot()) already holds.
  std::span<uint32_t> image_pixels();
  uint32_t frame_slot() const { return slot_; }
  // Draws the first width x height pixels of image_pixels() opaquely, one per screen pixel, with
  // the top-left corner at pixel (x, y), clipped to the target. For overlays recording inside
  // the main pass (the HUD draws its latent plot this way).
  void draw_image(VkCommandBuffer cmd, int x, int y, int width, int height);
  // An opaque rectangle of one colour (display space), like draw_image (the HUD's panels).
  void draw_rect(VkCommandBuffer cmd, int x, int y, int width, int height, const glm::vec4& colour);

  VkRenderPass main_pass() const { return main_pass_; }
  uint32_t width() const { return extent_.width; }
  uint32_t height() const { return extent_.height; }
  uint32_t image_count() const;
  uint32_t dropped_lines() const { return dropped_lines_; }
  // Draws submitted in the last frame's main and shadow passes, after culling.
  uint32_t drawn_main() const { return drawn_main_; }
  uint32_t drawn_shadow() const { return drawn_shadow_; }
  // Ground rectangles drawn with the shadow lookup last frame (see draw_ground).
  uint32_t shadow_receivers() const { return receivers_; }
  bool headless() const { return ctx_.surface() == VK_NULL_HANDLE; }
  bool shadow_filtered() const { return linear_shadow_; }
  VulkanContext& context() { return ctx_; }

 private:
  explicit Renderer(VulkanContext& ctx) : ctx_(ctx) {}
  anima::Result<void> init(const RendererConfig& config);
  anima::Result<void> create_passes();
  anima::Result<void> create_pipelines();
  anima::Result<void> create_target(uint32_t w, uint32_t h);
  anima::Result<void> create_framebuffers();
  void destroy_target();
  void write_uniforms(const FrameData& frame, uint32_t slot);
  void record(VkCommandBuffer cmd, const FrameData& frame, Overlay* overlay, bool capture);
  void draw_screen_rect(VkCommandBuffer cmd, VkPipeline pipe, int x, int y, int width, int height,
                        const glm::vec4& colour);
  void draw_ground(VkCommandBuffer cmd, const DrawItem& d, const FrameData& frame,
                   const glm::vec3& to_sun);

  struct GpuMesh {
    Buffer vertices, indices;
    uint32_t index_count = 0;
    glm::vec3 lo{0.0f}, hi{0.0f};  // bounding box of the vertex positions (bind pose)
  };
  struct Slot {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    VkSemaphore acquired = VK_NULL_HANDLE;
    Buffer uniforms, joints, lines, image;
    VkDescriptorSet set = VK_NULL_HANDLE;
  };

  VulkanContext& ctx_;
  RendererConfig config_;
  VkFormat color_format_ = VK_FORMAT_R8G8B8A8_UNORM;
  VkFormat depth_format_ = VK_FORMAT_D32_SFLOAT;
  VkFormat shadow_format_ = VK_FORMAT_D16_UNORM;
  VkRenderPass main_pass_ = VK_NULL_HANDLE, shadow_pass_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline scene_pipe_ = VK_NULL_HANDLE, ground_pipe_ = VK_NULL_HANDLE,
             ground_lit_pipe_ = VK_NULL_HANDLE, shadow_pipe_ = VK_NULL_HANDLE,
             image_pipe_ = VK_NULL_HANDLE, rect_pipe_ = VK_NULL_HANDLE;
  VkPipeline sky_pipe_ = VK_NULL_HANDLE, line_pipe_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkSampler shadow_sampler_ = VK_NULL_HANDLE;
  Image shadow_map_;
  VkFramebuffer shadow_fb_ = VK_NULL_HANDLE;
  std::vector<GpuMesh> meshes_;
  Slot slots_[kFramesInFlight];
  uint32_t slot_ = 0;
  uint64_t frame_ = 0;

  // Target: offscreen image or swapchain images, one depth buffer, one framebuffer each.
  VkExtent2D extent_{};
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  std::vector<VkImage> images_;
  std::vector<VkImageView> views_;
  std::vector<VkFramebuffer> framebuffers_;
  std::vector<VkSemaphore> rendered_;  // per swapchain image: rendering done, present may start
  Image offscreen_, depth_;
  // Per frame slot, so that a frame can be read while the next one renders into its own.
  Buffer readback_[kFramesInFlight];
  bool slot_captured_[kFramesInFlight] = {};
  uint32_t captured_slot_ = 0;  // the slot of the last capture (read_pixels)
  uint32_t image_index_ = 0;
  bool captured_ = false;
  bool need_resize_ = false;
  uint32_t dropped_lines_ = 0;
  uint32_t drawn_main_ = 0, drawn_shadow_ = 0, receivers_ = 0;
  glm::mat4 light_view_proj_{1.0f};
  RectCover cover_;
  // This frame's draws that the shadow pass drew (indices into FrameData::draws).
  std::array<uint32_t, RectCover::kMaxInput> casters_{};
  uint32_t caster_count_ = 0;
  bool casters_overflow_ = false;
  bool linear_shadow_ = false;
};

// Vulkan-style projections (right-handed view space looking down -Z, clip y down, depth 0..1).
glm::mat4 perspective_vk(float fov_y, float aspect, float near_plane, float far_plane);
glm::mat4 ortho_vk(float left, float right, float bottom, float top, float near_plane,
                   float far_plane);

}  // namespace game
