// Helpers for the authored-content tests: the character built once, world-space joint paths and
// the stance detector the foot-contact tests use.
//
// Stance detection (documented in docs/content.md): the humanoid's two ground-contact points are
// the heel (humanoid_heel_point() in the Foot joint's space) and the ball (the Toe joint, which
// stands kBallHeight above the ground). A point is in contact on a frame when its height is within
// kContactHeight of its standing height. Height alone, with no speed threshold, so a foot that
// slides near the ground counts as in contact and its slide as drift.
#pragma once

#include <doctest/doctest.h>

#include <span>
#include <string>
#include <vector>

#include "anima/bake/preview.h"
#include "anima/content/humanoid.h"
#include "anima/core/pose.h"

namespace anima::test {

inline constexpr float kContactHeight = 0.01f;  // m above the point's standing height

inline const content::AuthoredCharacter& humanoid() {
  static const content::AuthoredCharacter c = [] {
    auto r = content::author_character("humanoid");
    REQUIRE(r.ok());
    return std::move(r).value();
  }();
  return c;
}

inline const Clip& humanoid_clip(const std::string& name) {
  for (const Clip& c : humanoid().clips) {
    if (c.name() == name) return c;
  }
  FAIL("no clip " << name);
  return humanoid().clips.front();
}

inline const content::ClipSpec& humanoid_spec(const std::string& name) {
  for (const content::ClipSpec& s : humanoid().specs) {
    if (s.name == name) return s;
  }
  FAIL("no spec " << name);
  return humanoid().specs.front();
}

struct WorldClip {
  int frames = 0, joints = 0;
  std::vector<Transform> poses;
  const Transform& at(int f, int j) const { return poses[static_cast<size_t>(f) * joints + j]; }
  glm::vec3 pos(int f, int j) const { return at(f, j).translation; }
};

inline WorldClip world_clip(const Clip& clip) {
  WorldClip w;
  w.frames = clip.frame_count();
  w.joints = clip.joint_count();
  w.poses = bake::clip_world_poses(humanoid().skeleton, clip);
  return w;
}

// World path of a contact point: the heel of `foot` or the ball (`toe` joint origin).
inline std::vector<glm::vec3> heel_path(const WorldClip& w, int foot) {
  std::vector<glm::vec3> out;
  for (int f = 0; f < w.frames; ++f) {
    out.push_back(transform_point(w.at(f, foot), content::humanoid_heel_point()));
  }
  return out;
}
inline std::vector<glm::vec3> joint_path(const WorldClip& w, int joint) {
  std::vector<glm::vec3> out;
  for (int f = 0; f < w.frames; ++f) out.push_back(w.pos(f, joint));
  return out;
}

struct Contact {
  int first = 0, last = 0;  // frames, inclusive
  float drift = 0.0f;       // m, largest horizontal distance between two frames of the contact
};

// Contact intervals of a point whose standing height is `rest_height`.
inline std::vector<Contact> contacts(std::span<const glm::vec3> path, float rest_height) {
  std::vector<Contact> out;
  const int n = static_cast<int>(path.size());
  for (int f = 0; f < n;) {
    if (path[f].y > rest_height + kContactHeight) {
      ++f;
      continue;
    }
    Contact c;
    c.first = f;
    while (f < n && path[f].y <= rest_height + kContactHeight) ++f;
    c.last = f - 1;
    for (int i = c.first; i <= c.last; ++i) {
      for (int k = i + 1; k <= c.last; ++k) {
        const glm::vec2 d(path[i].x - path[k].x, path[i].z - path[k].z);
        c.drift = std::max(c.drift, glm::length(d));
      }
    }
    out.push_back(c);
  }
  return out;
}

// Point in the heading frame of frame f (root track removed): forward is +Z, left +X.
inline glm::vec3 heading_local(const Clip& clip, int f, const glm::vec3& world) {
  if (!clip.has_root_motion()) return world;
  const RootSample& r = clip.root_track()[f];
  Transform h;
  h.translation = glm::vec3(r.position.x, 0.0f, r.position.y);
  h.rotation = quat_from_yaw(r.yaw);
  return transform_point(transform_inverse(h), world);
}

inline float correlation(std::span<const float> a, std::span<const float> b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= a.size();
  mb /= b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return static_cast<float>(sab / std::sqrt(saa * sbb + 1e-30));
}

}  // namespace anima::test
