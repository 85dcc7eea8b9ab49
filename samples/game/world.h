// World: the sample's shared state and frame loop core, independent of windows and Vulkan.
//
// It owns what every mode (mode.h) shares: the content, the characters (agents: [0] is the hero,
// then the crowd), the props, the orbit camera, lighting, game time and the HUD switch, and the
// registered modes, one of them active. Each frame the app calls update(dt, input) (Esc, F1, Tab;
// the active mode's update; the props' hit springs; the camera) and then build_frame(), which
// writes skinning matrices into the renderer's joint buffer and lists the draws and debug lines
// (the props, the mode's characters and lines, the ground last). Runs are deterministic for a
// given seed, dt sequence and input. After warm-up nothing allocates per frame.
//
// The runtime's per-character API (anima::Character) is called here (construction, the one
// update of every agent in step_agents, drawing, status) and in the free-roam mode's steering;
// other code reads an AgentStatus.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/character/character.h"
#include "content.h"
#include "input.h"
#include "locomotion.h"
#include "mode.h"
#include "renderer.h"

namespace embed {
class WorkerPool;  // samples/embed/worker_pool.h
}

namespace game {

struct GameOptions {
  std::string character = "humanoid";  // hero model name
  int crowd = 0;                       // wandering AI characters
  uint32_t seed = 1;
  bool hero_ai = false;  // the hero wanders too (benchmarks without a script)
  std::string mode;      // registered mode name; empty: the first (mode_names())
  std::string scenario;  // --scenario: the climbing gym's first course
  // Locomotion of the hero and of the crowd (locomotion.h); an unavailable one falls back to the
  // latent controller, then clip selection.
  Locomotion hero_locomotion = Locomotion::kLatent;
  Locomotion crowd_locomotion = Locomotion::kLatent;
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
  // The character's method (owned by it): latent controllers, motion matching or clip selection.
  SwitchedLocomotion* locomotion = nullptr;
  int asset = 0;
  glm::vec3 tint{1.0f};
  bool hero = false;
  anima::Steering steering;  // what step_agents() hands to Character::update
  // The free-roam mode's wander AI.
  glm::vec2 goal{0.0f};
  float wait = 0.0f;
  bool running = false;
  uint32_t rng = 1;
  // The free-roam mode's strike in flight: which prop it aims at and whether it has landed.
  int strike_prop = -1;
  bool strike_landed = false;
};

// What the HUD, the report and the modes read of a character, so that few places call the
// runtime's Character API.
struct AgentStatus {
  glm::vec2 position{0.0f};  // root on the ground (x, z)
  float yaw = 0.0f, speed = 0.0f;
  const char* method = "";  // locomotion method
  const char* state = "";   // "idle", "walk", "punch", ...
  int clip = -1;            // model clip index, -1: none
  std::string_view clip_name;
  float clip_time = 0.0f;
  int previous_clip = -1;  // the clip fading out, -1: no fade
  std::string_view previous_clip_name;
  float blend = 1.0f;
};

// Deterministic helpers shared by the world and the modes.
constexpr float kPi = 3.14159265358979f;
constexpr float kAgentRadius = 0.3f;
constexpr float kArenaRadius = 16.0f;
inline uint32_t next_random(uint32_t& s) {
  // xorshift32: deterministic and independent of the standard library's distributions.
  s ^= s << 13;
  s ^= s >> 17;
  s ^= s << 5;
  return s;
}
inline float random01(uint32_t& s) { return float(next_random(s) >> 8) * (1.0f / 16777216.0f); }
inline glm::vec2 ground(const glm::vec3& p) { return {p.x, p.z}; }

class World;

// One frame's draws and lines, handed to the active mode's build_frame.
class FrameBuilder {
 public:
  FrameData& frame;
  const SceneView& view() const { return frame.view; }
  // A skinned character from its model-space joint matrices; `mesh` false: matrices only.
  // Counts a drop instead when the joint buffer is full.
  void character(const CharacterAsset& a, std::span<const glm::mat4> model, const glm::mat4& world,
                 const glm::vec3& tint, bool mesh = true);
  // An agent as its Character posed it last, with its skeleton overlay when asked.
  void agent(const Agent& a, bool skeleton);
  void skeleton_lines(const anima::Skeleton& skeleton, std::span<const glm::mat4> model,
                      const glm::mat4& world);
  void line(const glm::vec3& a, const glm::vec3& b, const glm::vec4& colour) {
    frame.lines.push_back({a, colour});
    frame.lines.push_back({b, colour});
  }

