// The default character "humanoid": skeleton, procedural skinned mannequin and the authored clip
// library, all generated in code at bake time (docs/content.md).
//
// Conventions: metres, seconds, radians; +Y up; the character faces +Z and its left is +X. The
// rest pose is a T-pose with every local rotation the identity (arms along +-X, legs along -Y,
// palms down), 1.75 m tall, hip joints 0.95 m above the ground, soles on y = 0.
// Clips are authored in world space at 30 Hz and then run through clip_extract_root_motion, so
// each one carries a root track: joint 0 ("Root") is a ground-level joint whose world transform is
// the character's travel frame (path position on the ground and heading), and the track holds it.
//
// Everything is deterministic (no randomness, no clocks): the same build gives bit-identical
// skeleton, mesh and clips. author_character() allocates and takes a few milliseconds; it is
// bake-time code.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/mesh.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"

namespace anima::content {

// Joint indices of the humanoid skeleton, depth-first.
enum HumanoidJoint : int {
  kRoot,
  kHips,
  kSpine,
  kChest,
  kUpperChest,
  kNeck,
  kHead,
  kLeftShoulder,
  kLeftUpperArm,
  kLeftLowerArm,
  kLeftHand,
  kRightShoulder,
  kRightUpperArm,
  kRightLowerArm,
  kRightHand,
  kLeftUpperLeg,
  kLeftLowerLeg,
  kLeftFoot,
  kLeftToe,
  kRightUpperLeg,
  kRightLowerLeg,
  kRightFoot,
  kRightToe,
  kHumanoidJointCount
};

// Foot contact points: the heel's ground contact in the Foot joint's space, and the ball of the
// foot, which is the Toe joint itself (its ground contact lies kBallHeight below it). In the rest
// pose both contacts touch y = 0.
glm::vec3 humanoid_heel_point();
inline constexpr float kBallHeight = 0.025f;  // m, Toe joint above the ground when standing

enum class ClipKind { kIdle, kLocomotion, kAction };

// What each authored clip is meant to be; tests check the clips against these numbers.
struct ClipSpec {
  std::string name;
  ClipKind kind = ClipKind::kAction;
  bool looping = false;
  float duration = 0.0f;   // s
  float speed = 0.0f;      // m/s along the path (locomotion)
  float turn_rate = 0.0f;  // rad/s about +Y, positive turns left
  int cycles = 0;          // strides (left + right step) in a locomotion clip
  std::string mirror_of;   // authored as the mirror of this clip, when not empty
};

// A strike (punch or kick): `joint`'s point `offset` (joint space) reaches `target` (world space
// of the clip, that is, the frame its root track is expressed in) at `apex_time`.
struct StrikeSpec {
  std::string clip;
  int joint = 0;
  glm::vec3 offset{0.0f};
  glm::vec3 target{0.0f};
  float apex_time = 0.0f;
};

struct AuthoredCharacter {
  std::string name;
  Skeleton skeleton;
  SkinnedMesh mesh;
  std::vector<Clip> clips;  // in clip_specs() order, root motion extracted
  std::vector<ClipSpec> specs;
  std::vector<StrikeSpec> strikes;
};

// Names author_character() accepts.
std::vector<std::string> authored_character_names();
// Builds a character by name; an unknown name is an error listing the known ones.
Result<AuthoredCharacter> author_character(std::string_view name);

// The pieces, for tools and tests.
Skeleton humanoid_skeleton();
SkinnedMesh humanoid_mesh(const Skeleton& skeleton);
std::vector<ClipSpec> humanoid_clip_specs();
std::vector<StrikeSpec> humanoid_strikes();
// Authors one clip of humanoid_clip_specs() by name (root motion extracted); error when unknown.
Result<Clip> author_humanoid_clip(const Skeleton& skeleton, std::string_view name);

}  // namespace anima::content
