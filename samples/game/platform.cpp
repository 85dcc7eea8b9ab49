#include "platform.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

namespace game {
namespace {

std::string g_glfw_error;
float g_scroll = 0.0f;

void on_glfw_error(int, const char* message) { g_glfw_error = message ? message : "unknown"; }
void on_scroll(GLFWwindow*, double, double y) { g_scroll += static_cast<float>(y); }

std::string exe_dir() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

std::string load_mappings(const std::string& explicit_db) {
  if (const char* env = std::getenv("SDL_GAMECONTROLLERCONFIG"); env && *env) {
    if (glfwUpdateGamepadMappings(env) == GLFW_TRUE) return "$SDL_GAMECONTROLLERCONFIG";
  }
  std::vector<std::string> candidates;
  if (!explicit_db.empty()) candidates.push_back(explicit_db);
  candidates.push_back(exe_dir() + "/gamecontrollerdb.txt");
  candidates.push_back("gamecontrollerdb.txt");
  candidates.push_back("/usr/share/sdl2/gamecontrollerdb.txt");
  for (const std::string& path : candidates) {
    std::ifstream f(path);
    if (!f) continue;
    std::stringstream ss;
    ss << f.rdbuf();
    if (glfwUpdateGamepadMappings(ss.str().c_str()) == GLFW_TRUE) return path;
  }
  return "GLFW built-in";
}

glm::vec2 stick(float x, float y) {
  // Radial dead zone, rescaled so that the output starts at 0 at its edge. GLFW's +Y is down.
  glm::vec2 v(x, -y);
  const float len = glm::length(v);
  constexpr float kDead = 0.2f;
  if (len < kDead) return glm::vec2(0.0f);
  return v / len * std::min(1.0f, (len - kDead) / (1.0f - kDead));
}

}  // namespace

anima::Result<std::unique_ptr<Window>> Window::create(int width, int height,
                                                      const std::string& title,
                                                      const std::string& gamepad_db) {
  glfwSetErrorCallback(on_glfw_error);
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) {
    return anima::make_error(
        "no display available (DISPLAY and WAYLAND_DISPLAY are unset); run with --headless");
  }
  if (glfwInit() != GLFW_TRUE) {
    return anima::make_error("no display available (" + g_glfw_error + "); run with --headless");
  }
  std::unique_ptr<Window> w(new Window());
  if (glfwVulkanSupported() != GLFW_TRUE) {
    glfwTerminate();
    return anima::make_error("GLFW finds no Vulkan loader for windows; run with --headless");
  }
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  w->window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!w->window_) {
    glfwTerminate();
    return anima::make_error("cannot open a window (" + g_glfw_error + "); run with --headless");
  }
  glfwSetScrollCallback(w->window_, on_scroll);  // before ImGui, which chains to it
  w->mappings_ = load_mappings(gamepad_db);
  return w;
}

Window::~Window() {
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
}

std::vector<const char*> Window::vulkan_extensions() const {
  uint32_t n = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&n);
  return std::vector<const char*>(names, names + n);
}

VkResult Window::create_surface(VkInstance instance, VkSurfaceKHR* surface) const {
  return glfwCreateWindowSurface(instance, window_, nullptr, surface);
}

bool Window::should_close() const { return glfwWindowShouldClose(window_) == GLFW_TRUE; }

void Window::framebuffer_size(uint32_t& w, uint32_t& h) const {
  int iw = 0, ih = 0;
  glfwGetFramebufferSize(window_, &iw, &ih);
  w = static_cast<uint32_t>(std::max(iw, 0));
  h = static_cast<uint32_t>(std::max(ih, 0));
}

