// The mode registry: every mode of the game, in Tab order; the first is the default. A new mode
// is one file in this folder defining `std::unique_ptr<GameMode> make_<id>_mode()` and one line
// in GAME_MODES below (docs/game.md, "Adding a mode").
#include <memory>
#include <string>

#include "mode.h"

#define GAME_MODES(X) \
  X(free_roam)        \
  X(viewer)           \
  X(constraints)      \
  X(doodle)           \
  X(path_follow)      \
  X(dance)            \
  X(climbing_gym)

namespace game {

#define GAME_DECLARE_MODE(id) std::unique_ptr<GameMode> make_##id##_mode();
GAME_MODES(GAME_DECLARE_MODE)
#undef GAME_DECLARE_MODE

namespace {

using ModeFactory = std::unique_ptr<GameMode> (*)();
#define GAME_LIST_MODE(id) &make_##id##_mode,
constexpr ModeFactory kModes[] = {GAME_MODES(GAME_LIST_MODE)};
#undef GAME_LIST_MODE

}  // namespace

size_t mode_count() { return std::size(kModes); }

std::unique_ptr<GameMode> make_mode(size_t index) {
  return index < std::size(kModes) ? kModes[index]() : nullptr;
}

int find_mode(std::string_view name) {
  for (size_t i = 0; i < std::size(kModes); ++i) {
    if (kModes[i]()->name() == name) return int(i);
  }
  return -1;
}

const std::string& mode_names() {
  static const std::string names = [] {
    std::string s;
    for (size_t i = 0; i < std::size(kModes); ++i) {
      if (i) s += ", ";
      s += kModes[i]()->name();
    }
    return s;
  }();
  return names;
}

}  // namespace game
