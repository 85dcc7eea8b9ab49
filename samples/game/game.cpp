#include "game.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "anima/core/pose.h"
#include "geometry.h"

namespace game {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kAgentRadius = 0.3f;
constexpr float kArenaRadius = 16.0f;

uint32_t next_random(uint32_t& s) {
  // xorshift32: deterministic and independent of the standard library's distributions.
  s ^= s << 13;
  s ^= s >> 17;
  s ^= s << 5;
  return s;
}
float random01(uint32_t& s) { return (next_random(s) >> 8) * (1.0f / 16777216.0f); }

float approach(float t) { return 1.0f - std::exp(-t); }

float clip_speed(const anima::CharacterModel& m, anima::ClipRole role, float fallback) {
  const int c = m.clip_for(role);
  return c >= 0 && m.stats(c).speed > 0.1f ? m.stats(c).speed : fallback;
}

glm::vec2 ground(const glm::vec3& p) { return {p.x, p.z}; }

const glm::vec3 kPalette[] = {{0.85f, 0.35f, 0.25f}, {0.25f, 0.55f, 0.85f}, {0.35f, 0.7f, 0.35f},
                              {0.85f, 0.7f, 0.25f},  {0.6f, 0.4f, 0.8f},    {0.3f, 0.75f, 0.75f},
                              {0.8f, 0.5f, 0.6f},    {0.55f, 0.55f, 0.6f}};

}  // namespace

const char* mode_name(Mode m) { return m == Mode::kPlay ? "play" : "viewer"; }

glm::vec3 OrbitCamera::forward() const {
  return {std::sin(yaw) * std::cos(pitch), -std::sin(pitch), std::cos(yaw) * std::cos(pitch)};
}

SceneGeometry make_scene_geometry() {
  SceneGeometry g;
  g.ground = make_ground(kGroundHalfSize);
  // The punching cylinder: a padded column on a heavy base.
  g.cylinder = make_box({0.42f, 0.06f, 0.42f}, {0.18f, 0.18f, 0.2f});
  MeshData column =
      make_cylinder(0.27f, 1.65f, 24, {0.55f, 0.1f, 0.08f}, {0.12f, 0.1f, 0.1f}, 0.55f);
  append_mesh(g.cylinder, column, {0.0f, 0.12f, 0.0f});
  // The pole: a tall striped mast.
  g.pole = make_cylinder(0.06f, 3.4f, 12, {0.92f, 0.92f, 0.9f}, {0.1f, 0.25f, 0.7f}, 0.34f);
  append_mesh(g.pole, make_box({0.2f, 0.04f, 0.2f}, {0.2f, 0.2f, 0.22f}), {0.0f, 0.04f, 0.0f});
  // A target: a disc on a thin stand (the disc is placed by the prop's height).
  g.target = make_target(0.3f, 0.05f);
  g.crate = make_box({0.4f, 0.4f, 0.4f}, {0.55f, 0.4f, 0.24f});
  return g;
}

Game::Game(Content& content, const GameOptions& options)
    : content_(content), options_(options), mode_(options.mode) {
  const int hero_asset = content_.pick(options.character);
  size_t max_joints = 1;
  for (const CharacterAsset& a : content_.characters) {
    max_joints = std::max(max_joints, size_t(a.model->skeleton().joint_count()));
  }
  viewer_local_.resize(max_joints);
  viewer_model_.resize(max_joints);
  skin_scratch_.resize(max_joints);
  scratch_model_.resize(max_joints);
  viewer_.asset = hero_asset;

  const anima::CharacterModel& model = *content_.characters[size_t(hero_asset)].model;
  agents_.reserve(size_t(options.crowd) + 1);
  Agent hero{anima::Character(model)};
  hero.asset = hero_asset;
  hero.hero = true;
  hero.tint = content_.characters[size_t(hero_asset)].has_vertex_colors
                  ? glm::vec3(1.0f)
                  : glm::vec3(0.95f, 0.55f, 0.2f);
  hero.rng = options.seed * 2654435761u + 1u;
  hero.goal = glm::vec2(0.0f, 6.0f);
  agents_.push_back(std::move(hero));
  uint32_t rng = options.seed * 747796405u + 2891336453u;
  if (rng == 0) rng = 1;
  for (int i = 0; i < options.crowd; ++i) {
    Agent a{anima::Character(model)};
    a.asset = hero_asset;
    a.rng = next_random(rng) | 1u;
    // Spawn on rings around the training area, facing random directions.
    const float ang = 2.0f * kPi * random01(a.rng);
    const float r = 5.0f + (kArenaRadius - 6.0f) * random01(a.rng);
    a.character.set_root({r * std::sin(ang), r * std::cos(ang)}, 2.0f * kPi * random01(a.rng));
    a.goal = random_goal(a.rng);
    a.wait = 2.0f * random01(a.rng);
    const glm::vec3 base = kPalette[size_t(i) % std::size(kPalette)];
    a.tint = content_.characters[size_t(hero_asset)].has_vertex_colors
                 ? glm::mix(glm::vec3(1.0f), base, 0.5f)
                 : base;
    agents_.push_back(std::move(a));
  }
  camera_.yaw = agents_[0].character.yaw();
}