void Window::poll(InputState& s, bool hud_mouse, bool hud_keyboard) {
  g_scroll = 0.0f;
  glfwPollEvents();
  if (!hud_keyboard) {
    static const struct {
      Key key;
      int a, b;
    } kMap[] = {{Key::kW, GLFW_KEY_W, -1},
                {Key::kA, GLFW_KEY_A, -1},
                {Key::kS, GLFW_KEY_S, -1},
                {Key::kD, GLFW_KEY_D, -1},
                {Key::kUp, GLFW_KEY_UP, -1},
                {Key::kDown, GLFW_KEY_DOWN, -1},
                {Key::kLeft, GLFW_KEY_LEFT, -1},
                {Key::kRight, GLFW_KEY_RIGHT, -1},
                {Key::kShift, GLFW_KEY_LEFT_SHIFT, GLFW_KEY_RIGHT_SHIFT},
                {Key::kJ, GLFW_KEY_J, -1},
                {Key::kK, GLFW_KEY_K, -1},
                {Key::kSpace, GLFW_KEY_SPACE, -1},
                {Key::kTab, GLFW_KEY_TAB, -1},
                {Key::kF1, GLFW_KEY_F1, -1},
                {Key::kEscape, GLFW_KEY_ESCAPE, -1},
                {Key::kQ, GLFW_KEY_Q, -1},
                {Key::kE, GLFW_KEY_E, -1},
                {Key::kZ, GLFW_KEY_Z, -1},
                {Key::kX, GLFW_KEY_X, -1},
                {Key::kPageUp, GLFW_KEY_PAGE_UP, -1},
                {Key::kPageDown, GLFW_KEY_PAGE_DOWN, -1},
                {Key::kM, GLFW_KEY_M, -1},
                {Key::kN, GLFW_KEY_N, -1},
                {Key::kI, GLFW_KEY_I, -1}};
    for (const auto& m : kMap) {
      const bool down = glfwGetKey(window_, m.a) == GLFW_PRESS ||
                        (m.b >= 0 && glfwGetKey(window_, m.b) == GLFW_PRESS);
      s.press(m.key, down);
    }
  } else {
    for (size_t k = 0; k < size_t(Key::kCount); ++k) s.press(Key(k), false);
  }
  double x = 0.0, y = 0.0;
  glfwGetCursorPos(window_, &x, &y);
  const bool held = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                    glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  if (held && !hud_mouse) {
    if (dragging_) s.drag += glm::vec2(float(x - last_x_), float(y - last_y_));
    dragging_ = true;
  } else {
    dragging_ = false;
  }
  last_x_ = x;
  last_y_ = y;
  int ww = 0, wh = 0;
  glfwGetWindowSize(window_, &ww, &wh);
  s.cursor = {float(x), float(y)};
  s.screen = {float(ww), float(wh)};
  s.pen = !hud_mouse && glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  if (!hud_mouse) s.scroll += g_scroll;

  s.gamepad = false;
  for (int jid = GLFW_JOYSTICK_1; jid <= GLFW_JOYSTICK_LAST; ++jid) {
    GLFWgamepadstate pad;
    if (!glfwJoystickIsGamepad(jid) || !glfwGetGamepadState(jid, &pad)) continue;
    s.gamepad = true;
    s.left_stick = stick(pad.axes[GLFW_GAMEPAD_AXIS_LEFT_X], pad.axes[GLFW_GAMEPAD_AXIS_LEFT_Y]);
    s.right_stick = stick(pad.axes[GLFW_GAMEPAD_AXIS_RIGHT_X], pad.axes[GLFW_GAMEPAD_AXIS_RIGHT_Y]);
    // Triggers rest at -1.
    s.left_trigger = 0.5f * (pad.axes[GLFW_GAMEPAD_AXIS_LEFT_TRIGGER] + 1.0f);
    s.right_trigger = 0.5f * (pad.axes[GLFW_GAMEPAD_AXIS_RIGHT_TRIGGER] + 1.0f);
    static const struct {
      Button b;
      int g;
    } kButtons[] = {{Button::kA, GLFW_GAMEPAD_BUTTON_A},
                    {Button::kB, GLFW_GAMEPAD_BUTTON_B},
                    {Button::kX, GLFW_GAMEPAD_BUTTON_X},
                    {Button::kY, GLFW_GAMEPAD_BUTTON_Y},
                    {Button::kLB, GLFW_GAMEPAD_BUTTON_LEFT_BUMPER},
                    {Button::kRB, GLFW_GAMEPAD_BUTTON_RIGHT_BUMPER},
                    {Button::kBack, GLFW_GAMEPAD_BUTTON_BACK},
                    {Button::kStart, GLFW_GAMEPAD_BUTTON_START},
                    {Button::kUp, GLFW_GAMEPAD_BUTTON_DPAD_UP},
                    {Button::kDown, GLFW_GAMEPAD_BUTTON_DPAD_DOWN},
                    {Button::kLeft, GLFW_GAMEPAD_BUTTON_DPAD_LEFT},
                    {Button::kRight, GLFW_GAMEPAD_BUTTON_DPAD_RIGHT}};
    for (const auto& b : kButtons) s.press(b.b, pad.buttons[b.g] == GLFW_PRESS);
    break;  // the first pad steers
  }
  if (!s.gamepad && had_pad_) {
    // Unplugged: release everything it held (scripted axes are left alone otherwise).
    s.left_stick = s.right_stick = glm::vec2(0.0f);
    s.left_trigger = s.right_trigger = 0.0f;
    for (size_t b = 0; b < size_t(Button::kCount); ++b) s.press(Button(b), false);
  }
  had_pad_ = s.gamepad;
}

}  // namespace game
