// Game: the sample's world and frame logic, independent of windows and Vulkan.
//
// Each frame the app calls update(dt, input) (steering from the player's input or the wander AI,
// one Character::update per character, collisions, props, camera) and then build_frame(), which
// writes skinning matrices into the renderer's joint buffer and lists the draws and debug lines.
// Modes: play (walk the hero among props and a wandering crowd) and viewer (browse every clip of
// every loaded character: play, pause, scrub, speed, skeleton overlay). Runs are deterministic
// for a given seed, dt sequence and input. After warm-up nothing allocates per frame.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "anima/character/character.h"
#include "content.h"
#include "input.h"
#include "renderer.h"

namespace game {

enum class Mode : uint8_t { kPlay, kViewer };
const char* mode_name(Mode m);

struct GameOptions {
  std::string character = "humanoid";  // hero model name
  int crowd = 0;                       // wandering AI characters
  uint32_t seed = 1;
  bool hero_ai = false;  // the hero wanders too (benchmarks without a script)
  Mode mode = Mode::kPlay;
};

struct OrbitCamera {
  float yaw = 0.0f;     // the direction the camera looks, quat_from_yaw convention
  float pitch = 0.26f;  // radians, positive looks down
  float distance = 4.8f;
  glm::vec3 target{0.0f, 1.0f, 0.0f};
  glm::vec3 forward() const;
  glm::vec3 eye() const { return target - forward() * distance; }
};

struct Prop {
  enum Kind : uint8_t { kPunchingCylinder, kPole, kTarget, kCrate } kind = kCrate;
  std::string name;
  uint32_t mesh = 0;
  glm::vec3 position{0.0f};  // base on the ground
  float yaw = 0.0f;
  glm::vec3 tint{1.0f};
  float collision_radius = 0.3f;
  glm::vec3 strike_point{0.0f};  // world point strikes aim at (targets: disc centre)
  bool strikeable = false;
  // Reaction to hits: a damped spring tilting the prop about its base.
  glm::vec2 tilt{0.0f}, tilt_velocity{0.0f};
  float flash = 0.0f;
  int hits = 0;
};

struct Agent {
  anima::Character character;
  int asset = 0;
  glm::vec3 tint{1.0f};
  bool hero = false;
  anima::Steering steering;
  // Wander AI.
  glm::vec2 goal{0.0f};
  float wait = 0.0f;
  bool running = false;
  uint32_t rng = 1;
  // The strike in flight: which prop it aims at and whether it has landed.
  int strike_prop = -1;
  bool strike_landed = false;
};

struct ViewerState {
  int asset = 0;
  int clip = 0;
  float time = 0.0f;
  bool playing = true;
  float speed = 1.0f;
  bool show_skeleton = true;
  bool show_mesh = true;
  bool in_place = false;
};

class Game {
 public:
  Game(Content& content, const GameOptions& options);

  void update(float dt, const InputState& input);
  // Fills `frame` (cleared first) and the skinning matrices in `joints` ([0] stays identity).
  void build_frame(FrameData& frame, std::span<glm::mat4> joints, float aspect);

  Mode mode() const { return mode_; }
  void set_mode(Mode m);
  bool quit_requested() const { return quit_; }
  bool hud_visible() const { return hud_; }
  float time() const { return time_; }
  float runtime_ms() const { return runtime_ms_; }  // Character updates + skinning, last frame
  int dropped_characters() const { return dropped_; }

  Content& content() { return content_; }
  const Agent& hero() const { return agents_[0]; }
  std::span<const Agent> agents() const { return agents_; }
  std::span<Prop> props() { return props_; }
  ViewerState& viewer() { return viewer_; }
  OrbitCamera& camera() { return camera_; }
  Lighting& lighting() { return lighting_; }
  bool& show_skeletons() { return show_skeletons_; }
  bool& show_steering() { return show_steering_; }
  // The projected screen position (pixels) of a world point for the last built frame.
  glm::vec2 project(const glm::vec3& world, float width, float height) const;
  const SceneView& last_view() const { return view_; }
  // The local pose the viewer showed in the last built frame.
  std::span<const anima::Transform> viewer_pose() const {
    return {viewer_local_.data(),
            size_t(content_.characters[size_t(viewer_.asset)].model->skeleton().joint_count())};
  }

 private:
  void setup_props();
  void steer_hero(const InputState& in, float dt);
  void wander(Agent& a, float dt);
  void resolve_collisions();
  void update_strikes(Agent& a);
  void update_camera(const InputState& in, float dt);
  void update_viewer(const InputState& in, float dt);
  int nearest_strikeable(const glm::vec2& from, float max_distance) const;
  glm::vec2 random_goal(uint32_t& rng) const;
  void add_skeleton_lines(FrameData& frame, const anima::Skeleton& skeleton,
                          std::span<const glm::mat4> model, const glm::mat4& world) const;

  Content& content_;
  GameOptions options_;
  Mode mode_ = Mode::kPlay;
  bool quit_ = false;
  bool hud_ = true;
  bool show_skeletons_ = false;
  bool show_steering_ = true;
  float time_ = 0.0f;
  float runtime_ms_ = 0.0f;
  float skin_ms_ = 0.0f;
  int dropped_ = 0;
  std::vector<Agent> agents_;
  std::vector<Prop> props_;
  uint32_t ground_mesh_ = 0;
  OrbitCamera camera_;
  ViewerState viewer_;
  glm::vec3 viewer_focus_{0.0f, 1.0f, 0.0f};
  int framed_asset_ = -1;
  Lighting lighting_;
  SceneView view_;
  // Viewer scratch (sized to the largest skeleton once).
  std::vector<anima::Transform> viewer_local_;
  std::vector<glm::mat4> viewer_model_;
  std::vector<glm::mat4> skin_scratch_;  // one character's skinning matrices before the world
  std::vector<glm::mat4> scratch_model_;

 public:
  // Meshes the props use; set by the app after uploading (see make_scene_meshes).
  struct SceneMeshes {
    uint32_t ground = 0, cylinder = 0, pole = 0, target = 0, crate = 0;
  };
  void set_scene_meshes(const SceneMeshes& m);
};

// Builds the prop and ground geometry once (uploaded by the app, ids handed to the Game).
struct SceneGeometry {
  MeshData ground, cylinder, pole, target, crate;
};
SceneGeometry make_scene_geometry();

}  // namespace game
