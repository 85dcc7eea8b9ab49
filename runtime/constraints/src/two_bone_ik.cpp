#include "anima/constraints/two_bone_ik.h"

#include "rotation.h"

#include <algorithm>
#include <cmath>

namespace anima::constraints {
namespace {

constexpr float kPi = 3.14159265358979f;

bool finite3(const glm::vec3& v) { return std::isfinite(v.x + v.y + v.z); }
bool finite4(const glm::quat& q) { return std::isfinite(q.x + q.y + q.z + q.w); }

glm::quat weighted(const glm::quat& q, float w) {
  if (w >= 1.0f) return q;
  return glm::normalize(glm::slerp(glm::quat(1.0f, 0.0f, 0.0f, 0.0f), q, w));
}

}  // namespace

ANIMA_FLATTEN TwoBoneIKResult solve_two_bone_ik(const TwoBoneIKInput& in) {
  TwoBoneIKResult out;
  out.end_position = in.end.translation;
  if (!finite3(in.start.translation) || !finite3(in.mid.translation) ||
      !finite3(in.end.translation) || !finite3(in.target) || !finite3(in.pole) ||
      !finite3(in.mid_axis) || !finite4(in.start.rotation) || !finite4(in.mid.rotation) ||
      !std::isfinite(in.soften + in.twist_angle + in.min_bend + in.max_bend + in.tolerance)) {
    return out;
  }
  const float weight = std::isfinite(in.weight) ? std::clamp(in.weight, 0.0f, 1.0f) : 0.0f;
  const float min_bend = std::clamp(in.min_bend, 0.0f, kPi);
  const float max_bend = std::clamp(in.max_bend, min_bend, kPi);

  const glm::vec3 w = in.mid.translation - in.start.translation;  // upper bone
  const glm::vec3 v = in.end.translation - in.mid.translation;    // lower bone
  const float a2 = glm::dot(w, w), b2 = glm::dot(v, v);
  const float axis_len2 = glm::dot(in.mid_axis, in.mid_axis);
  const glm::vec3 to_target = in.target - in.start.translation;
  const float dt2 = glm::dot(to_target, to_target);
  const float qm2 = glm::dot(in.mid.rotation, in.mid.rotation);
  const float qs2 = glm::dot(in.start.rotation, in.start.rotation);
  if (a2 < 1e-12f || b2 < 1e-12f || axis_len2 < 1e-12f || dt2 < 1e-12f || qm2 < 1e-12f || qs2 < 1e-12f) {
    return out;
  }

  // The hinge in model space; the lower bone split along it and across it. Rotating by phi about
  // h gives |w + R(phi) v|^2 = a^2 + b^2 + 2 (A + B cos phi + C sin phi).
  const glm::quat q_mid = in.mid.rotation * (1.0f / std::sqrt(qm2));
  // Multiplying by reciprocals: without -ffast-math a vector divided by a scalar is three divisions.
  const glm::vec3 axis_local = in.mid_axis * (1.0f / std::sqrt(axis_len2));
  const glm::vec3 h = q_mid * axis_local;
  const glm::vec3 v_par = glm::dot(v, h) * h;
  const glm::vec3 v_perp = v - v_par;
  const glm::vec3 v_side = glm::cross(h, v_perp);  // v_perp turned a quarter about h
  const float A = glm::dot(w, v_par);
  const float B = glm::dot(w, v_perp);
  const float C = glm::dot(w, v_side);
  const float R2 = B * B + C * C;
  if (R2 < 1e-12f * a2 * b2) return out;  // the hinge cannot change the reach
  const float R = std::sqrt(R2), inv_R = 1.0f / R;
  // Straightest at phi0 = atan2(C, B); bend = phi - phi0. Half-angle sines and cosines throughout,
  // so the only transcendental calls are one acos (for `bend`) and, when used, exp and cos.
  const float base = a2 + b2 + 2.0f * A;
  const float cos_min = min_bend > 0.0f ? std::cos(min_bend) : 1.0f;
  const float cos_max = max_bend < kPi ? std::cos(max_bend) : -1.0f;
  const float d_max = std::sqrt(std::max(base + 2.0f * R * cos_min, 0.0f));
  const float d_min = std::sqrt(std::max(base + 2.0f * R * cos_max, 0.0f));

  const float dt = std::sqrt(dt2);
  float d = dt;
  const float soften = std::clamp(in.soften, 1e-3f, 1.0f);
  const float d_soft = soften * d_max;
  if (soften < 1.0f && d > d_soft) {
    const float span = d_max - d_soft;
    d = d_soft + span * (1.0f - std::exp(-(d - d_soft) / span));
  }
  d = std::clamp(d, d_min, d_max);
  const float cos_bend = std::clamp((d * d - base) * (0.5f * inv_R), cos_max, cos_min);
  // Half angles: phi0 in (-pi, pi], bend in [0, pi].
  const float cos_phi0 = B * inv_R;
  const float ch0 = std::sqrt(std::max(0.5f * (1.0f + cos_phi0), 0.0f));
  const float sh0 = std::copysign(std::sqrt(std::max(0.5f * (1.0f - cos_phi0), 0.0f)), C);
  const float chb = std::sqrt(std::max(0.5f * (1.0f + cos_bend), 0.0f));
  const float shb = std::sqrt(std::max(0.5f * (1.0f - cos_bend), 0.0f));
  const float c_half = ch0 * chb - sh0 * shb;  // cos(phi / 2)
  const float s_half = sh0 * chb + ch0 * shb;  // sin(phi / 2)

  // start -> end after the bend: v rotated by phi about h (Rodrigues, from the half angles).
  const float cos_phi = c_half * c_half - s_half * s_half, sin_phi = 2.0f * s_half * c_half;
  const glm::vec3 reach = w + v_par + cos_phi * v_perp + sin_phi * v_side;
  const float reach_len2 = glm::dot(reach, reach);
  const glm::vec3 t_hat = to_target * (1.0f / dt);
  const float reach_len = std::sqrt(reach_len2);
  glm::quat start_model(1.0f, 0.0f, 0.0f, 0.0f);
  if (reach_len2 > 1e-12f) start_model = rotation_between(reach, t_hat, reach_len);

  // Twist about start->target so the bend points toward the pole: the knee of a chain bending
  // about h points along t_hat x h; both it and the pole's part across t_hat are perpendicular to
  // t_hat, so the shortest rotation between them is about t_hat.
  const glm::vec3 pole_perp = in.pole - glm::dot(in.pole, t_hat) * t_hat;
  const glm::vec3 knee = glm::cross(t_hat, start_model * h);
  const float pole_len2 = glm::dot(pole_perp, pole_perp), knee_len2 = glm::dot(knee, knee);
  if (pole_len2 > 1e-12f && knee_len2 > 1e-12f) {
    start_model = rotation_about(t_hat, knee, pole_perp, std::sqrt(knee_len2 * pole_len2)) * start_model;
  }
  if (in.twist_angle != 0.0f) start_model = glm::angleAxis(in.twist_angle, t_hat) * start_model;

  const glm::quat q_start = in.start.rotation * (1.0f / std::sqrt(qs2));
  // A product of unit quaternions: unit to rounding (apply_two_bone_ik renormalises the joint).
  out.start_correction = weighted(glm::conjugate(q_start) * start_model * q_start, weight);
  out.mid_correction = weighted(
      glm::quat(c_half, s_half * axis_local.x, s_half * axis_local.y, s_half * axis_local.z), weight);
  // The swing takes the reach onto t_hat and the twists turn about t_hat: the end lands on it.
  out.end_position = in.start.translation + (reach_len2 > 1e-12f ? reach_len * t_hat : reach);
  out.bend = std::acos(cos_bend);
  const glm::vec3 miss = out.end_position - in.target;
  out.reached = glm::dot(miss, miss) <= in.tolerance * in.tolerance;
  out.valid = true;
  return out;
}

ANIMA_FLATTEN void apply_two_bone_ik(const TwoBoneIKResult& result, int start, int mid,
                       std::span<Transform> local_pose) {
  const int n = static_cast<int>(local_pose.size());
  if (start >= 0 && start < n) {
    local_pose[start].rotation = glm::normalize(local_pose[start].rotation * result.start_correction);
  }
  if (mid >= 0 && mid < n) {
    local_pose[mid].rotation = glm::normalize(local_pose[mid].rotation * result.mid_correction);
  }
}

}  // namespace anima::constraints
