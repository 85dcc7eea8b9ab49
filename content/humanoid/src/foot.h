// Foot roll and foot swing: where a foot is when it rolls on the ground or flies between plants.
//
// A Plant is where a foot stands flat: its heel contact point on the ground and its yaw. On the
// ground the foot pitches about whichever point carries it (heel-to-toe roll): a negative pitch
// (toes up) pivots about the heel contact, a positive pitch (heel up) about the ball (the Toe joint,
// the toes' hinge) with the toes flat, and a positive toe pitch then tips the toes about their tip. The pivot point does
// not move, which is what keeps a planted foot from sliding. In the air a foot is a FootState:
// heel point, yaw, pitch and toe bend, swung between a toe-off and the next heel strike with C2
// continuity at both ends (the swing starts and ends with the rolling foot's own velocities).
#pragma once

#include <vector>

#include "curve.h"
#include "rig.h"

namespace anima::content {

struct Plant {
  glm::vec3 heel{0.0f};  // heel contact point when flat
  float yaw = 0.0f;
};

// The authoring description of a foot: heel contact point (world), yaw, pitch (+ = toes down /
// heel up) and toe bend (Toe joint about +X, negative lifts the toes).
struct FootState {
  glm::vec3 heel{0.0f};
  float yaw = 0.0f;
  float pitch = 0.0f;
  float toe_bend = 0.0f;
};

FootState operator+(const FootState& a, const FootState& b);
FootState operator-(const FootState& a, const FootState& b);
FootState operator*(float k, const FootState& a);

// A planted foot rolling with `pitch` and the toe segment tipped by `toe_pitch` (>= 0).
FootState foot_on_ground(const Plant& plant, float pitch, float toe_pitch = 0.0f);
// Foot joint pose of a state.
FootPose foot_pose(const FootState& state);

// How the swing foot travels, in swing time u in [0, 1].
struct SwingShape {
  std::vector<Key> heel_height;  // m above the landing plant's ground, interior keys only
  std::vector<Key> pitch_deg;    // interior keys only
  float toe_relax_u = 0.35f;     // toes straight again by then
  float arrive_u = 0.88f;        // heel over its landing point; then it only descends
  // Horizontal deceleration (m/s^2) the foot still has when it arrives: 0 eases it to rest; a
  // runner's foot comes in fast and stops at contact (an impact: the stance starts at rest).
  float landing_decel = 0.0f;
  // Holds the horizontal travel back in mid-swing (progress u - c u^3 (1 - u)^2, monotone for
  // c < 7), so that a fast gait's foot does not reach ahead early and wait there.
  float late_travel = 0.0f;
};

// A foot where a swing begins or ends: its state and first and second time derivatives.
struct FootMotion {
  FootState state;
  FootState velocity;
  FootState acceleration;
};

// State at swing time u between `from` (toe-off) and `to` (heel strike) for a swing lasting
// `duration` seconds; value, velocity and acceleration continue the rolling foot's at both ends.
FootState foot_swing(const FootMotion& from, const FootMotion& to, float duration,
                     const SwingShape& shape, float u);

}  // namespace anima::content
