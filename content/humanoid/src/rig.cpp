#include "rig.h"

#include <cmath>

#include "anima/content/humanoid.h"
#include "authoring_math.h"

namespace anima::content {
namespace {

struct WorldJoint {
  glm::vec3 p{0.0f};
  glm::quat q{1.0f, 0.0f, 0.0f, 0.0f};
};

WorldJoint child_of(const WorldJoint& parent, const glm::vec3& offset, const glm::quat& local) {
  return {parent.p + parent.q * offset, glm::normalize(parent.q * local)};
}

glm::quat relative(const glm::quat& from, const glm::quat& to) {
  glm::quat r = glm::normalize(glm::conjugate(from) * to);
  return r.w < 0.0f ? -r : r;
}

// Two-bone IK: the middle joint lies in the plane of root, target and pole, displaced toward the
// pole. Reach is softened past kSoftReach of the full length (an exponential approach to
// kMaxReach), so the chain straightens smoothly instead of popping.
struct TwoBone {
  glm::vec3 d1, d2;      // bone directions
  glm::vec3 dir, perp;   // root-to-target line and the in-plane perpendicular toward the pole
  float shortfall;       // m the end misses the target by
};

TwoBone solve_two_bone(const glm::vec3& root, const glm::vec3& target, float l1, float l2,
                       const glm::vec3& pole) {
  TwoBone out;
  const glm::vec3 line = target - root;
  const float d = glm::length(line);
  out.dir = d > 1e-6f ? line / d : glm::vec3(0, -1, 0);
  const float full = l1 + l2, soft = kSoftReach * full, hard = kMaxReach * full;
  float reach = d;
  if (d > soft) reach = soft + (hard - soft) * (1.0f - std::exp(-(d - soft) / (hard - soft)));
  reach = std::max(reach, std::fabs(l1 - l2) + 1e-4f);
  out.shortfall = std::fabs(d - reach);
  glm::vec3 perp = pole - out.dir * glm::dot(pole, out.dir);
  if (glm::dot(perp, perp) < 1e-10f) {
    perp = std::fabs(out.dir.z) < 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
    perp -= out.dir * glm::dot(perp, out.dir);
  }
  out.perp = glm::normalize(perp);
  const float c = std::clamp((l1 * l1 + reach * reach - l2 * l2) / (2.0f * l1 * reach), -1.0f, 1.0f);
  const float s = std::sqrt(std::max(0.0f, 1.0f - c * c));
  const glm::vec3 mid = root + l1 * (out.dir * c + out.perp * s);
  const glm::vec3 end = root + out.dir * reach;
  out.d1 = glm::normalize(mid - root);
  out.d2 = glm::normalize(end - mid);
  return out;
}

// Rotates v about a unit axis.
glm::vec3 rotate(const glm::vec3& v, const glm::vec3& axis, float angle) {
  return glm::angleAxis(angle, axis) * v;
}

struct SpineResult {
  WorldJoint root, hips, spine[3];
  glm::quat local_hips_rotation;
  glm::vec3 local_hips_translation;
  glm::quat spine_local[3];
};

SpineResult solve_spine(const Skeleton& skeleton, const BodyGoal& goal) {
  const auto rest = skeleton.rest_pose();
  SpineResult r;
  r.root = {goal.root_position, rot_y(goal.root_yaw)};
  r.hips = {goal.pelvis_position, glm::normalize(goal.pelvis_rotation)};
  r.local_hips_translation = glm::conjugate(r.root.q) * (r.hips.p - r.root.p);
  r.local_hips_rotation = relative(r.root.q, r.hips.q);
  // The spine shares the pelvis-to-chest rotation; fractions of one rotation compose exactly.
  const glm::quat rel = relative(r.hips.q, goal.chest_rotation);
  const float share[3] = {0.30f, 0.35f, 0.35f};
  WorldJoint parent = r.hips;
  for (int i = 0; i < 3; ++i) {
    r.spine_local[i] = quat_fraction(rel, share[i]);
    r.spine[i] = child_of(parent, rest[kSpine + i].translation, r.spine_local[i]);
    parent = r.spine[i];
  }
  return r;
}

}  // namespace

glm::vec3 rig_hip_position(const glm::vec3& pelvis_position, const glm::quat& pelvis_rotation,
                           int side) {
  return pelvis_position +
         pelvis_rotation * glm::vec3(side_sign(side) * dims::kHipWidth, -dims::kHipDrop, 0.0f);
}

Transform rig_chest_transform(const Skeleton& skeleton, const BodyGoal& goal) {
  const SpineResult s = solve_spine(skeleton, goal);
  Transform t;
  t.translation = s.spine[2].p;
  t.rotation = s.spine[2].q;
  return t;
}

RigReport rig_solve(const Skeleton& skeleton, const BodyGoal& goal, std::span<Transform> local) {
  RigReport report;
  const auto rest = skeleton.rest_pose();
  for (size_t j = 0; j < local.size(); ++j) local[j] = rest[j];
  auto off = [&](int j) { return rest[j].translation; };

  const SpineResult sp = solve_spine(skeleton, goal);
  local[kRoot].translation = sp.root.p;
  local[kRoot].rotation = sp.root.q;
  local[kHips].translation = sp.local_hips_translation;
  local[kHips].rotation = sp.local_hips_rotation;
  for (int i = 0; i < 3; ++i) local[kSpine + i].rotation = sp.spine_local[i];
  const WorldJoint& chest = sp.spine[2];

  // Neck and head share the chest-to-head rotation.
  const glm::quat head_rel = relative(chest.q, goal.head_rotation);
  local[kNeck].rotation = quat_fraction(head_rel, 0.4f);
  local[kHead].rotation = quat_fraction(head_rel, 0.6f);

  for (int side = 0; side < 2; ++side) {
    const float s = side_sign(side);
    const ArmGoal& arm = goal.arms[side];
    const int j0 = side == kLeft ? kLeftShoulder : kRightShoulder;
    const glm::quat clavicle = rot_y(-s * arm.protract) * rot_z(s * arm.raise);
    local[j0].rotation = clavicle;
    const WorldJoint shoulder = child_of(chest, off(j0), clavicle);
    const glm::vec3 joint = shoulder.p + shoulder.q * off(j0 + 1);
    const float l1 = glm::length(off(j0 + 2)), l2 = glm::length(off(j0 + 3));
    glm::vec3 d1, d2, hinge;
    if (!arm.ik) {
      // Hanging direction tilted out by the abduction, swung about the chest's lateral axis; the
      // hinge starts pointing outward so the elbow flexes the forearm forward.
      const ArmAngles& a = arm.angles;
      const glm::quat swing = rot_x(-a.swing);
      const glm::vec3 dl = swing * glm::vec3(s * std::sin(a.abduction), -std::cos(a.abduction), 0);
      glm::vec3 hl = swing * glm::vec3(s * std::cos(a.abduction), std::sin(a.abduction), 0);
      hl = rotate(hl, dl, s * a.twist);
      const glm::vec3 fl = rotate(dl, hl, -s * std::max(a.elbow, 0.0f));
      d1 = chest.q * dl;
      hinge = chest.q * hl;
      d2 = chest.q * fl;
    } else {
      const TwoBone tb = solve_two_bone(joint, arm.wrist, l1, l2, arm.elbow_direction);
      d1 = tb.d1;
      d2 = tb.d2;
      hinge = -s * glm::normalize(glm::cross(tb.perp, tb.dir));
      report.limb_shortfall[side] = tb.shortfall;
    }
    const glm::vec3 bone_axis(s, 0.0f, 0.0f), hinge_axis(0.0f, 1.0f, 0.0f);
    const glm::quat upper = rotation_from_axes(bone_axis, hinge_axis, d1, hinge);
    const glm::quat lower = rotation_from_axes(bone_axis, hinge_axis, d2, hinge);
    local[j0 + 1].rotation = relative(shoulder.q, upper);
    local[j0 + 2].rotation = relative(upper, lower);
    local[j0 + 3].rotation = glm::normalize(rot_x(arm.hand_roll) * rot_z(-s * arm.wrist_flex));
  }

  for (int side = 0; side < 2; ++side) {
    const LegGoal& leg = goal.legs[side];
    const int j0 = side == kLeft ? kLeftUpperLeg : kRightUpperLeg;
    const glm::vec3 hip = sp.hips.p + sp.hips.q * off(j0);
    const float l1 = glm::length(off(j0 + 1)), l2 = glm::length(off(j0 + 2));
    const TwoBone tb = solve_two_bone(hip, leg.foot.ankle, l1, l2, leg.knee_direction);
    report.limb_shortfall[2 + side] = tb.shortfall;
    // The knee hinge is the thigh's +X; with the pole in front the shin folds backward.
    const glm::vec3 hinge = glm::normalize(glm::cross(tb.perp, tb.dir));
    const glm::vec3 bone_axis(0.0f, -1.0f, 0.0f), hinge_axis(1.0f, 0.0f, 0.0f);
    const glm::quat thigh = rotation_from_axes(bone_axis, hinge_axis, tb.d1, hinge);
    const glm::quat shin = rotation_from_axes(bone_axis, hinge_axis, tb.d2, hinge);
    local[j0].rotation = relative(sp.hips.q, thigh);
    local[j0 + 1].rotation = relative(thigh, shin);
    local[j0 + 2].rotation = relative(shin, leg.foot.rotation);
    local[j0 + 3].rotation = rot_x(leg.foot.toe_bend);
  }
  return report;
}

}  // namespace anima::content
