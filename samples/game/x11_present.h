// ShmPresenter: shows rendered frames in the GLFW window through X11's MIT-SHM extension, for
// CPU Vulkan drivers. Mesa 22.3's lavapipe presents swapchain images by draining its queue and
// writing each image through the X socket (about 20 ms per 1280x720 frame under Xvfb, with the
// cores idle meanwhile); rendering offscreen and handing the pixels to the X server in shared
// memory costs under a millisecond. Only X11 windows; elsewhere create() fails and the game
// presents through the swapchain.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "anima/core/result.h"

struct GLFWwindow;

namespace game {

class ShmPresenter {
 public:
  // Fails with a one-line reason when the window is not on an X11 display with MIT-SHM, or the
  // display's pixels are not 32-bit BGRX (the offscreen target's B8G8R8A8 layout).
  static anima::Result<std::unique_ptr<ShmPresenter>> create(GLFWwindow* window);
  ~ShmPresenter();
  ShmPresenter(const ShmPresenter&) = delete;
  ShmPresenter& operator=(const ShmPresenter&) = delete;

  // Shows tightly packed B8G8R8A8 rows (top first), width x height, and waits until the server
  // has read them, so the caller may overwrite its buffer at once.
  anima::Result<void> present(std::span<const uint8_t> bgra, uint32_t width, uint32_t height);

 private:
  struct State;
  explicit ShmPresenter(std::unique_ptr<State> s);
  anima::Result<void> resize(uint32_t width, uint32_t height);
  std::unique_ptr<State> s_;
};

}  // namespace game