void Game::set_scene_meshes(const SceneMeshes& m) {
  ground_mesh_ = m.ground;
  props_.clear();
  auto add = [&](Prop::Kind kind, const char* name, uint32_t mesh, glm::vec3 pos, float yaw,
                 float radius, float strike_height, bool strikeable) {
    Prop p;
    p.kind = kind;
    p.name = name;
    p.mesh = mesh;
    p.position = pos;
    p.yaw = yaw;
    p.collision_radius = radius;
    p.strike_point = pos + glm::vec3(0.0f, strike_height, 0.0f);
    p.strikeable = strikeable;
    props_.push_back(p);
  };
  add(Prop::kPunchingCylinder, "punching cylinder", m.cylinder, {1.8f, 0.0f, 3.4f}, 0.0f, 0.34f,
      1.25f, true);
  add(Prop::kPole, "pole", m.pole, {-2.6f, 0.0f, 5.0f}, 0.0f, 0.12f, 1.4f, true);
  // Targets at three heights, facing the origin, so punch_high / forward / low all get used.
  const struct {
    glm::vec3 pos;
    float height;
  } targets[] = {
      {{-1.0f, 0.0f, 4.6f}, 1.25f}, {{3.8f, 0.0f, 0.8f}, 1.7f}, {{-3.6f, 0.0f, 1.4f}, 0.7f}};
  for (const auto& t : targets) {
    const float yaw = std::atan2(-t.pos.x, -t.pos.z);
    add(Prop::kTarget, "target", m.target, t.pos, yaw, 0.12f, t.height, true);
    props_.back().tint = glm::vec3(1.0f);
    // The stand under each target disc.
    add(Prop::kPole, "target stand", m.pole, t.pos - glm::vec3(0.0f, 3.4f - t.height + 0.3f, 0.0f),
        0.0f, 0.0f, 0.0f, false);
  }
  for (int i = 0; i < 8; ++i) {
    const float a = 2.0f * kPi * (i + 0.5f) / 8.0f;
    const float r = 11.0f + 1.5f * float(i % 3);
    add(Prop::kCrate, "crate", m.crate, {r * std::sin(a), 0.0f, r * std::cos(a)}, a * 1.7f, 0.55f,
        0.4f, false);
  }
}

void Game::set_mode(Mode m) {
  if (m == mode_) return;
  mode_ = m;
  framed_asset_ = -1;
  if (m == Mode::kViewer) {
    const Agent& h = agents_[0];
    viewer_.asset = h.asset;
    const int clip = h.character.locomotion().status().clip;
    viewer_.clip = clip >= 0 ? clip : 0;
    viewer_.time = 0.0f;
  }
}

glm::vec2 Game::random_goal(uint32_t& rng) const {
  for (int tries = 0; tries < 16; ++tries) {
    const float a = 2.0f * kPi * random01(rng);
    const float r = kArenaRadius * std::sqrt(random01(rng));
    const glm::vec2 g(r * std::sin(a), r * std::cos(a));
    bool clear = true;
    for (const Prop& p : props_) {
      if (glm::length(g - ground(p.position)) < p.collision_radius + 1.2f) clear = false;
    }
    if (clear) return g;
  }
  return {0.0f, -8.0f};
}

