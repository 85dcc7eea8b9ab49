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

FootState foot_swing(const FootState& from, const FootState& d_from, const FootState& to,
                     const FootState& d_to, float duration, const SwingShape& shape, float u) {
  FootState s;
  // Horizontal: a quintic Hermite from the toe-off velocity to rest over the landing point at
  // arrive_u, with zero acceleration at both ends, so the foot eases into its heel strike instead
  // of stopping hard (the shank's swing reverses smoothly as the knee travels on over it).
  const float arrive = shape.arrive_u;
  const float ha = u / arrive;
  if (ha >= 1.0f) {
    s.heel.x = to.heel.x;
    s.heel.z = to.heel.z;
  } else {
    const float span = duration * arrive;
    const glm::vec2 p0(from.heel.x, from.heel.z), p1(to.heel.x, to.heel.z);
    const glm::vec2 m0 = glm::vec2(d_from.heel.x, d_from.heel.z) * span;
    const float x = ha, x3 = x * x * x, x4 = x3 * x, x5 = x4 * x;
    const float h0 = 1.0f - 10.0f * x3 + 15.0f * x4 - 6.0f * x5;
    const float h1 = x - 6.0f * x3 + 8.0f * x4 - 3.0f * x5;
    const glm::vec2 p = h0 * p0 + h1 * m0 + (1.0f - h0) * p1;
    s.heel.x = p.x;
    s.heel.z = p.y;
  }
  s.yaw = from.yaw + (to.yaw - from.yaw) * smoothstep(ha);

  // Vertical, pitch and toes: keyed curves whose end keys carry the rolling foot's own slopes.
  auto channel = [&](float a, float da, const std::vector<Key>& interior, float b, float db,
                     float scale) {
    std::vector<Key> keys;
    keys.push_back({0.0f, a, da * duration});
    for (const Key& k : interior) keys.push_back({k.t, k.v * scale, k.slope});
    keys.push_back({1.0f, b, db * duration});
    return Curve(std::move(keys))(u);
  };
  std::vector<Key> height = shape.heel_height;
  for (Key& k : height) k.v += to.heel.y;
  s.heel.y = channel(from.heel.y, d_from.heel.y, height, to.heel.y, d_to.heel.y, 1.0f);
  s.pitch = channel(from.pitch, d_from.pitch, shape.pitch_deg, to.pitch, d_to.pitch, deg(1.0f));
  s.toe_bend = channel(from.toe_bend, d_from.toe_bend, {{shape.toe_relax_u, 0.0f}}, to.toe_bend,
                       d_to.toe_bend, 1.0f);
  return s;
}

}  // namespace anima::content
