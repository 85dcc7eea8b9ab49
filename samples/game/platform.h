// Platform: the GLFW window and the player's devices (keyboard, mouse, gamepads) for windowed
// runs. Nothing else in the sample includes GLFW, and the runtime never does.
//
// Gamepads go through glfwGetGamepadState, so any pad with an SDL mapping works: mappings are
// loaded at start-up from $SDL_GAMECONTROLLERCONFIG (mapping text), --gamepad-db FILE, or the
// first gamecontrollerdb.txt found next to the executable, in the working folder or in
// /usr/share/sdl2. The keyboard always works, with or without a pad.
#pragma once

#include <vulkan/vulkan.h>

#include <memory>
#include <string>
#include <vector>

#include "anima/core/result.h"
#include "input.h"

struct GLFWwindow;

namespace game {

class Window {
 public:
  // Fails with a one-line message when no display is available.
  static anima::Result<std::unique_ptr<Window>> create(int width, int height,
                                                       const std::string& title,
                                                       const std::string& gamepad_db);
  ~Window();

  GLFWwindow* handle() const { return window_; }
  std::vector<const char*> vulkan_extensions() const;
  VkResult create_surface(VkInstance instance, VkSurfaceKHR* surface) const;
  // Polls events and fills the held state and this frame's edges (after state.begin_frame()).
  // Mouse and keyboard are skipped while the HUD uses them.
  void poll(InputState& state, bool hud_wants_mouse, bool hud_wants_keyboard);
  bool should_close() const;
  void framebuffer_size(uint32_t& w, uint32_t& h) const;
  const std::string& gamepad_mappings_source() const { return mappings_; }

 private:
  Window() = default;
  GLFWwindow* window_ = nullptr;
  double last_x_ = 0.0, last_y_ = 0.0;
  bool dragging_ = false;
  bool had_pad_ = false;
  std::string mappings_;
};

}  // namespace game