int Game::nearest_strikeable(const glm::vec2& from, float max_distance) const {
  int best = -1;
  float best_d = max_distance;
  for (size_t i = 0; i < props_.size(); ++i) {
    if (!props_[i].strikeable) continue;
    const float d = glm::length(ground(props_[i].strike_point) - from) - props_[i].collision_radius;
    if (d < best_d) best_d = d, best = static_cast<int>(i);
  }
  return best;
}

void Game::steer_hero(const InputState& in, float dt) {
  (void)dt;
  Agent& h = agents_[0];
  const anima::CharacterModel& m = h.character.model();
  anima::Steering s;
  s.heading = h.character.yaw();
  glm::vec2 move(0.0f);  // x: right, y: forward
  if (in.down(Key::kW) || in.down(Key::kUp)) move.y += 1.0f;
  if (in.down(Key::kS) || in.down(Key::kDown)) move.y -= 1.0f;
  if (in.down(Key::kD) || in.down(Key::kRight)) move.x += 1.0f;
  if (in.down(Key::kA) || in.down(Key::kLeft)) move.x -= 1.0f;
  if (glm::length(in.left_stick) > glm::length(move)) move = in.left_stick;
  const float magnitude = std::min(1.0f, glm::length(move));
  const bool run = in.down(Key::kShift) || in.right_trigger > 0.5f || in.down(Button::kRB);
  if (magnitude > 0.15f) {
    const float cy = camera_.yaw;
    const glm::vec2 forward(std::sin(cy), std::cos(cy));
    const glm::vec2 right(-std::cos(cy), std::sin(cy));
    const glm::vec2 world = forward * move.y + right * move.x;
    s.heading = std::atan2(world.x, world.y);
    const float walk = clip_speed(m, anima::ClipRole::kWalk, 1.4f);
    const float run_speed = clip_speed(m, anima::ClipRole::kRun, 3.5f);
    s.speed = run ? run_speed : walk * std::max(magnitude, 0.6f);
  }
  if (in.pressed(Key::kJ) || in.pressed(Button::kX)) s.action = anima::Action::kPunch;
  if (in.pressed(Key::kK) || in.pressed(Button::kY) || in.pressed(Button::kB)) {
    s.action = anima::Action::kKick;
  }
  if (in.pressed(Key::kSpace) || in.pressed(Button::kA)) s.action = anima::Action::kJump;
  if (s.action == anima::Action::kPunch || s.action == anima::Action::kKick) {
    const int p = nearest_strikeable(h.character.position(), 3.0f);
    if (p >= 0) {
      s.has_target = true;
      s.target = props_[size_t(p)].strike_point;
      h.strike_prop = p;
      h.strike_landed = false;
    } else {
      h.strike_prop = -1;
    }
  }
  h.steering = s;
}

void Game::wander(Agent& a, float dt) {
  const anima::CharacterModel& m = a.character.model();
  anima::Steering s;
  s.heading = a.character.yaw();
  const glm::vec2 pos = a.character.position();
  if (a.wait > 0.0f) {
    a.wait -= dt;
  } else {
    glm::vec2 to = a.goal - pos;
    if (glm::length(to) < 0.8f) {
      a.wait = 0.5f + 3.0f * random01(a.rng);
      a.goal = random_goal(a.rng);
      a.running = random01(a.rng) < 0.3f;
    } else {
      // Steer towards the goal, bending away from characters and props close ahead.
      glm::vec2 dir = glm::normalize(to);
      const glm::vec2 facing(std::sin(a.character.yaw()), std::cos(a.character.yaw()));
      glm::vec2 push(0.0f);
      auto avoid = [&](const glm::vec2& other, float radius) {
        const glm::vec2 d = pos - other;
        const float dist = glm::length(d);
        const float reach = radius + 1.6f;
        if (dist < 1e-4f || dist > reach || glm::dot(-d, facing) < 0.0f) return;
        push += d / dist * (reach - dist) / reach;
      };
      for (const Agent& o : agents_) {
        if (&o != &a) avoid(o.character.position(), kAgentRadius);
      }
      for (const Prop& p : props_) avoid(ground(p.position), p.collision_radius);
      dir = dir + 1.5f * push;
      if (glm::length(dir) > 1e-4f) s.heading = std::atan2(dir.x, dir.y);
      s.speed = a.running ? clip_speed(m, anima::ClipRole::kRun, 3.5f)
                          : clip_speed(m, anima::ClipRole::kWalk, 1.4f);
    }
  }
  a.steering = s;
}

