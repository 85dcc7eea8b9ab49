// Foot-skate cleanup (Levine et al. 2012 §6.1): a PoseConstraint that pins each foot where it
// landed while it is in contact, on any pose stream (clip playback, clip selection, latent
// controllers, imported capture), with no contact annotation.
//
// Per leg (hip -> knee -> ankle [-> toe]) two contact points, the ankle (heel) and the toe, each
// with its own contact state, in world space (the root passed to apply() is the displayed root):
// - A contact starts when the point's height above the ground (less its rest-pose height above
//   the sole, so a planted ankle counts as 0) is below contact_height and its speed in the input
//   stream below contact_speed, and at least min_air_time has passed since its last release. The
//   point is then locked where it is.
// - It ends when the input ("desired") velocity of the point points upward inside a vertical cone
//   of half-angle release_cone and is faster than release_speed (the paper's rule), and also,
//   as hysteresis bounds, when the input point rises above release_height or drifts more than
//   max_stretch from the lock. The target then blends from the lock back to the input point over
//   blend_out seconds (smoothstep), so the release does not pop.
// - The ankle target is the ankle lock, or with only the toe locked the input ankle moved by the
//   toe's slip (so the foot pivots about the planted toe). The leg reaches it with the two-bone IK
//   (two_bone_ik.h) whose bend stays in [min_knee_bend, max_knee_bend] (the knee never
//   straightens past min_knee_bend nor flips), the foot keeps its input orientation and, with both
//   points locked, turns about the ankle so the toe meets its lock.
// The knee hinge each frame is the input pose's own bend plane (cross of thigh and shin) when the
// knee is bent by more than 3 degrees and bends the same way as the configured knee_axis;
// otherwise knee_axis (in the knee joint's local space; zero derives it from the rest pose with the
// knee pointing along the character's +Z).
//
// Costs: one FK pass (fk_transforms) and per leg one two-bone IK; no allocation after create();
// deterministic. reset() forgets every contact (call it when the character teleports).
#pragma once

#include <array>
#include <span>
#include <vector>

#include "anima/character/frame.h"
#include "anima/core/clip.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"

namespace anima::constraints {

struct FootLeg {
  int hip = -1, knee = -1, ankle = -1, toe = -1;  // toe may be -1 (no toe joint)
  glm::vec3 knee_axis{0.0f};                      // knee hinge, knee-local; zero: derived
};

// Thresholds (defaults measured on CMU walks and runs, docs/constraints.md).
struct FootCleanupParams {
  float ground_height = 0.0f;   // m, world height of the floor at x = z = 0
  glm::vec2 ground_slope{0.0f}; // floor height change per metre along world x and z (a tilted
                                // capture floor; 0 for a level one)
  float contact_height = 0.03f; // m above the floor (less the point's rest height above the sole)
  float contact_speed = 0.45f;  // m/s
  float release_height = 0.10f; // m: a contact always ends above this (hysteresis band)
  float release_cone = 1.2f;    // rad, half-angle of the upward release cone (about 69 deg)
  float release_speed = 0.50f;  // m/s: slower input velocities never release
  float max_stretch = 0.12f;    // m: a lock this far from the input point is dropped
  float blend_out = 0.20f;      // s, from lock to input after a release
  float min_air_time = 0.10f;   // s between a release and the next contact of that point
  float min_knee_bend = 0.0f;   // rad: 0 lets the leg straighten but never hyperextend
  float max_knee_bend = 2.6f;   // rad (149 deg)
  float soften = 1.0f;          // two-bone IK soften (two_bone_ik.h)
};

// What a contact point is doing, for HUDs, tests and the bake step.
struct ContactState {
  bool locked = false;
  float blend = 0.0f;        // 1 while locked, falling to 0 over blend_out after a release
  float air_time = 1e9f;     // s since the last release
  glm::vec3 lock{0.0f};      // world position of the lock (x and z are pinned)
  glm::vec3 offset{0.0f};    // horizontal target - input (frozen at the release, then faded)
  glm::vec3 previous{0.0f};  // input position last frame (world)
  bool has_previous = false;
};

class FootCleanup final : public PoseConstraint {
 public:
  static constexpr int kMaxLegs = 4;

  // `skeleton` must outlive the cleanup. Legs must name distinct joints of it, each a chain
  // (knee below hip, ankle below knee, toe below ankle). Errors name the leg and the problem.
  static Result<FootCleanup> create(const Skeleton& skeleton, std::span<const FootLeg> legs,
                                    const FootCleanupParams& params = {});
  // Legs found by joint names: every joint named like foot/ankle (case-insensitive) whose parent
  // is not one, its parent as knee and grandparent as hip, its first child named like toe (or
  // its only child) as toe. An error when none is found.
  static Result<std::vector<FootLeg>> find_legs(const Skeleton& skeleton);

  const char* name() const override { return "foot cleanup"; }
  void reset() override;
  FrameStatus apply(float dt, const Task& task, const RootState& root,
                    std::span<Transform> local_pose) override;

  const FootCleanupParams& params() const { return params_; }
  void set_params(const FootCleanupParams& params) { params_ = params; }
  int leg_count() const { return static_cast<int>(legs_.size()); }
  const FootLeg& leg(int i) const { return legs_[i]; }
  // Contact point state: point 0 is the ankle, 1 the toe.
  const ContactState& contact(int leg, int point) const { return state_[leg][point]; }
  // Rest-pose height of a contact point above the sole: the rest pose's lowest contact point, or
  // a root joint on the ground up to 10 cm below it.
  float rest_lift(int leg, int point) const { return rest_lift_[leg][point]; }
  // Whether the last apply's leg IK met its target (true when the leg was not constrained).
  bool reached(int leg) const { return reached_[leg]; }

 private:
  const Skeleton* skeleton_ = nullptr;
  FootCleanupParams params_;
  std::vector<FootLeg> legs_;
  std::array<std::array<float, 2>, kMaxLegs> rest_lift_{};  // ankle, toe rest height above sole
  std::vector<Transform> model_;
  std::array<std::array<ContactState, 2>, kMaxLegs> state_{};
  std::array<bool, kMaxLegs> reached_{};
};

// Whole-clip cleanup (bake or load time; allocates): plays `clip` frame by frame through a
// FootCleanup and returns the cleaned clip (same name, rate, root track and loop flag). The root
// of each frame is the clip's root track (the origin without root motion). With estimate_ground
// the floor is a plane fitted (least squares) through the contact points' slow samples (input
// speed under contact_speed, heights less their rest lift), moved to the 25th percentile of their
// heights above it and kept level when it tilts more than 5 degrees, so capture on a raised,
// sunken or slightly tilted floor (some CMU sessions: about 1 degree) is cleaned too; otherwise
// params.ground_height and ground_slope are used as given.
// A looping clip is played twice and the second pass kept, so that contacts spanning the loop
// point are cleaned in the first frames as well.
struct ClipCleanupStats {
  float ground_height = 0.0f;  // the floor used (height at the origin and slope)
  glm::vec2 ground_slope{0.0f};
  int contact_frames = 0;      // frames with a locked point (any leg)
  int unreached_frames = 0;    // frames where some leg could not reach its target
};
Result<Clip> foot_cleanup_clip(const Skeleton& skeleton, const Clip& clip,
                               std::span<const FootLeg> legs, FootCleanupParams params,
                               bool estimate_ground = true, ClipCleanupStats* stats = nullptr);

}  // namespace anima::constraints
