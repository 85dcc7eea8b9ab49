// Small, fully deterministic pack content shared by the pack tests and the golden-file generator:
// a 7-joint mannequin, a clip set of three clips (root motion; looping; both) and a coloured
// skinned mesh. Every value is exactly representable and every rotation exactly unit length, so
// that validation's renormalization leaves the bits unchanged and the bytes never drift.
#pragma once

#include <cstring>
#include <string>
#include <vector>

#include "anima/bake/latent_section.h"
#include "anima/bake/pack_writer.h"
#include "anima/core/sections.h"
#include "anima/latent/pose_vector.h"

namespace anima::test {

// Unit quaternions whose float length is exactly 1 (x, y, z, w).
inline glm::quat sample_rotation(int k) {
  static const glm::quat kTable[] = {
      glm::quat(1.0f, 0.0f, 0.0f, 0.0f), glm::quat(0.8f, 0.6f, 0.0f, 0.0f),
      glm::quat(0.8f, 0.0f, 0.6f, 0.0f), glm::quat(0.8f, 0.0f, 0.0f, 0.6f),
      glm::quat(0.6f, 0.0f, 0.8f, 0.0f), glm::quat(0.0f, 0.0f, 1.0f, 0.0f)};
  return kTable[k % 6];
}

inline Skeleton sample_skeleton() {
  std::vector<std::string> names = {"hips",     "spine",   "head",    "LeftArm",
                                    "RightArm", "LeftLeg", "RightLeg"};
  std::vector<int16_t> parents = {-1, 0, 1, 1, 1, 0, 0};
  std::vector<int16_t> mirror = {0, 1, 2, 4, 3, 6, 5};
  std::vector<Transform> rest(7);
  const float offsets[7][3] = {{0.0f, 1.0f, 0.0f},      {0.0f, 0.25f, 0.0f},
                               {0.0f, 0.5f, 0.0f},      {0.25f, 0.375f, 0.0f},
                               {-0.25f, 0.375f, 0.0f},  {0.125f, -0.125f, 0.0f},
                               {-0.125f, -0.125f, 0.0f}};
  for (int i = 0; i < 7; ++i) {
    rest[i].translation = glm::vec3(offsets[i][0], offsets[i][1], offsets[i][2]);
    rest[i].rotation = sample_rotation(i == 3 ? 1 : 0);
    rest[i].scale = glm::vec3(i == 2 ? 1.5f : 1.0f);
  }
  auto s =
      Skeleton::create(std::move(names), std::move(parents), std::move(rest), std::move(mirror));
  REQUIRE_MESSAGE(s.ok(), s.error().message);
  return std::move(s).value();
}

inline std::vector<Transform> sample_frames(int frames, int joints, int seed, bool loop) {
  std::vector<Transform> out;
  for (int f = 0; f < frames; ++f) {
    const int g = (loop && f == frames - 1) ? 0 : f;  // a loop's last frame repeats its first
    for (int j = 0; j < joints; ++j) {
      Transform t;
      t.translation = glm::vec3(0.0625f * j, 1.0f + 0.03125f * g, 0.125f * (g + seed));
      t.rotation = sample_rotation(g + j + seed);
      t.scale = glm::vec3(1.0f, 1.0f + 0.25f * ((g + j) % 2), 1.0f);
      out.push_back(t);
    }
  }
  return out;
}

inline std::vector<RootSample> sample_root(int frames, float step, float turn) {
  std::vector<RootSample> out(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    out[size_t(f)].position = glm::vec2(0.0f, step * f);
    out[size_t(f)].yaw = turn * f;
  }
  return out;
}

inline ClipSet sample_clip_set() {
  ClipSet set;
  set.name = "moves";
  set.skeleton = "mannequin";
  auto walk =
      Clip::create("walk", 30.0f, 7, sample_frames(5, 7, 0, false), sample_root(5, 0.25f, 0.0f));
  auto idle = Clip::create("idle", 24.0f, 7, sample_frames(4, 7, 1, true), {}, true);
  auto turn = Clip::create("turn_loop", 60.0f, 7, sample_frames(3, 7, 2, true),
                           sample_root(3, 0.5f, 0.125f), true);
  REQUIRE(walk.ok());
  REQUIRE(idle.ok());
  REQUIRE(turn.ok());
  set.clips = {std::move(walk).value(), std::move(idle).value(), std::move(turn).value()};
  return set;
}

// A two-triangle quad per leg: 6 vertices, 4 triangles, weights split between hips and the legs.
inline MeshSection sample_mesh() {
  MeshSection m;
  m.skeleton = "mannequin";
  m.mesh.name = "body";
  m.mesh.positions = {{-0.25f, 0.0f, 0.0f}, {0.25f, 0.0f, 0.0f}, {-0.25f, 1.0f, 0.0f},
                      {0.25f, 1.0f, 0.0f},  {0.0f, 1.5f, 0.0f},  {0.0f, 0.5f, 0.125f}};
  m.mesh.normals.assign(6, glm::vec3(0.0f, 0.0f, 1.0f));
  m.mesh.colors = {{1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 1.0f},
                   {0.5f, 0.5f, 0.5f}, {1.0f, 1.0f, 1.0f}, {0.25f, 0.75f, 0.0f}};
  m.mesh.joints = {{5, 0, 0, 0}, {6, 0, 0, 0}, {0, 5, 0, 0},
                   {0, 6, 0, 0}, {2, 1, 0, 0}, {0, 0, 0, 0}};
  m.mesh.weights = {{1.0f, 0.0f, 0.0f, 0.0f},   {1.0f, 0.0f, 0.0f, 0.0f},
                    {0.75f, 0.25f, 0.0f, 0.0f}, {0.75f, 0.25f, 0.0f, 0.0f},
                    {0.5f, 0.5f, 0.0f, 0.0f},   {1.0f, 0.0f, 0.0f, 0.0f}};
  m.mesh.indices = {0, 1, 3, 0, 3, 2, 2, 3, 4, 0, 5, 1};
  // Inverse binds: translations by minus each joint's model-space rest position.
  const float model[7][3] = {{0.0f, 1.0f, 0.0f},     {0.0f, 1.25f, 0.0f},    {0.0f, 1.75f, 0.0f},
                             {0.25f, 1.625f, 0.0f},  {-0.25f, 1.625f, 0.0f}, {0.125f, 0.875f, 0.0f},
                             {-0.125f, 0.875f, 0.0f}};
  for (const auto& p : model) {
    glm::mat4 ib(1.0f);
    ib[3] = glm::vec4(-p[0], -p[1], -p[2], 1.0f);
    m.mesh.inverse_bind.push_back(ib);
  }
  return m;
}

inline std::vector<std::byte> text_bytes(const char* s) {
  std::vector<std::byte> out(std::strlen(s));
  std::memcpy(out.data(), s, out.size());
  return out;
}

// The pack checked in as tests/golden/pack_v1.anpk.hex: SKEL 'mannequin', CLIP 'moves', MESH 'body'
// and an unknown 'XTST' section that every reader must skip.
inline std::vector<std::byte> sample_pack_bytes() {
  bake::PackWriter w;
  REQUIRE(w.add_skeleton("mannequin", sample_skeleton()).ok());
  REQUIRE(w.add_clip_set(sample_clip_set()).ok());
  REQUIRE(w.add_mesh("body", sample_mesh()).ok());
  REQUIRE(w.add_section(fourcc("XTST"), 1, "notes",
                        text_bytes("unknown section kept by the golden v1 pack\n"))
              .ok());
  return w.bytes();
}

// ROLE 'moves' over the sample clip set: three roles, two naming the same clip.
inline ClipRoles sample_clip_roles() {
  ClipRoles r;
  r.clip_set = "moves";
  r.entries = {
      {"idle", "idle"}, {"walk", "walk"}, {"walk_turn_left_gentle", "turn_loop"}, {"run", "walk"}};
  return r;
}

// A small latent model that LatentModel::create accepts, with every field in use (two clips, one
// mirrored; velocity and dynamics rows; one sparse inducing point) and every value exactly
// representable, so that its LATM bytes are the same in every build. Not trained: the numbers
// only need to satisfy the model's rules.
inline latent::LatentModelDesc sample_latent_desc() {
  latent::LatentModelDesc d;
  d.skeleton = "mannequin";
  d.joint_count = 7;
  d.latent_dim = 2;
  d.sample_rate = 30.0f;
  d.x = {0.0, 0.0, 0.5, 0.25, 1.0, 0.5, -0.5, 0.75};  // 4 frames
  d.clips = {{"walk", 0, 3, false}, {"walk~mirror", 3, 1, true}};
  const size_t pose_dim = size_t(latent::pose_vector_size(d.joint_count));
  d.pose_mean.resize(pose_dim);
  for (size_t i = 0; i < pose_dim; ++i) d.pose_mean[i] = 0.125 * double(i % 8);
  d.pose_channels = {0, 1, 5};
  d.pose_scale = {1.0, 2.0, 0.5};
  d.alpha[0] = 1.5;
  d.alpha[1] = 0.75;
  d.alpha[2] = 256.0;
  for (int i = 0; i < 12; ++i) d.pose_weights.push_back(0.0625 * (i - 6));
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) d.pose_kinv.push_back(r == c ? 2.0 : -0.125);
  }
  d.mu_sigma = 0.03125;
  d.velocity_frames = {1, 2};
  d.velocity_channels = {0, 3};
  d.velocity_scale = {0.5, 4.0};
  d.beta[0] = 1.25;
  d.beta[1] = 0.5;
  d.beta[2] = 0.25;
  d.beta[3] = 128.0;
  d.velocity_weights = {0.5, -0.5, 0.25, -0.25};
  d.velocity_kinv = {1.0, -0.25, -0.25, 1.0};
  d.dynamics_input = latent::DynamicsInput::kPreviousVelocity;
  d.gamma[0] = 0.005;
  d.gamma[1] = 0.5;
  d.gamma[2] = 0.0001;
  d.dynamics_frames = {2};
  d.dynamics_weights = {0.375, -0.375};
  d.dynamics_kinv = {3.0};
  d.sparse_points = {0.5, 0.25};
  d.sparse_weights = {0.125, 0.25, 0.5};
  d.sparse_vinv = {0.75};
  return d;
}

// tests/golden/pack_v1_role_v1.anpk.hex: SKEL 'mannequin', CLIP 'moves' and ROLE 'moves'.
inline std::vector<std::byte> sample_role_pack_bytes() {
  bake::PackWriter w;
  REQUIRE(w.add_skeleton("mannequin", sample_skeleton()).ok());
  REQUIRE(w.add_clip_set(sample_clip_set()).ok());
  REQUIRE(w.add_clip_roles("moves", sample_clip_roles()).ok());
  return w.bytes();
}

// tests/golden/pack_v1_latm_v1.anpk.hex: SKEL 'mannequin' and LATM 'tiny'.
inline std::vector<std::byte> sample_latent_pack_bytes() {
  bake::PackWriter w;
  REQUIRE(w.add_skeleton("mannequin", sample_skeleton()).ok());
  const auto added = bake::add_latent_model(w, "tiny", sample_latent_desc());
  REQUIRE_MESSAGE(added.ok(), added.error().message);
  return w.bytes();
}

}  // namespace anima::test