void Game::update_strikes(Agent& a) {
  const auto st = a.character.locomotion().status();
  const bool striking =
      std::string_view(st.state) == "punch" || std::string_view(st.state) == "kick";
  if (!striking || a.strike_prop < 0 || a.strike_landed || st.clip < 0) return;
  const float duration = a.character.model().stats(st.clip).duration;
  if (st.clip_time < 0.4f * duration) return;
  a.strike_landed = true;
  Prop& p = props_[size_t(a.strike_prop)];
  const glm::vec2 to = ground(p.strike_point) - a.character.position();
  const float reach = 1.25f + p.collision_radius;
  if (glm::length(to) > reach) return;  // swung at the air
  const glm::vec2 dir = glm::length(to) > 1e-4f ? glm::normalize(to) : glm::vec2(0.0f, 1.0f);
  p.tilt_velocity += dir * (std::string_view(st.state) == "kick" ? 1.6f : 1.0f);
  p.flash = 1.0f;
  p.hits++;
}

void Game::resolve_collisions() {
  for (size_t i = 0; i < agents_.size(); ++i) {
    glm::vec2 p = agents_[i].character.position();
    for (size_t j = i + 1; j < agents_.size(); ++j) {
      const glm::vec2 q = agents_[j].character.position();
      const glm::vec2 d = p - q;
      const float dist = glm::length(d);
      if (dist >= 2.0f * kAgentRadius || dist < 1e-5f) continue;
      const glm::vec2 n = d / dist * (0.5f * (2.0f * kAgentRadius - dist));
      p += n;
      agents_[j].character.set_root(q - n, agents_[j].character.yaw());
    }
    for (const Prop& prop : props_) {
      if (prop.collision_radius <= 0.0f) continue;
      const glm::vec2 d = p - ground(prop.position);
      const float dist = glm::length(d);
      const float min_d = prop.collision_radius + kAgentRadius;
      if (dist < min_d && dist > 1e-5f) p = ground(prop.position) + d / dist * min_d;
    }
    agents_[i].character.set_root(p, agents_[i].character.yaw());
  }
}

void Game::update_camera(const InputState& in, float dt) {
  float orbit = in.drag.x * 0.006f + in.right_stick.x * 2.2f * dt;
  float tilt = in.drag.y * 0.004f - in.right_stick.y * 1.5f * dt;
  if (in.down(Key::kQ)) orbit -= 1.8f * dt;
  if (in.down(Key::kE)) orbit += 1.8f * dt;
  camera_.yaw = anima::wrap_angle(camera_.yaw - orbit);
  camera_.pitch = std::clamp(camera_.pitch + tilt, -0.15f, 1.35f);
  float zoom = in.scroll;
  if (in.down(Key::kPageUp)) zoom += 4.0f * dt;
  if (in.down(Key::kPageDown)) zoom -= 4.0f * dt;
  if (in.down(Button::kUp)) zoom += 3.0f * dt;
  if (in.down(Button::kDown)) zoom -= 3.0f * dt;
  const float far_zoom = std::max(40.0f, 4.0f * content_.characters[size_t(viewer_.asset)].height);
  camera_.distance = std::clamp(camera_.distance * std::pow(0.88f, zoom), 1.2f, far_zoom);

  glm::vec3 focus;
  if (mode_ == Mode::kViewer) {
    // Follow the root joint as last drawn (clips without a root track move it), framing each
    // character once by its height: imported skeletons come in any size.
    const CharacterAsset& a = content_.characters[size_t(viewer_.asset)];
    focus = viewer_focus_;
    if (framed_asset_ != viewer_.asset) {
      framed_asset_ = viewer_.asset;
      camera_.distance = std::clamp(2.6f * a.height, 1.2f, far_zoom);
      camera_.target = focus;
    }
  } else {
    const Agent& h = agents_[0];
    focus = glm::vec3(h.character.position().x, 0.0f, h.character.position().y) +
            glm::vec3(0.0f, 0.55f * content_.characters[size_t(h.asset)].height, 0.0f);
  }
  // Critically damped follow (half-life about 0.1 s) hides root-motion jitter without lag.
  camera_.target = glm::mix(camera_.target, focus, approach(dt * 7.0f));
}

