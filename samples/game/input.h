// Input: one InputState per frame, filled from the keyboard, mouse and gamepad (windowed, via
// GLFW in platform.cpp) or from a timed input script (headless runs and tests), and the steering
// the player's input asks of the hero.
//
// Input script: a text file, one event per line, '#' starts a comment:
//   TIME key NAME down|up|tap        NAME: w a s d up down left right shift j k space tab f1
//                                          escape q e z x pageup pagedown m n i
//   TIME button NAME down|up|tap     NAME: a b x y lb rb back start up down left right
//   TIME stick left|right X Y        axes in [-1, 1], +Y pushes forward (away from the player)
//   TIME trigger left|right VALUE    in [0, 1]
//   TIME mouse drag DX DY            orbit the camera by a drag of DX, DY pixels
//   TIME mouse scroll STEPS          zoom (positive: closer)
//   TIME quit
// TIME is seconds of game time (>= 0, non-decreasing order not required). An event applies on the
// first frame whose time reaches it; `tap` presses for exactly one frame. Parse errors name the
// file and line. Scripts hold at most 100000 events.
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "anima/core/result.h"

namespace game {

enum class Key : uint8_t {
  kW,
  kA,
  kS,
  kD,
  kUp,
  kDown,
  kLeft,
  kRight,
  kShift,
  kJ,
  kK,
  kSpace,
  kTab,
  kF1,
  kEscape,
  kQ,
  kE,
  kZ,
  kX,
  kPageUp,
  kPageDown,
  kM,
  kN,
  kI,
  kCount
};
enum class Button : uint8_t {
  kA,
  kB,
  kX,
  kY,
  kLB,
  kRB,
  kBack,
  kStart,
  kUp,
  kDown,
  kLeft,
  kRight,
  kCount
};

struct InputState {
  std::array<bool, size_t(Key::kCount)> key{};
  std::array<bool, size_t(Key::kCount)> key_pressed{};  // went down this frame
  std::array<bool, size_t(Button::kCount)> button{};
  std::array<bool, size_t(Button::kCount)> button_pressed{};
  glm::vec2 left_stick{0.0f}, right_stick{0.0f};  // +Y forward, dead zone applied
  float left_trigger = 0.0f, right_trigger = 0.0f;
  glm::vec2 drag{0.0f};  // camera orbit drag this frame, pixels
  float scroll = 0.0f;   // zoom steps this frame
  bool quit = false;
  bool gamepad = false;  // a gamepad is connected
  // The mouse cursor in window pixels (origin top left), the window size, and whether the left
  // button is held outside the HUD (the doodle mode draws with it).
  glm::vec2 cursor{0.0f}, screen{0.0f};
  bool pen = false;

  bool down(Key k) const { return key[size_t(k)]; }
  bool pressed(Key k) const { return key_pressed[size_t(k)]; }
  bool down(Button b) const { return button[size_t(b)]; }
  bool pressed(Button b) const { return button_pressed[size_t(b)]; }
  // Clears per-frame edges and deltas, keeps held keys and axes.
  void begin_frame();
  void press(Key k, bool is_down);
  void press(Button b, bool is_down);
};

class InputScript {
 public:
  static anima::Result<InputScript> load(const std::string& path);
  static anima::Result<InputScript> parse(const std::string& text, const std::string& name);
  // Applies every event with time <= `time` not applied yet (and releases last frame's taps).
  void apply(float time, InputState& state);
  bool finished() const { return next_ >= events_.size(); }
  float end_time() const { return events_.empty() ? 0.0f : events_.back().time; }

 private:
  enum class Kind : uint8_t { kKey, kButton, kStick, kTrigger, kDrag, kScroll, kQuit };
  struct Event {
    float time = 0.0f;
    Kind kind = Kind::kQuit;
    uint8_t index = 0;  // key, button, stick or trigger
    int action = 0;     // 0 up, 1 down, 2 tap
    glm::vec2 value{0.0f};
    int line = 0;
  };
  std::vector<Event> events_;
  size_t next_ = 0;
  std::vector<Key> tapped_keys_;
  std::vector<Button> tapped_buttons_;
};

const char* key_name(Key k);

}  // namespace game
