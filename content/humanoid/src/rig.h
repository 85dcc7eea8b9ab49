// Rig: turns an animator's world-space intent for one frame (BodyGoal) into the humanoid's local
// joint transforms.
//
// The goal names what an animator poses: the travel frame on the ground, the pelvis, the chest and
// head orientations (the spine and neck share the difference: 30/35/35 % and 40/60 %), each arm
// either by angles (FK: swing, abduction, elbow) or by a wrist target (IK), and each leg by its
// foot (ankle position, foot orientation, toe bend). Limbs are solved with analytic two-bone IK:
// knees and elbows are pure hinges that only bend the anatomical way, and the reach is softened
// near full extension (kSoftReach) so a limb never snaps straight or hyperextends. rig_solve
// reports how far each IK limb fell short of its target so authoring code can keep targets
// reachable. Costs: O(joint count), no allocation.
#pragma once

#include <span>

#include "anima/core/skeleton.h"
#include "anima/core/transform.h"

namespace anima::content {

// Limb extension where the IK starts to soften, and the hard ceiling, as fractions of the limb's
// full length. Near full extension the hinge angle is very sensitive to the distance (d / L is
// about cos(flexion / 2)): 0.9985 is about 6 degrees of knee flexion, 0.99995 about 1 degree.
inline constexpr float kSoftReach = 0.9985f;
inline constexpr float kMaxReach = 0.99995f;

struct FootPose {
  glm::vec3 ankle{0.0f};   // Foot joint position, world
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // Foot joint orientation, world
  float toe_bend = 0.0f;   // Toe joint rotation about the foot's +X; negative lifts the toes
};

struct LegGoal {
  FootPose foot;
  glm::vec3 knee_direction{0.0f, 0.0f, 1.0f};  // where the knee points (world)
};

// Arm by angles, in the UpperChest frame (radians).
struct ArmAngles {
  float swing = 0.0f;      // shoulder flexion: positive moves the hand forward
  float abduction = 0.0f;  // away from the body in the frontal plane (0 = hanging)
  float twist = 0.0f;      // about the upper arm: positive turns the elbow outward-back
  float elbow = 0.0f;      // elbow flexion, >= 0
};

struct ArmGoal {
  bool ik = false;
  ArmAngles angles;                               // when !ik
  glm::vec3 wrist{0.0f};                          // when ik: Hand joint target, world
  glm::vec3 elbow_direction{0.0f, -1.0f, 0.0f};   // when ik: where the elbow points, world
  float raise = 0.0f;                             // clavicle elevation (shrug)
  float protract = 0.0f;                          // clavicle forward
  float wrist_flex = 0.0f;                        // palm toward the forearm
  float hand_roll = 0.0f;                         // about the forearm; + turns the palm down from
                                                  // the neutral (thumb-forward) hanging hand
};

struct BodyGoal {
  glm::vec3 root_position{0.0f};  // travel frame on the ground (y = 0)
  float root_yaw = 0.0f;
  glm::vec3 pelvis_position{0.0f, 1.0f, 0.0f};  // Hips joint, world
  glm::quat pelvis_rotation{1.0f, 0.0f, 0.0f, 0.0f};
  glm::quat chest_rotation{1.0f, 0.0f, 0.0f, 0.0f};  // UpperChest, world
  glm::quat head_rotation{1.0f, 0.0f, 0.0f, 0.0f};   // Head, world
  ArmGoal arms[2];  // kLeft, kRight
  LegGoal legs[2];
};

struct RigReport {
  float limb_shortfall[4] = {};  // m by which the IK missed: left arm, right arm, left leg, right leg
};

// `local` has humanoid_skeleton().joint_count() entries; translations come from the rest pose.
RigReport rig_solve(const Skeleton& skeleton, const BodyGoal& goal, std::span<Transform> local);

// World position of the hip joint of `side` for a given pelvis.
glm::vec3 rig_hip_position(const glm::vec3& pelvis_position, const glm::quat& pelvis_rotation,
                           int side);
// The UpperChest joint's world transform for a goal (the frame guard poses are authored in).
Transform rig_chest_transform(const Skeleton& skeleton, const BodyGoal& goal);

}  // namespace anima::content