void Game::update_viewer(const InputState& in, float dt) {
  const int n_assets = static_cast<int>(content_.characters.size());
  viewer_.asset = std::clamp(viewer_.asset, 0, n_assets - 1);
  const CharacterAsset& a = content_.characters[size_t(viewer_.asset)];
  const int n_clips = static_cast<int>(a.model->clips().size());
  if (in.pressed(Key::kDown) || in.pressed(Key::kS))
    viewer_.clip = (viewer_.clip + 1) % n_clips, viewer_.time = 0;
  if (in.pressed(Key::kUp) || in.pressed(Key::kW))
    viewer_.clip = (viewer_.clip + n_clips - 1) % n_clips, viewer_.time = 0;
  if (in.pressed(Key::kD) && n_assets > 1)
    viewer_.asset = (viewer_.asset + 1) % n_assets, viewer_.clip = 0, viewer_.time = 0;
  if (in.pressed(Key::kA) && n_assets > 1)
    viewer_.asset = (viewer_.asset + n_assets - 1) % n_assets, viewer_.clip = 0, viewer_.time = 0;
  viewer_.clip = std::clamp(
      viewer_.clip, 0, int(content_.characters[size_t(viewer_.asset)].model->clips().size()) - 1);
  const anima::Clip& c =
      content_.characters[size_t(viewer_.asset)].model->clips()[size_t(viewer_.clip)];
  if (in.pressed(Key::kSpace) || in.pressed(Button::kA)) viewer_.playing = !viewer_.playing;
  const float frame = 1.0f / c.sample_rate();
  if (in.pressed(Key::kRight)) viewer_.playing = false, viewer_.time += frame;
  if (in.pressed(Key::kLeft)) viewer_.playing = false, viewer_.time -= frame;
  if (in.pressed(Key::kX)) viewer_.speed = std::min(viewer_.speed * 1.25f, 4.0f);
  if (in.pressed(Key::kZ)) viewer_.speed = std::max(viewer_.speed / 1.25f, 0.05f);
  if (viewer_.playing) viewer_.time += dt * viewer_.speed;
  const float d = c.duration();
  if (d <= 0.0f) {
    viewer_.time = 0.0f;
  } else if (viewer_.time > d || viewer_.time < 0.0f) {
    viewer_.time = std::fmod(std::fmod(viewer_.time, d) + d, d);  // both looping and one-shot wrap
  }
}

void Game::update(float dt, const InputState& in) {
  time_ += dt;
  runtime_ms_ = 0.0f;
  if (in.quit || in.pressed(Key::kEscape)) quit_ = true;
  if (in.pressed(Key::kF1)) hud_ = !hud_;
  if (in.pressed(Key::kTab) || in.pressed(Button::kBack)) {
    set_mode(mode_ == Mode::kPlay ? Mode::kViewer : Mode::kPlay);
  }

  if (mode_ == Mode::kViewer) {
    update_viewer(in, dt);
  } else {
    if (options_.hero_ai) {
      wander(agents_[0], dt);
    } else {
      steer_hero(in, dt);
    }
    for (size_t i = 1; i < agents_.size(); ++i) wander(agents_[i], dt);
    const auto t0 = std::chrono::steady_clock::now();
    for (Agent& a : agents_) a.character.update(dt, a.steering);
    runtime_ms_ =
        std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - t0).count();
    for (Agent& a : agents_) update_strikes(a);
    resolve_collisions();
  }
  for (Prop& p : props_) {
    // Tilt spring: stiff enough to settle within a second, damped so it rocks twice.
    const float k = 60.0f, c = 5.0f;
    p.tilt_velocity += (-k * p.tilt - c * p.tilt_velocity) * dt;
    p.tilt += p.tilt_velocity * dt;
    p.flash = std::max(0.0f, p.flash - 3.0f * dt);
  }
  update_camera(in, dt);
}

