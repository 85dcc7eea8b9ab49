#include "world.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <ctime>
#include <glm/gtc/matrix_transform.hpp>

#include "../embed/worker_pool.h"  // anima-embed's stand-in for a host job system
#include "anima/core/pose.h"
#include "geometry.h"

namespace game {
namespace {

float approach(float t) { return 1.0f - std::exp(-t); }

// CPU time of the calling thread (ms): the crowd update's own cost, whatever else runs.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

const glm::vec3 kPalette[] = {{0.85f, 0.35f, 0.25f}, {0.25f, 0.55f, 0.85f}, {0.35f, 0.7f, 0.35f},
                              {0.85f, 0.7f, 0.25f},  {0.6f, 0.4f, 0.8f},    {0.3f, 0.75f, 0.75f},
                              {0.8f, 0.5f, 0.6f},    {0.55f, 0.55f, 0.6f}};

}  // namespace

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

World::World(Content& content, const GameOptions& options)
    : content_(content), options_(options) {
  const int hero_asset = content_.pick(options.character);
  size_t max_joints = 1;
  for (const CharacterAsset& a : content_.characters) {
    max_joints = std::max(max_joints, size_t(a.model->skeleton().joint_count()));
  }
  skin_scratch_.resize(max_joints);

  const CharacterAsset& asset = content_.characters[size_t(hero_asset)];
  const anima::CharacterModel& model = *asset.model;
  const LocomotionAssets loco = asset.locomotion();
  auto pick = [&](Locomotion wanted) {
    return loco.available(wanted)            ? wanted
           : loco.available(Locomotion::kLatent) ? Locomotion::kLatent
                                                 : Locomotion::kClips;
  };
  locomotion_[0] = pick(options.hero_locomotion);
  locomotion_[1] = pick(options.crowd_locomotion);
  // Every agent's method: made once here (a policy or database for another skeleton was refused
  // at load, so creation does not fail; if it did, the agent keeps clip selection).
  auto make_agent = [&](Locomotion l) {
    auto m = SwitchedLocomotion::create(model, loco, l);
    SwitchedLocomotion* raw = m ? m->get() : nullptr;
    Agent a{m ? anima::Character(model, std::move(m).value()) : anima::Character(model)};
    a.locomotion = raw;
    return a;
  };
  agents_.reserve(size_t(options.crowd) + 1);
  Agent hero = make_agent(locomotion_[0]);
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
    Agent a = make_agent(locomotion_[1]);
    a.asset = hero_asset;
    a.rng = next_random(rng) | 1u;
    // Spawn on rings around the training area, facing random directions (goals are drawn before
    // the props exist, as they always were: the crowd's paths stay the same).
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
  update_status_.resize(agents_.size());
  // Smaller crowds update on this thread (WorkerPool would run them here anyway).
  constexpr int kParallelCrowd = 32;
  const int cores = int(std::min(std::thread::hardware_concurrency(), 8u));
  if (options.crowd >= kParallelCrowd && cores > 1) pool_ = std::make_unique<embed::WorkerPool>(cores);

  modes_.reserve(mode_count());
  for (size_t i = 0; i < mode_count(); ++i) modes_.push_back(make_mode(i));
  for (auto& m : modes_) m->init(*this);
  const int start = options.mode.empty() ? 0 : find_mode(options.mode);
  mode_ = start >= 0 ? size_t(start) : 0;
  modes_[mode_]->enter(*this, nullptr);
}

World::~World() = default;

void World::set_scene_meshes(const SceneMeshes& m) {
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

void World::set_mode(size_t index) {
  if (index == mode_ || index >= modes_.size()) return;
  GameMode& previous = *modes_[mode_];
  previous.leave(*this);
  mode_ = index;
  modes_[mode_]->enter(*this, &previous);
}

glm::vec2 World::random_goal(uint32_t& rng) const {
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

bool World::locomotion_available(Locomotion l) const {
  return content_.characters[size_t(agents_[0].asset)].locomotion().available(l);
}

bool World::set_locomotion(int group, Locomotion l) {
  if (!locomotion_available(l)) return false;
  locomotion_[group & 1] = l;
  for (Agent& a : agents_) {
    if (a.locomotion && a.hero == (group == 0)) a.locomotion->select(l);
  }
  return true;
}

void World::set_inertialize(bool on) {
  inertialize_ = on;
  for (Agent& a : agents_) {
    if (a.locomotion) a.locomotion->set_inertialize(on);
  }
}

int World::crowd_threads() const { return pool_ ? pool_->threads() : 1; }

void World::step_agents(float dt) {
  const auto t0 = std::chrono::steady_clock::now();
  update_status_[0] = agents_[0].character.update(dt, agents_[0].steering);
  const auto t_crowd = std::chrono::steady_clock::now();
  // The crowd: each range on one thread, its CPU time summed over the threads.
  std::atomic<int64_t> cpu_ns{0};
  auto body = [&](size_t begin, size_t end) {
    const double c0 = thread_cpu_ms();
    for (size_t i = begin + 1; i < end + 1; ++i) {
      update_status_[i] = agents_[i].character.update(dt, agents_[i].steering);
    }
    cpu_ns.fetch_add(int64_t((thread_cpu_ms() - c0) * 1e6), std::memory_order_relaxed);
  };
  const size_t crowd = agents_.size() - 1;
  if (pool_) {
    (*pool_)(crowd, [&](size_t begin, size_t end) { body(begin, end); });
  } else {
    body(0, crowd);
  }
  const auto t1 = std::chrono::steady_clock::now();
  for (const anima::FrameStatus& st : update_status_) {
    if (!st && !update_error_reported_) {  // the character keeps its last good pose
      std::fprintf(stderr, "anima-game: character update failed in %s (%s): %s\n", st.stage,
                   anima::frame_error_name(st.error), st.what);
      update_error_reported_ = true;
    }
  }
  runtime_ms_ += std::chrono::duration<float, std::milli>(t1 - t0).count();
  crowd_ms_ = crowd > 0 ? std::chrono::duration<float, std::milli>(t1 - t_crowd).count() : 0.0f;
  crowd_cpu_ms_ = crowd > 0 ? float(double(cpu_ns.load()) * 1e-6) : 0.0f;
}

AgentStatus World::status(const Agent& a) const {
  const anima::Character& c = a.character;
  const auto st = c.method().status();
  const auto clips = c.model().clips();
  AgentStatus s;
  s.position = c.position();
  s.yaw = c.yaw();
  s.speed = c.speed();
  s.method = c.method().name();
  s.state = st.state;
  s.clip = st.clip;
  if (st.clip >= 0) s.clip_name = clips[size_t(st.clip)].name();
  s.clip_time = st.clip_time;
  s.previous_clip = st.previous_clip;
  if (st.previous_clip >= 0) s.previous_clip_name = clips[size_t(st.previous_clip)].name();
  s.blend = st.blend;
  return s;
}

void World::update_props(float dt) {
  for (Prop& p : props_) {
    // Tilt spring: stiff enough to settle within a second, damped so it rocks twice.
    const float k = 60.0f, c = 5.0f;
    p.tilt_velocity += (-k * p.tilt - c * p.tilt_velocity) * dt;
    p.tilt += p.tilt_velocity * dt;
    p.flash = std::max(0.0f, p.flash - 3.0f * dt);
  }
}

void World::update_camera(const InputState& in, float dt) {
  const CameraGoal goal = modes_[mode_]->camera(*this);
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
  const float far_zoom = std::max(40.0f, 4.0f * goal.subject_height);
  camera_.distance = std::clamp(camera_.distance * std::pow(0.88f, zoom), 1.2f, far_zoom);
  if (goal.frame) {
    camera_.distance = std::clamp(2.6f * goal.subject_height, 1.2f, far_zoom);
    camera_.target = goal.focus;
  }
  // Critically damped follow (half-life about 0.1 s) hides root-motion jitter without lag.
  camera_.target = glm::mix(camera_.target, goal.focus, approach(dt * 7.0f));
}

void World::update(float dt, const InputState& in) {
  time_ += dt;
  runtime_ms_ = 0.0f;
  if (in.quit || in.pressed(Key::kEscape)) quit_ = true;
  if (in.pressed(Key::kF1)) hud_ = !hud_;
  if (in.pressed(Key::kTab) || in.pressed(Button::kBack)) set_mode((mode_ + 1) % modes_.size());
  modes_[mode_]->update(*this, in, dt);
  update_props(dt);
  update_camera(in, dt);
}

void FrameBuilder::skeleton_lines(const anima::Skeleton& skeleton,
                                  std::span<const glm::mat4> model, const glm::mat4& world) {
  const auto parents = skeleton.parents();
  const glm::vec4 bone(1.0f, 0.85f, 0.2f, 0.95f), joint(0.2f, 0.9f, 1.0f, 1.0f);
  for (size_t i = 0; i < parents.size(); ++i) {
    const glm::vec3 p = glm::vec3(world * model[i][3]);
    if (parents[i] >= 0) line(glm::vec3(world * model[size_t(parents[i])][3]), p, bone);
    const float s = 0.02f;
    for (int axis = 0; axis < 3; ++axis) {
      glm::vec3 d(0.0f);
      d[axis] = s;
      line(p - d, p + d, joint);
    }
  }
}

void FrameBuilder::character(const CharacterAsset& a, std::span<const glm::mat4> model,
                             const glm::mat4& world, const glm::vec3& tint, bool mesh) {
  const uint32_t n = static_cast<uint32_t>(model.size());
  if (next_joint_ + n > joints_.size()) {
    ++dropped_;
    return;
  }
  if (!mesh) return;
  const glm::vec3 centre = glm::vec3(world[3]) + glm::vec3(0.0f, 0.5f * a.height, 0.0f);
  const float distance = glm::length(centre - frame.view.eye);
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
  std::span<glm::mat4> skin(world_.skin_scratch_.data(), n);
  anima::skinning_matrices(model, a.inverse_bind, skin);
  std::span<glm::mat4> out = joints_.subspan(next_joint_, n);
  for (uint32_t i = 0; i < n; ++i) out[i] = world * skin[i];
  DrawItem d;
  d.mesh = a.gpu_mesh[lod];
  // Shadows need less detail than the body, and only the shadow map's area gets them.
  d.shadow_mesh = a.gpu_mesh[std::min(lod + 1, CharacterAsset::kLods - 1)];
  d.casts_shadow = glm::length(glm::vec2(centre.x - frame.view.focus.x,
                                         centre.z - frame.view.focus.z)) <
                   world_.lighting_.shadow_radius + a.height;
  d.bounds = glm::vec4(centre, 0.75f * a.height);
  d.model = world;
  d.tint = glm::vec4(tint, 1.0f);
  d.joint_base = next_joint_;
  d.flags = kDrawSkinned;
  frame.draws.push_back(d);
  next_joint_ += n;
}

void FrameBuilder::agent(const Agent& ag, bool skeleton) {
  const CharacterAsset& a = world_.content_.characters[size_t(ag.asset)];
  const glm::mat4 world = ag.character.world_matrix();
  character(a, ag.character.model_matrices(), world, ag.tint, true);
  if (skeleton) skeleton_lines(a.model->skeleton(), ag.character.model_matrices(), world);
}

void World::build_frame(FrameData& frame, std::span<glm::mat4> joints, float aspect) {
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

  // The mode's characters and lines; their skinning counts as runtime time.
  const auto t0 = std::chrono::steady_clock::now();
  FrameBuilder fb(*this, frame, joints);
  modes_[mode_]->build_frame(*this, fb);
  dropped_ = fb.dropped_;
  runtime_ms_ +=
      std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // The ground last: early depth tests skip the pixels that props and characters cover.
  DrawItem g;
  g.mesh = ground_mesh_;
  g.tint = glm::vec4(0.24f, 0.255f, 0.24f, 0.0f);
  g.flags = kDrawGround;
  g.casts_shadow = false;
  frame.draws.push_back(g);
}

glm::vec2 World::project(const glm::vec3& world, float width, float height) const {
  const glm::vec4 c = view_.proj * view_.view * glm::vec4(world, 1.0f);
  if (c.w <= 1e-5f) return {-1.0f, -1.0f};
  return {(c.x / c.w * 0.5f + 0.5f) * width, (c.y / c.w * 0.5f + 0.5f) * height};
}

}  // namespace game
