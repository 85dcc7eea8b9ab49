#include "input.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace game {
namespace {

constexpr const char* kKeyNames[] = {"w",      "a",     "s", "d", "up",    "down",   "left",
                                     "right",  "shift", "j", "k", "space", "tab",    "f1",
                                     "escape", "q",     "e", "z", "x",     "pageup", "pagedown",
                                     "m",      "n",     "i"};
constexpr const char* kButtonNames[] = {"a",    "b",     "x",  "y",    "lb",   "rb",
                                        "back", "start", "up", "down", "left", "right"};
static_assert(std::size(kKeyNames) == size_t(Key::kCount));
static_assert(std::size(kButtonNames) == size_t(Button::kCount));
constexpr size_t kMaxEvents = 100000;

template <size_t N>
int find_name(const char* const (&names)[N], const std::string& s) {
  for (size_t i = 0; i < N; ++i) {
    if (s == names[i]) return static_cast<int>(i);
  }
  return -1;
}

bool parse_float(std::istringstream& in, float lo, float hi, float& out) {
  std::string tok;
  if (!(in >> tok)) return false;
  char* end = nullptr;
  out = std::strtof(tok.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out) && out >= lo && out <= hi;
}

}  // namespace

const char* key_name(Key k) { return kKeyNames[size_t(k)]; }

void InputState::begin_frame() {
  key_pressed.fill(false);
  button_pressed.fill(false);
  drag = glm::vec2(0.0f);
  scroll = 0.0f;
}

void InputState::press(Key k, bool is_down) {
  if (is_down && !key[size_t(k)]) key_pressed[size_t(k)] = true;
  key[size_t(k)] = is_down;
}

void InputState::press(Button b, bool is_down) {
  if (is_down && !button[size_t(b)]) button_pressed[size_t(b)] = true;
  button[size_t(b)] = is_down;
}

anima::Result<InputScript> InputScript::load(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return anima::make_error(path + ": cannot open input script");
  std::ostringstream ss;
  ss << f.rdbuf();
  if (ss.str().size() > (size_t(16) << 20)) {
    return anima::make_error(path + ": input script is larger than 16 MiB");
  }
  return parse(ss.str(), path);
}

anima::Result<InputScript> InputScript::parse(const std::string& text, const std::string& name) {
  InputScript script;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream in(line);
    std::string first;
    if (!(in >> first)) continue;
    const std::string where = name + ":" + std::to_string(number) + ": ";
    Event e;
    e.line = number;
    {
      std::istringstream t(first);
      if (!parse_float(t, 0.0f, 1e6f, e.time)) {
        return anima::make_error(where + "expected a time in seconds, got '" + first + "'");
      }
    }
    std::string verb;
    in >> verb;
    if (verb == "key" || verb == "button") {
      std::string what, action;
      in >> what >> action;
      std::transform(what.begin(), what.end(), what.begin(), ::tolower);
      const int idx = verb == "key" ? find_name(kKeyNames, what) : find_name(kButtonNames, what);
      if (idx < 0) return anima::make_error(where + "unknown " + verb + " '" + what + "'");
      e.kind = verb == "key" ? Kind::kKey : Kind::kButton;
      e.index = static_cast<uint8_t>(idx);
      e.action = action == "up" ? 0 : action == "down" ? 1 : action == "tap" ? 2 : -1;
      if (e.action < 0)
        return anima::make_error(where + "expected down, up or tap after '" + what + "'");
    } else if (verb == "stick") {
      std::string which;
      in >> which;
      if (which != "left" && which != "right")
        return anima::make_error(where + "expected stick left or right");
      e.kind = Kind::kStick;
      e.index = which == "right";
      if (!parse_float(in, -1.0f, 1.0f, e.value.x) || !parse_float(in, -1.0f, 1.0f, e.value.y)) {
        return anima::make_error(where + "expected two stick axes in [-1, 1]");
      }
    } else if (verb == "trigger") {
      std::string which;
      in >> which;
      if (which != "left" && which != "right")
        return anima::make_error(where + "expected trigger left or right");
      e.kind = Kind::kTrigger;
      e.index = which == "right";
      if (!parse_float(in, 0.0f, 1.0f, e.value.x))
        return anima::make_error(where + "expected a trigger value in [0, 1]");
    } else if (verb == "mouse") {
      std::string what;
      in >> what;
      if (what == "drag") {
        e.kind = Kind::kDrag;
        if (!parse_float(in, -1e5f, 1e5f, e.value.x) || !parse_float(in, -1e5f, 1e5f, e.value.y)) {
          return anima::make_error(where + "expected mouse drag DX DY in pixels");
        }
      } else if (what == "scroll") {
        e.kind = Kind::kScroll;
        if (!parse_float(in, -1000.0f, 1000.0f, e.value.x))
          return anima::make_error(where + "expected mouse scroll STEPS");
      } else {
        return anima::make_error(where + "expected mouse drag or mouse scroll");
      }
    } else if (verb == "quit") {
      e.kind = Kind::kQuit;
    } else {
      return anima::make_error(where + "unknown event '" + verb +
                               "' (expected key, button, stick, trigger, mouse or quit)");
    }
    std::string extra;
    if (in >> extra)
      return anima::make_error(where + "unexpected '" + extra + "' at the end of the line");
    if (script.events_.size() >= kMaxEvents)
      return anima::make_error(where + "more than 100000 events");
    script.events_.push_back(e);
  }
  std::stable_sort(script.events_.begin(), script.events_.end(),
                   [](const Event& a, const Event& b) { return a.time < b.time; });
  return script;
}

void InputScript::apply(float time, InputState& s) {
  for (Key k : tapped_keys_) s.press(k, false);
  for (Button b : tapped_buttons_) s.press(b, false);
  tapped_keys_.clear();
  tapped_buttons_.clear();
  while (next_ < events_.size() && events_[next_].time <= time) {
    const Event& e = events_[next_++];
    switch (e.kind) {
      case Kind::kKey:
        s.press(Key(e.index), e.action != 0);
        if (e.action == 2) tapped_keys_.push_back(Key(e.index));
        break;
      case Kind::kButton:
        s.press(Button(e.index), e.action != 0);
        if (e.action == 2) tapped_buttons_.push_back(Button(e.index));
        s.gamepad = true;
        break;
      case Kind::kStick:
        (e.index ? s.right_stick : s.left_stick) = e.value;
        s.gamepad = true;
        break;
      case Kind::kTrigger:
        (e.index ? s.right_trigger : s.left_trigger) = e.value.x;
        s.gamepad = true;
        break;
      case Kind::kDrag:
        s.drag += e.value;
        break;
      case Kind::kScroll:
        s.scroll += e.value.x;
        break;
      case Kind::kQuit:
        s.quit = true;
        break;
    }
  }
}

}  // namespace game