void Game::add_skeleton_lines(FrameData& frame, const anima::Skeleton& skeleton,
                              std::span<const glm::mat4> model, const glm::mat4& world) const {
  const auto parents = skeleton.parents();
  const glm::vec4 bone(1.0f, 0.85f, 0.2f, 0.95f), joint(0.2f, 0.9f, 1.0f, 1.0f);
  for (size_t i = 0; i < parents.size(); ++i) {
    const glm::vec3 p = glm::vec3(world * model[i][3]);
    if (parents[i] >= 0) {
      frame.lines.push_back({glm::vec3(world * model[size_t(parents[i])][3]), bone});
      frame.lines.push_back({p, bone});
    }
    const float s = 0.02f;
    for (int axis = 0; axis < 3; ++axis) {
      glm::vec3 d(0.0f);
      d[axis] = s;
      frame.lines.push_back({p - d, joint});
      frame.lines.push_back({p + d, joint});
    }
  }
}

void Game::build_frame(FrameData& frame, std::span<glm::mat4> joints, float aspect) {
  frame.clear();
  frame.lighting = lighting_;
  view_.eye = camera_.eye();
  view_.eye.y = std::max(view_.eye.y, 0.15f);
  view_.view = glm::lookAt(view_.eye, camera_.target, glm::vec3(0.0f, 1.0f, 0.0f));
  view_.proj = perspective_vk(glm::radians(50.0f), std::max(aspect, 0.1f), 0.05f, 400.0f);
  view_.focus = camera_.target;
  view_.time = time_;
  frame.view = view_;

  for (const Prop& p : props_) {
    DrawItem d;
    d.mesh = p.mesh;
    glm::mat4 m = glm::translate(glm::mat4(1.0f), p.position);
    // Tilt about the base, towards the hit direction.
    const float tilt = glm::length(p.tilt);
    if (tilt > 1e-5f)
      m = m * glm::rotate(glm::mat4(1.0f), tilt, glm::vec3(p.tilt.y, 0.0f, -p.tilt.x) / tilt);
    if (p.kind == Prop::kTarget)
      m = glm::translate(m, glm::vec3(0.0f, p.strike_point.y - p.position.y, 0.0f));
    m = m * glm::rotate(glm::mat4(1.0f), p.yaw, glm::vec3(0.0f, 1.0f, 0.0f));
    d.model = m;
    d.tint = glm::vec4(p.tint, 1.0f);
    d.emissive = 0.8f * p.flash;
    d.bounds = glm::vec4(p.position + glm::vec3(0.0f, 1.7f, 0.0f), 2.0f);
    frame.draws.push_back(d);
  }

  dropped_ = 0;
  uint32_t next_joint = 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto draw_character = [&](const CharacterAsset& a, std::span<const glm::mat4> model,
                            const glm::mat4& world, const glm::vec3& tint, bool mesh) {
    const uint32_t n = static_cast<uint32_t>(model.size());
    if (next_joint + n > joints.size()) {
      ++dropped_;
      return;
    }
    if (mesh) {
      const glm::vec3 centre = glm::vec3(world[3]) + glm::vec3(0.0f, 0.5f * a.height, 0.0f);
      const float distance = glm::length(centre - view_.eye);
      const float scale = a.height / 1.8f;
      // Distant characters use the clustered meshes; their matrices are computed all the same
      // (the latent view and tests read poses, not pixels). The default camera stays 4.7 m from
      // the hero: it shows the first clustered mesh (half the full mesh's triangles, the same
      // silhouette at that size); the full mesh is for close-ups within 3 m.
      int lod = 0;
      while (lod + 1 < CharacterAsset::kLods &&
             distance >= CharacterAsset::kLodDistances[lod] * scale) {
        ++lod;
      }
      // World-space skinning matrices: the vertex shaders then skip the model matrix (a 4x4
      // product per vertex on a CPU rasterizer), and the mapped buffer is only written.
      std::span<glm::mat4> skin(skin_scratch_.data(), n);
      anima::skinning_matrices(model, a.inverse_bind, skin);
      std::span<glm::mat4> out = joints.subspan(next_joint, n);
      for (uint32_t i = 0; i < n; ++i) out[i] = world * skin[i];
      DrawItem d;
      d.mesh = a.gpu_mesh[lod];
      // Shadows need less detail than the body, and only the shadow map's area gets them.
      d.shadow_mesh = a.gpu_mesh[std::min(lod + 1, CharacterAsset::kLods - 1)];
      d.casts_shadow = glm::length(glm::vec2(centre.x - view_.focus.x, centre.z - view_.focus.z)) <
                       lighting_.shadow_radius + a.height;
      d.bounds = glm::vec4(centre, 0.75f * a.height);
      d.model = world;
      d.tint = glm::vec4(tint, 1.0f);
      d.joint_base = next_joint;
      d.flags = kDrawSkinned;
      frame.draws.push_back(d);
      next_joint += n;
    }
  };
  if (mode_ == Mode::kViewer) {
    const CharacterAsset& a = content_.characters[size_t(viewer_.asset)];
    const anima::Skeleton& sk = a.model->skeleton();
    const size_t n = size_t(sk.joint_count());
    const anima::Clip& c = a.model->clips()[size_t(viewer_.clip)];
    std::span<anima::Transform> local(viewer_local_.data(), n);
    std::span<glm::mat4> model(viewer_model_.data(), n);
    anima::clip_sample(c, viewer_.time, local);
    anima::fk_matrices(sk, local, model);
    const anima::RootSample r =
        viewer_.in_place ? anima::RootSample{} : anima::clip_sample_root(c, viewer_.time);
    glm::mat4 world = glm::mat4_cast(anima::quat_from_yaw(r.yaw));
    world[3] = glm::vec4(r.position.x, 0.0f, r.position.y, 1.0f);
    draw_character(a, model, world,
                   a.has_vertex_colors ? glm::vec3(1.0f) : glm::vec3(0.8f, 0.8f, 0.85f),
                   viewer_.show_mesh);
    if (viewer_.show_skeleton) add_skeleton_lines(frame, sk, model, world);
    const glm::vec3 root = glm::vec3(world * model[0][3]);
    viewer_focus_ = glm::vec3(root.x, 0.55f * a.height, root.z);
  } else {
    for (const Agent& ag : agents_) {
      const CharacterAsset& a = content_.characters[size_t(ag.asset)];
      const glm::mat4 world = ag.character.world_matrix();
      draw_character(a, ag.character.model_matrices(), world, ag.tint, true);
      if (show_skeletons_)
        add_skeleton_lines(frame, a.model->skeleton(), ag.character.model_matrices(), world);
    }
    if (show_steering_ && hud_) {
      // Desired heading (yellow) and facing (white) on the ground around the hero.
      const Agent& h = agents_[0];
      const glm::vec3 p(h.character.position().x, 0.03f, h.character.position().y);
      const float hs = h.steering.heading, y = h.character.yaw();
      const float len = 0.4f + 0.3f * h.steering.speed;
      frame.lines.push_back({p, {1.0f, 0.85f, 0.1f, 0.9f}});
      frame.lines.push_back(
          {p + glm::vec3(std::sin(hs), 0.0f, std::cos(hs)) * len, {1.0f, 0.85f, 0.1f, 0.9f}});
      frame.lines.push_back({p, {1.0f, 1.0f, 1.0f, 0.8f}});
      frame.lines.push_back(
          {p + glm::vec3(std::sin(y), 0.0f, std::cos(y)) * 0.6f, {1.0f, 1.0f, 1.0f, 0.8f}});
    }
  }
  skin_ms_ =
      std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // The ground last: early depth tests skip the pixels that props and characters cover.
  DrawItem g;
  g.mesh = ground_mesh_;
  g.tint = glm::vec4(0.24f, 0.255f, 0.24f, 0.0f);
  g.flags = kDrawGround;
  g.casts_shadow = false;
  frame.draws.push_back(g);
  runtime_ms_ += skin_ms_;
}

glm::vec2 Game::project(const glm::vec3& world, float width, float height) const {
  const glm::vec4 c = view_.proj * view_.view * glm::vec4(world, 1.0f);
  if (c.w <= 1e-5f) return {-1.0f, -1.0f};
  return {(c.x / c.w * 0.5f + 0.5f) * width, (c.y / c.w * 0.5f + 0.5f) * height};
}

}  // namespace game