 private:
  friend class World;
  FrameBuilder(World& world, FrameData& f, std::span<glm::mat4> joints)
      : frame(f), world_(world), joints_(joints) {}
  World& world_;
  std::span<glm::mat4> joints_;
  uint32_t next_joint_ = 1;  // [0] stays identity
  int dropped_ = 0;
};

class World {
 public:
  // Makes and init()s every registered mode, then enters the one options.mode names.
  World(Content& content, const GameOptions& options);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Meshes the props use; set by the app after uploading (see make_scene_geometry). Lays out
  // the props.
  struct SceneMeshes {
    uint32_t ground = 0, cylinder = 0, pole = 0, target = 0, crate = 0;
  };
  void set_scene_meshes(const SceneMeshes& m);

  void update(float dt, const InputState& input);
  // Fills `frame` (cleared first) and the skinning matrices in `joints` ([0] stays identity).
  void build_frame(FrameData& frame, std::span<glm::mat4> joints, float aspect);

  // Modes, in registry order.
  GameMode& mode() { return *modes_[mode_]; }
  const GameMode& mode() const { return *modes_[mode_]; }
  size_t mode_index() const { return mode_; }
  void set_mode(size_t index);
  const char* next_mode_name() const { return modes_[(mode_ + 1) % modes_.size()]->name(); }

  const GameOptions& options() const { return options_; }
  bool quit_requested() const { return quit_; }
  bool hud_visible() const { return hud_; }
  float time() const { return time_; }
  float runtime_ms() const { return runtime_ms_; }  // Character updates + skinning, last frame
  int dropped_characters() const { return dropped_; }

  Content& content() { return content_; }
  const Content& content() const { return content_; }
  Agent& hero() { return agents_[0]; }
  const Agent& hero() const { return agents_[0]; }
  std::span<Agent> agents() { return agents_; }
  std::span<const Agent> agents() const { return agents_; }
  // The runtime update of every agent with its steering (timed into runtime_ms): the hero, then
  // the crowd in parallel over a worker pool (one thread per core, at most 8, for 32 or more
  // characters; the results do not depend on the split: each character's update reads only its
  // own state and the shared, immutable content).
  void step_agents(float dt);
  // The locomotion method of the hero (group 0) or the crowd (group 1): every agent of the group
  // switches at its next update. An unavailable method is refused (false).
  bool set_locomotion(int group, Locomotion l);
  Locomotion locomotion(int group) const { return locomotion_[group & 1]; }
  bool locomotion_available(Locomotion l) const;
  void set_inertialize(bool on);
  bool inertialize() const { return inertialize_; }
  // Time of the last step_agents over the crowd only (ms), for the HUD and benchmarks.
  float crowd_ms() const { return crowd_ms_; }
  float crowd_cpu_ms() const { return crowd_cpu_ms_; }  // the same, CPU time of all its threads
  int crowd_threads() const;  // threads the crowd update runs on
  AgentStatus status(const Agent& a) const;
  std::span<Prop> props() { return props_; }
  std::span<const Prop> props() const { return props_; }
  // A random point in the arena clear of props (the wander AI's goals).
  glm::vec2 random_goal(uint32_t& rng) const;

  OrbitCamera& camera() { return camera_; }
  Lighting& lighting() { return lighting_; }
  // The projected screen position (pixels) of a world point for the last built frame.
  glm::vec2 project(const glm::vec3& world, float width, float height) const;
  const SceneView& last_view() const { return view_; }

 private:
  friend class FrameBuilder;
  void update_props(float dt);
  void update_camera(const InputState& in, float dt);

  Content& content_;
  GameOptions options_;
  std::vector<std::unique_ptr<GameMode>> modes_;
  size_t mode_ = 0;
  bool quit_ = false;
  bool hud_ = true;
  float time_ = 0.0f;
  float runtime_ms_ = 0.0f;
  float crowd_ms_ = 0.0f, crowd_cpu_ms_ = 0.0f;
  Locomotion locomotion_[2] = {Locomotion::kClips, Locomotion::kClips};
  bool inertialize_ = true;
  bool update_error_reported_ = false;
  int dropped_ = 0;
  std::vector<Agent> agents_;
  std::vector<anima::FrameStatus> update_status_;  // per agent, of the last step_agents
  std::unique_ptr<embed::WorkerPool> pool_;        // the crowd update's threads (null: serial)
  std::vector<Prop> props_;
  uint32_t ground_mesh_ = 0;
  OrbitCamera camera_;
  Lighting lighting_;
  SceneView view_;
  std::vector<glm::mat4> skin_scratch_;  // one character's skinning matrices before the world
};

// Builds the prop and ground geometry once (uploaded by the app, ids handed to the World).
struct SceneGeometry {
  MeshData ground, cylinder, pole, target, crate;
};
SceneGeometry make_scene_geometry();

}  // namespace game
