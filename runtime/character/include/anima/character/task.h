// Task: what a character is asked to do this frame, as a set of typed parts a method reads.
//
// A player, an AI or a script fills the parts it has: a heading and speed, a strike, a path to
// follow, a sketch, a goal to reach. Each motion method reads the parts it understands
// (`task.get<HeadingTask>()` is null when the part is absent) and ignores the rest, so a new
// method brings its own part type, declared in its own module's header, without widening any
// existing type. A part type is any struct; it is identified by its C++ type.
//
// A Task is a view: it borrows the parts (pointers, no copies) and must not outlive them. At most
// kMaxParts parts, one per type (setting a type again replaces it). Building one allocates nothing.
//
// Units: metres, seconds and radians, world frame (+Y up); a heading is a world yaw in the
// quat_from_yaw() convention (0 faces +Z, positive turns +Z towards +X).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <type_traits>

namespace anima {

// Walk or run: the desired world heading (rad) and ground speed (m/s, >= 0; below the method's
// idle threshold the character stands).
struct HeadingTask {
  float heading = 0.0f;
  float speed = 0.0f;
};

enum class Action : uint8_t { kNone, kPunch, kKick, kJump };
const char* action_name(Action action);

// An action request. Honoured when the character is free to start it (not already striking or
// jumping), ignored otherwise, so it may be sent for one frame (a key press) or held. `target` is
// where a punch or kick should land (world metres), used when has_target.
struct StrikeTask {
  Action action = Action::kNone;
  glm::vec3 target{0.0f};
  bool has_target = false;
};

// A ground path to follow: points (x, z) in world metres at times t (seconds, increasing from the
// path's start); point spacing encodes speed.
struct PathPoint {
  float t = 0.0f;
  glm::vec2 position{0.0f};
};
struct PathTask {
  std::span<const PathPoint> points;
};

// A sketch: pen samples in the sketch plane (metres along the ground direction, metres up) with
// their times in seconds; `complete` once the pen is lifted.
struct SketchPoint {
  float t = 0.0f;
  glm::vec2 position{0.0f};
};
struct SketchTask {
  std::span<const SketchPoint> points;
  bool complete = false;
};

// A place to reach (world metres), e.g. for a planner.
struct GoalTask {
  glm::vec3 position{0.0f};
};

class Task {
 public:
  static constexpr size_t kMaxParts = 8;

  Task() = default;
  // A Task holds its parts by address, so they must be named objects that outlive it: passing a
  // temporary (`Task t(HeadingTask{...})`) would leave a dangling pointer and does not compile.
  template <class... Parts>
    requires(sizeof...(Parts) > 0 && (!std::is_same_v<std::remove_cvref_t<Parts>, Task> && ...))
  explicit Task(Parts&&... parts) {
    static_assert((std::is_lvalue_reference_v<Parts> && ...),
                  "anima::Task holds its parts by address: pass named objects that outlive it");
    (set(parts), ...);
  }

  // Adds or replaces the part of this type. Returns false (and changes nothing) when kMaxParts
  // other parts are already set. The part is held by address (no temporaries).
  template <class T>
  bool set(const T&&) = delete;
  template <class T>
  bool set(const T& part) {
    const void* id = type_id<T>();
    for (size_t i = 0; i < count_; ++i) {
      if (parts_[i].id == id) {
        parts_[i].data = &part;
        return true;
      }
    }
    if (count_ == kMaxParts) return false;
    parts_[count_++] = {id, &part};
    return true;
  }
  // The part of this type, or nullptr.
  template <class T>
  const T* get() const {
    const void* id = type_id<T>();
    for (size_t i = 0; i < count_; ++i) {
      if (parts_[i].id == id) return static_cast<const T*>(parts_[i].data);
    }
    return nullptr;
  }
  size_t size() const { return count_; }
  void clear() { count_ = 0; }

 private:
  // One address per part type, the same in every translation unit (an inline function's static).
  template <class T>
  static const void* type_id() {
    static const char id = 0;
    return &id;
  }
  struct Entry {
    const void* id = nullptr;
    const void* data = nullptr;
  };
  std::array<Entry, kMaxParts> parts_{};
  size_t count_ = 0;
};

}  // namespace anima
