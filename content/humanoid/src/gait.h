// Locomotion authoring: a gait style (the animator's table, gait_styles.cpp) walked along a path
// of constant speed and turn rate, as a world-space clip.
//
// How a frame is built: the path gives the travel frame (position, heading) at time t. Each foot
// follows its own schedule of plants (heel strike every cycle, the right foot half a cycle after
// the left), rolls heel-to-toe on its plant during stance and swings to the next plant. The
// pelvis rides the path with a keyed bob, lateral weight shift toward the stance foot, rotation
// and obliquity, lowered where needed so that no leg has to stretch past the rig's soft reach.
// The chest counter-rotates against the pelvis, the head keeps looking along the path, and the
// arms swing against the legs. A turn leans the body into it. Motion is periodic in the travel
// frame, so a clip of whole cycles loops seamlessly.
#pragma once

#include <string>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/skeleton.h"
#include "curve.h"
#include "foot.h"

namespace anima::content {

struct GaitStyle {
  // Timing (a cycle runs from a left heel strike to the next one).
  float cycle_s = 1.1f;
  float duty = 0.62f;  // fraction of the cycle each foot is on the ground
  float speed_mps = 1.3f;
  // Foot placement.
  float step_width_m = 0.12f;  // lateral distance between the heel lines
  float toe_out_deg = 6.0f;
  float heel_lead_m = 0.27f;  // heel ahead of the pelvis along the path at heel strike
  // Stance roll over stance time sigma in [0, 1]: foot pitch (deg, + = heel up) and the toe
  // segment's pitch about its tip (deg, >= 0).
  std::vector<Key> stance_pitch_deg;
  std::vector<Key> stance_toe_pitch_deg;
  SwingShape swing;
  // Pelvis. Height (m, Hips joint) keyed over one step: 0 = a heel strike, 1 = the next one.
  std::vector<Key> pelvis_height_m;
  float sway_m = 0.02f;      // lateral shift toward the stance foot
  float sway_lag = 0.0f;     // cycle fraction after a quarter cycle where the shift peaks
  float pelvis_yaw_deg = 5;  // transverse rotation: the swing-side hip travels forward
  float pelvis_roll_deg = 4; // obliquity: the swing-side hip drops
  float roll_lag = 0.0f;
  float pelvis_tilt_deg = 4; // anterior tilt
  // Torso and head.
  float chest_lean_deg = 3;
  float chest_counter_yaw_deg = 6;  // shoulders rotate against the hips
  float chest_roll_deg = 2;         // shoulders counter the pelvic obliquity
  float head_pitch_deg = 0;
  float head_look_ahead_s = 0.35f;  // in a turn the head leads the heading by this much time
  // Arms (UpperChest frame).
  float arm_swing_deg = 18;
  float arm_forward_deg = 4;  // swing centre
  float arm_lag = 0.03f;      // cycle fraction the arm swing trails the opposite leg
  float arm_abduction_deg = 9;
  float arm_twist_deg = 0;
  float elbow_deg = 18;        // flexion with the arm at its rearmost
  float elbow_swing_deg = 15;  // extra flexion at the arm's foremost
  float wrist_flex_deg = 5;
  float shoulder_raise_deg = 0;
  // Turning: share of the balanced lean atan(speed * turn_rate / g).
  float lean_factor = 0.6f;
};

const GaitStyle& walk_style();
const GaitStyle& run_style();

struct GaitRequest {
  std::string name;
  const GaitStyle* style = nullptr;
  float turn_rate = 0.0f;    // rad/s, positive turns left
  int cycles = 1;
  float start_phase = 0.0f;  // cycle phase at t = 0; 0.5 starts on a right heel strike
};

// World-space clip (no root track yet), 30 Hz, looping, cycles * cycle_s long.
Clip author_gait(const Skeleton& skeleton, const GaitRequest& request);

}  // namespace anima::content
