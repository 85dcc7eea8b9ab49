// Small, fully deterministic pack content shared by the pack tests and the golden-file generator:
// a 7-joint mannequin, a clip set of three clips (root motion; looping; both) and a coloured
// skinned mesh. Every value is exactly representable and every rotation exactly unit length, so
// that validation's renormalization leaves the bits unchanged and the bytes never drift.
#pragma once

#include <cstring>
#include <string>
#include <vector>

#include "anima/bake/pack_writer.h"
#include "anima/core/sections.h"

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

}  // namespace anima::test
