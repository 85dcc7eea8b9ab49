// idle: relaxed standing with breathing and a slow weight shift between the feet.
// jump: a standing jump forward: crouch with the arms swinging back, push off through the toes
// with the arms driving up, a ballistic flight with the legs tucked, toes-first landing absorbed
// into a crouch, recovery.
#include <cmath>
#include <utility>

#include "actions.h"
#include "authoring_math.h"
#include "curve.h"
#include "foot.h"

namespace anima::content {
namespace {

// ---- idle tunables ----
constexpr float kBreathPeriod_s = 3.0f;
constexpr float kShiftPeriod_s = kIdleDuration_s;
constexpr float kShift_m = 0.025f;       // pelvis travel toward each foot
constexpr float kStanceHalfWidth_m = 0.11f;
constexpr float kStandToeOut_deg = 8.0f;
constexpr float kStandPelvis_m = 0.996f;  // Hips height: knees soft, about 8 degrees

// ---- jump tunables ----
constexpr float kJumpRise_m = 0.30f;      // pelvis rise above its take-off height
constexpr float kJumpDistance_m = 0.35f;  // forward travel, feet plant to plant
constexpr float kTakeOff_s = 0.82f;
constexpr float kTakeOffPelvis_m = 1.06f;  // pelvis height as the toes leave the ground

Plant standing_plant(int side, float z = 0.0f) {
  Plant p;
  p.heel = glm::vec3(side_sign(side) * kStanceHalfWidth_m, 0.0f, z - dims::kHeelBack + 0.01f);
  p.yaw = side_sign(side) * deg(kStandToeOut_deg);
  return p;
}

void hanging_arms(BodyGoal& g, float swing, float elbow, float abduction = deg(8.0f)) {
  for (int side = 0; side < 2; ++side) {
    ArmGoal& a = g.arms[side];
    a.angles.swing = swing;
    a.angles.abduction = abduction;
    a.angles.elbow = elbow;
    a.wrist_flex = deg(8.0f);
  }
}

void plant_legs(BodyGoal& g, const FootState (&feet)[2]) {
  for (int side = 0; side < 2; ++side) {
    g.legs[side].foot = foot_pose(feet[side]);
    g.legs[side].knee_direction = forward_of(feet[side].yaw) + left_of(0.0f) * (0.1f * side_sign(side));
  }
}

}  // namespace

Clip clip_from_goals(const Skeleton& skeleton, std::string name, float duration, bool looping,
                     const std::function<BodyGoal(float)>& goal) {
  const int joints = skeleton.joint_count();
  const int frames = static_cast<int>(std::lround(duration * kFrameRate)) + 1;
  std::vector<Transform> data(static_cast<size_t>(frames) * joints);
  for (int f = 0; f < frames; ++f) {
    rig_solve(skeleton, goal(static_cast<float>(f) / kFrameRate),
              std::span<Transform>(data).subspan(static_cast<size_t>(f) * joints, joints));
  }
  return std::move(Clip::create(std::move(name), kFrameRate, joints, std::move(data), {}, looping))
      .value();
}

Clip author_idle(const Skeleton& skeleton) {
  return clip_from_goals(skeleton, "idle", kIdleDuration_s, true, [](float t) {
    const float shift = std::sin(2.0f * kPi * t / kShiftPeriod_s);  // + = weight on the left foot
    const float look = std::sin(2.0f * kPi * t / kShiftPeriod_s + 0.8f);
    const float breath = 0.5f - 0.5f * std::cos(2.0f * kPi * t / kBreathPeriod_s);  // 1 = inhaled
    BodyGoal g;
    // The loaded leg straightens a little, so the pelvis dips slightly while it is off-centre.
    g.pelvis_position = glm::vec3(kShift_m * shift, kStandPelvis_m - 0.004f * shift * shift + 0.002f * breath, -0.005f);
    g.pelvis_rotation = body_rotation(deg(3.0f), deg(2.0f) * look, deg(2.5f) * shift);
    g.chest_rotation = body_rotation(deg(2.0f - 1.8f * breath), -deg(1.0f) * look, -deg(1.8f) * shift);
    g.head_rotation = body_rotation(deg(-1.0f + 1.0f * breath), deg(7.0f) * look, -deg(0.8f) * shift);
    hanging_arms(g, deg(2.0f + 1.5f * look), deg(12.0f + 3.0f * breath), deg(8.0f + 1.5f * breath));
    for (ArmGoal& a : g.arms) a.raise = deg(1.5f) * breath;
    const FootState feet[2] = {foot_on_ground(standing_plant(kLeft), 0.0f),
                               foot_on_ground(standing_plant(kRight), 0.0f)};
    plant_legs(g, feet);
    return g;
  });
}

Clip author_jump(const Skeleton& skeleton) {
  const float v0 = std::sqrt(2.0f * kGravity * kJumpRise_m);  // take-off vertical speed
  const float flight = 2.0f * v0 / kGravity;
  const float t_land = kTakeOff_s + flight;
  const float z_off = 0.06f, z_land = z_off + kJumpDistance_m - 0.05f;
  const float vz = (z_land - z_off) / flight;

  // Keys: time (s) -> value. Pelvis height before take-off and after landing; flight is ballistic.
  const Curve pelvis_up({{0.20f, kStandPelvis_m}, {0.60f, 0.72f}, {kTakeOff_s, kTakeOffPelvis_m, v0}});
  const Curve pelvis_down({{t_land, kTakeOffPelvis_m, -v0}, {t_land + 0.25f, 0.80f},
                           {2.0f, kStandPelvis_m}});
  const Curve pelvis_z_up({{0.20f, 0.0f}, {0.60f, -0.06f}, {kTakeOff_s, z_off, vz}});
  const Curve pelvis_z_down({{t_land, z_land, vz}, {t_land + 0.25f, z_land - 0.02f},
                             {2.0f, kJumpDistance_m}});
  const Curve chest_pitch({{0.20f, 2.0f}, {0.60f, 32.0f}, {kTakeOff_s, 2.0f}, {1.05f, -4.0f},
                           {t_land, 6.0f}, {t_land + 0.25f, 26.0f}, {2.0f, 2.0f}});
  // The arms reach back during the crouch and swing through forward-up into the take-off.
  const Curve arm_swing({{0.15f, 3.0f}, {0.50f, -50.0f}, {kTakeOff_s, 100.0f}, {0.95f, 112.0f},
                         {t_land, 35.0f}, {t_land + 0.25f, 25.0f}, {2.05f, 3.0f}});
  const Curve elbow({{0.15f, 12.0f}, {0.60f, 20.0f}, {kTakeOff_s, 12.0f}, {t_land, 35.0f},
                     {t_land + 0.25f, 40.0f}, {2.05f, 12.0f}});
  // Feet on the ground: heels rise from 0.66 s, the toes tip just before take-off; after the
  // landing the toes, then the ball, then the heel come down.
  const Curve pitch_off({{0.64f, 0.0f}, {kTakeOff_s, 40.0f, 260.0f}});
  const Curve toe_off({{0.74f, 0.0f}, {kTakeOff_s, 15.0f, 190.0f}});
  const Curve pitch_on({{t_land, 32.0f, -250.0f}, {t_land + 0.14f, 0.0f}});
  const Curve toe_on({{t_land, 10.0f, -200.0f}, {t_land + 0.05f, 0.0f}});
  SwingShape tuck;
  tuck.heel_height = {{0.3f, 0.46f}, {0.55f, 0.56f}, {0.8f, 0.36f}};
  tuck.pitch_deg = {{0.3f, 30.0f}, {0.7f, 22.0f}};
  tuck.toe_relax_u = 0.35f;
  tuck.arrive_u = 0.85f;

  auto ground_foot = [&](int side, float t) {
    if (t <= kTakeOff_s) {
      return foot_on_ground(standing_plant(side), deg(pitch_off(t)), deg(toe_off(t)));
    }
    return foot_on_ground(standing_plant(side, kJumpDistance_m), deg(pitch_on(t)), deg(toe_on(t)));
  };
  auto foot = [&](int side, float t) {
    if (t <= kTakeOff_s || t >= t_land) return ground_foot(side, t);
    const float e = 1e-3f;
    const FootState a = ground_foot(side, kTakeOff_s);
    const FootState da = (1.0f / e) * (a - ground_foot(side, kTakeOff_s - e));
    const FootState b = ground_foot(side, t_land);
    const FootState db = (1.0f / e) * (ground_foot(side, t_land + e) - b);
    return foot_swing({a, da, {}}, {b, db, {}}, flight, tuck, (t - kTakeOff_s) / flight);
  };

  return clip_from_goals(skeleton, "jump", kJumpDuration_s, false, [=](float t) {
    BodyGoal g;
    g.root_position = glm::vec3(0.0f, 0.0f, kJumpDistance_m * smootherstep((t - 0.5f) / 1.2f));
    float y, z;
    if (t <= kTakeOff_s) {
      y = pelvis_up(t);
      z = pelvis_z_up(t);
    } else if (t < t_land) {
      const float tau = t - kTakeOff_s;
      y = kTakeOffPelvis_m + v0 * tau - 0.5f * kGravity * tau * tau;
      z = z_off + vz * tau;
    } else {
      y = pelvis_down(t);
      z = pelvis_z_down(t);
    }
    const float lean = deg(chest_pitch(t));
    g.pelvis_position = glm::vec3(0.0f, y, z);
    g.pelvis_rotation = body_rotation(0.55f * lean + deg(2.0f), 0.0f, 0.0f);
    g.chest_rotation = body_rotation(lean, 0.0f, 0.0f);
    g.head_rotation = body_rotation(-0.3f * lean, 0.0f, 0.0f);
    hanging_arms(g, deg(arm_swing(t)), deg(elbow(t)), deg(12.0f));
    const FootState feet[2] = {foot(kLeft, t), foot(kRight, t)};
    plant_legs(g, feet);
    return g;
  });
}

Result<Clip> author_action(const Skeleton& skeleton, std::string_view name) {
  if (name == "idle") return author_idle(skeleton);
  if (name == "jump") return author_jump(skeleton);
  return author_strike(skeleton, name);
}

}  // namespace anima::content
