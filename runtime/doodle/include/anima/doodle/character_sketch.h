// The drawn character (Thorne et al. 2004, §3): seven strokes, one per link (head, torso, upper
// arm, lower arm, upper leg, lower leg, foot), drawn in side view in any order, then optional
// annotation strokes (eyes, hat, shoes). build_character() infers the armature:
//   boxes      an oriented bounding box per link stroke (mean, 2x2 covariance, its eigenvectors;
//              the projection intervals give centre and extents); the major axis's ends are the
//              link's ends;
//   joints     for each end of each link, the closest other link (distance to its stroke); a
//              joint at the intersection of the two major axes, or at the midpoint between the end
//              and that closest point when the axes are within aligned_angle (20 degrees) of
//              parallel or the intersection lies farther than max_reach link lengths away;
//              duplicates (the same two links) keep the closest end's; the six closest pairs
//              that form a tree are the joints (a hand near the hip makes a seventh, which would
//              close a cycle, and is dropped);
//   topology   the torso is the only link with three joints; on it the head (no further
//              link), the arm (two links) and the leg (three links, ending in the foot); anything
//              else is an error naming what was found;
//   skeleton   the reference pose: standing, all bones vertical, feet horizontal, facing +Z
//              (the toe's side of the sketch), left along +X; the arm and the leg are duplicated
//              (left at +X, right at -X); hidden waist and upper-back joints at fixed fractions
//              of the torso and a ball-of-foot joint at a fixed fraction of the foot; joint names
//              the doodle performer maps (DoodleRig::find);
//   drawings   every stroke re-expressed in its bone's frame (the torso's points on the pelvis,
//              waist or upper back by where they lie along it; the foot's on the ankle or the
//              ball), annotations bound to the nearest link and moving rigidly with it.
// Sketch units are metres (y up, the lowest point of the drawing is taken as the ground).
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "anima/core/skeleton.h"

namespace anima::doodle {

enum class Link : uint8_t { kHead, kTorso, kUpperArm, kLowerArm, kUpperLeg, kLowerLeg, kFoot };
inline constexpr int kLinkCount = 7;
const char* link_name(Link l);

struct CharacterSketchParams {
  float aligned_angle = 0.349f;  // rad (20 deg): axes closer to parallel join at the midpoint
  float max_reach = 1.0f;        // axis intersections farther than this x the link length from
                                 // the end fall back to the midpoint
  float waist = 0.3f;            // waist joint, fraction of the torso from the hip
  float upper_back = 0.65f;      // upper-back joint, the same
  float ball = 0.7f;             // ball of the foot, fraction of the foot from the ankle
  float hip_width = 0.12f;       // lateral offset of each hip, x leg length
  float shoulder_width = 0.2f;   // lateral offset of each shoulder, x torso length
};

// One box per link stroke.
struct LinkBox {
  glm::vec2 centre{0.0f};
  glm::vec2 axis{1.0f, 0.0f};  // major axis (unit)
  glm::vec2 half{0.0f};        // half extents along the major and the minor axis
  glm::vec2 end(int k) const { return centre + (k ? half.x : -half.x) * axis; }
};
// The box of a stroke (false for fewer than two points or no extent).
bool fit_box(std::span<const glm::vec2> stroke, LinkBox& out);

struct SketchedCharacter {
  Skeleton skeleton;
  std::array<int, kLinkCount> stroke_of{};  // the stroke drawn for each Link
  std::array<LinkBox, kLinkCount> boxes{};  // indexed by Link
  // The inferred joints in the sketch: neck, shoulder, elbow, hip, knee, ankle; and the ends:
  // head top, hand, toe.
  std::array<glm::vec2, 9> joints{};
  // Each stroke as a polyline in its joints' frames: point k is `local[k]` in joint `joint[k]`'s
  // rest frame (model space = the joint's model matrix times it). Limb strokes appear twice
  // (left and right).
  struct Drawing {
    std::vector<int> joint;
    std::vector<glm::vec3> local;
    bool annotation = false;
    int stroke = 0;
  };
  std::vector<Drawing> drawings;
  std::vector<int> annotation_link;  // per annotation stroke (after the seven), its Link
};

// Builds the armature from the strokes (the first seven are the links, any later ones
// annotations). Returns "" or a one-line error (too few strokes, a degenerate stroke, links that
// do not connect, a topology that is not head + torso + two-link arm + three-link leg).
std::string build_character(std::span<const std::vector<glm::vec2>> strokes,
                            const CharacterSketchParams& params, SketchedCharacter& out);

// A drawn character for tests, the game's demo and content/doodles/character*.csv: seven link
// strokes as a hand would draw them (an outline loop per link, wobbling), in the given stroke
// order (a permutation of the seven Links), with proportions scaled by `limbs` (arms and legs)
// and `torso`, and a few annotations (an eye, a hat, a shoe) when `annotate`.
std::vector<std::vector<glm::vec2>> draw_character(std::span<const Link> order, float limbs, float torso,
                                                   bool annotate, uint64_t seed);

}  // namespace anima::doodle
