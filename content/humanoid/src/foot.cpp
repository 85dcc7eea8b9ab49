#include "foot.h"

#include "anima/content/humanoid.h"
#include "authoring_math.h"

namespace anima::content {

FootState operator+(const FootState& a, const FootState& b) {
  return {a.heel + b.heel, a.yaw + b.yaw, a.pitch + b.pitch, a.toe_bend + b.toe_bend};
}
FootState operator-(const FootState& a, const FootState& b) {
  return {a.heel - b.heel, a.yaw - b.yaw, a.pitch - b.pitch, a.toe_bend - b.toe_bend};
}
FootState operator*(float k, const FootState& a) {
  return {k * a.heel, k * a.yaw, k * a.pitch, k * a.toe_bend};
}

FootState foot_on_ground(const Plant& plant, float pitch, float toe_pitch) {
  using namespace dims;
  // Plant-local frame: origin at the heel contact, foot along +Z, sole on y = 0. The ball rocker
  // turns about the Toe joint (the toes' hinge), the toe rocker about the toe tip's contact.
  const glm::vec3 ankle_flat(0.0f, kAnkleHeight, kHeelBack);
  const glm::vec3 ball(0.0f, kBallHeight, kHeelBack + kBallForward);
  const glm::vec3 tip(0.0f, 0.0f, kHeelBack + kBallForward + kToeLength);
  const glm::quat foot_rot = rot_x(pitch);
  glm::vec3 ankle;
  float toe_bend = 0.0f;
  if (pitch <= 0.0f) {
    ankle = foot_rot * ankle_flat;  // heel rocker
  } else {
    // Ball rocker; the toe segment either lies flat or tips about its tip.
    const float q = std::max(toe_pitch, 0.0f);
    const glm::vec3 ball_now = tip + rot_x(q) * (ball - tip);
    ankle = ball_now + foot_rot * (ankle_flat - ball);
    toe_bend = q - pitch;
  }
  FootState s;
  s.yaw = plant.yaw;
  s.pitch = pitch;
  s.toe_bend = toe_bend;
  const glm::quat yaw = rot_y(plant.yaw);
  const glm::vec3 ankle_world = plant.heel + yaw * ankle;
  s.heel = ankle_world + yaw * foot_rot * humanoid_heel_point();
  return s;
}

FootPose foot_pose(const FootState& state) {
  FootPose p;
  p.rotation = glm::normalize(rot_y(state.yaw) * rot_x(state.pitch));
  p.ankle = state.heel - p.rotation * humanoid_heel_point();
  p.toe_bend = state.toe_bend;
  return p;
}

FootState foot_swing(const FootMotion& from, const FootMotion& to, float duration,
                     const SwingShape& shape, float u) {
  FootState s;
  // Horizontal: a quintic Hermite from the toe-off position, velocity and acceleration to rest
  // over the landing point at arrive_u with the style's landing deceleration (0: the foot eases
  // into its heel strike, the shank's swing reversing smoothly as the knee travels on).
  const float arrive = shape.arrive_u;
  const float ha = (u - shape.late_travel * u * u * u * (1.0f - u) * (1.0f - u)) / arrive;
  if (ha >= 1.0f) {
    s.heel.x = to.state.heel.x;
    s.heel.z = to.state.heel.z;
  } else {
    const float span = duration * arrive;
    auto horizontal = [](const glm::vec3& v) { return glm::vec2(v.x, v.z); };
    const glm::vec2 travel = horizontal(to.state.heel) - horizontal(from.state.heel);
    const float distance = glm::length(travel);
    const glm::vec2 arrival_accel =
        distance > 1e-6f ? travel * (-shape.landing_decel / distance) : glm::vec2(0.0f);
    const glm::vec2 p = quintic_hermite(
        horizontal(from.state.heel), horizontal(from.velocity.heel) * span,
        horizontal(from.acceleration.heel) * (span * span), horizontal(to.state.heel),
        glm::vec2(0.0f), arrival_accel * (span * span), ha);
    s.heel.x = p.x;
    s.heel.z = p.y;
  }
  s.yaw = from.state.yaw + (to.state.yaw - from.state.yaw) * smootherstep(ha);

  // Vertical, pitch and toes: keyed curves whose end keys carry the rolling foot's own slopes and
  // accelerations.
  const float d2 = duration * duration;
  auto channel = [&](float a, float da, float dda, const std::vector<Key>& interior, float b,
                     float db, float ddb, float scale) {
    std::vector<Key> keys;
    keys.push_back({0.0f, a, da * duration, dda * d2});
    for (const Key& k : interior) keys.push_back({k.t, k.v * scale, k.slope, k.accel});
    keys.push_back({1.0f, b, db * duration, ddb * d2});
    return Curve(std::move(keys))(u);
  };
  std::vector<Key> height = shape.heel_height;
  for (Key& k : height) k.v += to.state.heel.y;
  s.heel.y = channel(from.state.heel.y, from.velocity.heel.y, from.acceleration.heel.y, height,
                     to.state.heel.y, to.velocity.heel.y, to.acceleration.heel.y, 1.0f);
  s.pitch = channel(from.state.pitch, from.velocity.pitch, from.acceleration.pitch,
                    shape.pitch_deg, to.state.pitch, to.velocity.pitch, to.acceleration.pitch,
                    deg(1.0f));
  s.toe_bend = channel(from.state.toe_bend, from.velocity.toe_bend, from.acceleration.toe_bend,
                       {{shape.toe_relax_u, 0.0f}}, to.state.toe_bend, to.velocity.toe_bend,
                       to.acceleration.toe_bend, 1.0f);
  return s;
}

}  // namespace anima::content
