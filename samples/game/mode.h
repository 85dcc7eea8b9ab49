// GameMode: one way of playing the sample game, one file each under modes/ (free_roam.cpp: the
// hero among props and a wandering crowd; viewer.cpp: the pack viewer), listed once in
// modes/registry.cpp. See docs/game.md, "Modes".
//
// The World (world.h) owns what every mode shares: the content, the characters (agents, [0] the
// hero), the props, the camera, lighting, time and the HUD switch; it handles Esc, F1 and Tab.
// Each frame it calls, on the active mode only:
//   update(world, input, dt)   steering, Character updates, the mode's own state
//   camera(world)              where the orbit camera looks, after the update
//   build_frame(world, frame)  the mode's draws and debug lines (the world adds props and ground)
// and the HUD calls keys(), hud_status(), hud_panels() and latent_subject().
//
// Every registered mode is made and init()ed once at start-up, so switching modes allocates
// nothing, and nothing a mode does per frame may allocate after warm-up (buffers are sized in
// init). Modes must be deterministic for a given seed, dt sequence and input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

namespace game {

class World;
class FrameBuilder;
class HudContext;
struct InputState;

// Where the camera looks this frame.
struct CameraGoal {
  glm::vec3 focus{0.0f, 1.0f, 0.0f};  // followed critically damped (half-life about 0.1 s)
  float subject_height = 1.8f;        // of the character in focus: sets the zoom range
  bool frame = false;  // cut to the subject now, at a distance of 2.6 heights (a new character)
};

// What the latent panel shows: the clip on show of one character, and where the panel goes.
struct LatentSubject {
  int asset = -1;         // Content::characters index; -1: no latent panel
  std::string_view clip;  // the model's clip name (no copy per frame); empty: none
  float time = 0.0f;      // seconds into it
  enum Place : uint8_t { kBottomRight, kBelowStatus } place = kBottomRight;
  // A latent controller's state instead of the clip on show: model `latent_model` of the
  // character (its latents[] index; -1: none), the state's first two latent coordinates, the
  // candidates of its last step (the mode's storage) and the chosen one, and a trail of recent
  // states, oldest first.
  int latent_model = -1;
  glm::vec2 state{0.0f};
  std::span<const glm::vec2> candidates;
  int chosen = -1;
  std::span<const glm::vec2> trail;
  // A line shown over the plot (the mode's storage), e.g. the controller and its task; empty: none.
  std::string_view caption;
};

class GameMode {
 public:
  virtual ~GameMode() = default;
  // A static string: `--mode NAME`, the HUD, the report's `mode=`, the Tab hint of other modes.
  virtual const char* name() const = 0;
  // The HUD's key line, before "  Tab <next mode>  F1 HUD  Esc quit".
  virtual const char* keys() const = 0;

  // Once, after the world and its props exist: size buffers here.
  virtual void init(World&) {}
  // The mode becomes active: `previous` is the mode left, null for the mode the game starts in.
  virtual void enter(World&, const GameMode* previous) { (void)previous; }
  virtual void leave(World&) {}

  virtual void update(World&, const InputState&, float dt) = 0;
  virtual CameraGoal camera(World&) = 0;
  // Characters and lines into the frame (after the props, before the ground).
  virtual void build_frame(World&, FrameBuilder&) = 0;

  // HUD (Dear ImGui; HudContext gives opaque panel backgrounds): lines in the status window
  // below "mode NAME", and the mode's own windows.
  virtual void hud_status(World&) {}
  virtual void hud_panels(World&, HudContext&) {}
  virtual LatentSubject latent_subject(const World&) const { return {}; }
};

// The registry (modes/registry.cpp): every mode in Tab order, the first the default.
size_t mode_count();
std::unique_ptr<GameMode> make_mode(size_t index);
// The index of the mode called `name`, -1 when there is none.
int find_mode(std::string_view name);
// "play, viewer": for --help and errors.
const std::string& mode_names();

}  // namespace game
