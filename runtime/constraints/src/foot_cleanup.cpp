#include "anima/constraints/foot_cleanup.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "anima/constraints/two_bone_ik.h"
#include "anima/core/pose.h"
#include "rotation.h"

namespace anima::constraints {
namespace {

bool name_has(const std::string& name, const char* word) {
  std::string lower(name);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower.find(word) != std::string::npos;
}
bool is_foot_name(const std::string& name) { return name_has(name, "foot") || name_has(name, "ankle"); }

bool is_ancestor(std::span<const int16_t> parents, int ancestor, int joint) {
  for (int j = joint; j >= 0; j = parents[j]) {
    if (j == ancestor) return true;
  }
  return false;
}

float smooth(float x) { return x * x * (3.0f - 2.0f * x); }

}  // namespace

Result<std::vector<FootLeg>> FootCleanup::find_legs(const Skeleton& skeleton) {
  const auto names = skeleton.names();
  const auto parents = skeleton.parents();
  std::vector<FootLeg> legs;
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    if (!is_foot_name(names[j]) || parents[j] < 0 || is_foot_name(names[parents[j]])) continue;
    FootLeg leg;
    leg.ankle = j;
    leg.knee = parents[j];
    leg.hip = parents[leg.knee];
    if (leg.hip < 0) continue;
    int children = 0, only = -1;
    for (int c = j + 1; c < skeleton.joint_count(); ++c) {
      if (parents[c] != j) continue;
      ++children;
      only = c;
      if (leg.toe < 0 && name_has(names[c], "toe")) leg.toe = c;
    }
    if (leg.toe < 0 && children == 1) leg.toe = only;
    legs.push_back(leg);
  }
  if (legs.empty()) return make_error("no joint named like a foot or an ankle below a knee and a hip");
  return legs;
}

Result<FootCleanup> FootCleanup::create(const Skeleton& skeleton, std::span<const FootLeg> legs,
                                        const FootCleanupParams& params) {
  const int n = skeleton.joint_count();
  if (legs.empty() || legs.size() > kMaxLegs) {
    return make_error("foot cleanup: expected 1 to " + std::to_string(kMaxLegs) + " legs, got " +
                      std::to_string(legs.size()));
  }
  const auto parents = skeleton.parents();
  std::vector<int> used;
  for (size_t i = 0; i < legs.size(); ++i) {
    const FootLeg& l = legs[i];
    const std::string which = "foot cleanup: leg " + std::to_string(i) + ": ";
    for (int j : {l.hip, l.knee, l.ankle}) {
      if (j < 0 || j >= n) return make_error(which + "joint index " + std::to_string(j) + " out of range");
    }
    if (l.toe >= n || l.toe < -1) return make_error(which + "toe index out of range");
    if (l.knee == l.hip || !is_ancestor(parents, l.hip, l.knee) || l.ankle == l.knee ||
        !is_ancestor(parents, l.knee, l.ankle) ||
        (l.toe >= 0 && (l.toe == l.ankle || !is_ancestor(parents, l.ankle, l.toe)))) {
      return make_error(which + "joints are not a hip -> knee -> ankle -> toe chain");
    }
    if (!std::isfinite(l.knee_axis.x + l.knee_axis.y + l.knee_axis.z)) {
      return make_error(which + "knee axis is not finite");
    }
    for (int j : {l.hip, l.knee, l.ankle, l.toe}) {
      if (j >= 0 && std::find(used.begin(), used.end(), j) != used.end()) {
        return make_error(which + "joint '" + skeleton.names()[j] + "' belongs to two legs");
      }
      if (j >= 0) used.push_back(j);
    }
  }
  FootCleanup c;
  c.skeleton_ = &skeleton;
  c.params_ = params;
  c.legs_.assign(legs.begin(), legs.end());
  c.model_.resize(n);
  // Rest heights above the sole (the lowest contact point of the rest pose) and derived knee axes.
  fk_transforms(skeleton, skeleton.rest_pose(), c.model_);
  float sole = c.model_[legs[0].ankle].translation.y;
  for (const FootLeg& l : legs) {
    sole = std::min(sole, c.model_[l.ankle].translation.y);
    if (l.toe >= 0) sole = std::min(sole, c.model_[l.toe].translation.y);
  }
  // A root joint on the ground just below the feet (authored rigs: "Root" at y = 0) marks the
  // floor itself: the toe joint then sits its own height above it.
  const float root_y = c.model_[0].translation.y;
  if (root_y <= sole && root_y > sole - 0.1f) sole = root_y;
  for (size_t i = 0; i < legs.size(); ++i) {
    FootLeg& l = c.legs_[i];
    c.rest_lift_[i][0] = c.model_[l.ankle].translation.y - sole;
    c.rest_lift_[i][1] = l.toe >= 0 ? c.model_[l.toe].translation.y - sole : 0.0f;
    if (glm::dot(l.knee_axis, l.knee_axis) < 1e-12f) {
      // The knee points along +Z: the hinge is forward x (hip -> ankle), in knee-local axes.
      const glm::vec3 down = safe_normalize(c.model_[l.ankle].translation - c.model_[l.hip].translation);
      glm::vec3 axis = safe_normalize(glm::cross(glm::vec3(0.0f, 0.0f, 1.0f), down));
      if (glm::dot(axis, axis) == 0.0f) axis = {1.0f, 0.0f, 0.0f};
      l.knee_axis = glm::inverse(c.model_[l.knee].rotation) * axis;
    }
    l.knee_axis = glm::normalize(l.knee_axis);
  }
  c.reset();
  return c;
}

void FootCleanup::reset() {
  for (auto& leg : state_) leg = {};
  reached_.fill(true);
}

ANIMA_FLATTEN FrameStatus FootCleanup::apply(float dt, const Task&, const RootState& root,
                                             std::span<Transform> local) {
  if (static_cast<int>(local.size()) != skeleton_->joint_count()) {
    return {FrameError::kSpanSize, "constraints", "foot cleanup: pose size differs from the skeleton"};
  }
  if (!std::isfinite(dt + root.position.x + root.position.y + root.yaw)) {
    return {FrameError::kNonFiniteInput, "constraints", "foot cleanup: non-finite dt or root"};
  }
  dt = std::clamp(dt, 0.0f, kMaxFrameStep);
  const FootCleanupParams& p = params_;
  fk_transforms(*skeleton_, local, model_);
  const glm::quat heading = quat_from_yaw(root.yaw);
  const glm::quat heading_inv = glm::conjugate(heading);
  const glm::vec3 origin(root.position.x, 0.0f, root.position.y);
  const float cos_cone = std::cos(std::clamp(p.release_cone, 0.0f, 3.14159265f));

  for (size_t i = 0; i < legs_.size(); ++i) {
    const FootLeg& leg = legs_[i];
    reached_[i] = true;
    const int joints[2] = {leg.ankle, leg.toe};
    const int points = leg.toe >= 0 ? 2 : 1;
    glm::vec3 input[2];
    bool started[2] = {false, false};
    for (int k = 0; k < points; ++k) {
      ContactState& s = state_[i][k];
      const glm::vec3 x = heading * model_[joints[k]].translation + origin;
      input[k] = x;
      const bool moving = s.has_previous && dt > 0.0f;
      const glm::vec3 v = moving ? (x - s.previous) / dt : glm::vec3(0.0f);
      const float speed = glm::length(v);
      const float height = x.y - p.ground_height - glm::dot(p.ground_slope, glm::vec2(x.x, x.z)) -
                           rest_lift_[i][k];
      if (s.locked) {
        const glm::vec2 drift(x.x - s.lock.x, x.z - s.lock.z);
        const bool lifts = speed > p.release_speed && v.y > speed * cos_cone;
        if (lifts || height > p.release_height || glm::dot(drift, drift) > p.max_stretch * p.max_stretch) {
          s.locked = false;
          s.air_time = 0.0f;
        }
      } else {
        s.air_time += dt;
        s.blend = p.blend_out > 0.0f ? std::max(0.0f, s.blend - dt / p.blend_out) : 0.0f;
        if (moving && height < p.contact_height && speed < p.contact_speed &&
            s.air_time >= p.min_air_time) {
          s.locked = true;
          started[k] = true;
        }
      }
      if (s.locked) s.blend = 1.0f;
      s.previous = x;
      s.has_previous = true;
    }
    // Targets: the input point moved horizontally by its offset (lock - input while locked,
    // frozen at the release and faded out over blend_out), so the height stays the input's and the
    // foot's roll onto the heel and off the toe is kept. A new lock is taken where the point is
    // shown this frame (carried by the other point's correction), so it lands without a jump.
    const auto flat = [](const glm::vec3& d) { return glm::vec3(d.x, 0.0f, d.z); };
    float w[2] = {0.0f, 0.0f};
    for (int k = 0; k < points; ++k) {
      ContactState& s = state_[i][k];
      if (s.locked) s.offset = started[k] ? glm::vec3(0.0f) : flat(s.lock - input[k]);
      w[k] = s.locked ? 1.0f : smooth(s.blend);
    }
    ContactState& sa = state_[i][0];
    glm::vec3 ankle_target = input[0] + w[0] * sa.offset;
    glm::vec3 toe_target(0.0f);
    if (points == 2) {
      ContactState& st = state_[i][1];
      if (started[1] && !started[0]) st.offset = ankle_target - input[0];
      toe_target = input[1] + w[1] * st.offset;
      // With the toe constrained the foot pivots about it: the input foot carried to the toe
      // target, turned toward the ankle's own target by the ankle's weight.
      const glm::vec3 carried = input[0] + (toe_target - input[1]);
      if (started[0] && !started[1]) sa.offset = carried - input[0];
      if (w[1] > 0.0f) {
        const glm::vec3 d0 = carried - toe_target, d1 = input[0] + sa.offset - toe_target;
        // The foot stays rigid (the input's toe-ankle distance), so the toe keeps its lock even
        // when the heel lifts before the ankle's lock lets go.
        const glm::vec3 dir = safe_normalize(d0 + w[0] * (d1 - d0));
        ankle_target = glm::dot(dir, dir) > 0.0f ? toe_target + glm::length(d0) * dir : carried;
      }
      if (started[1]) st.lock = input[1] + st.offset;
    }
    if (started[0]) sa.lock = input[0] + sa.offset;
    if (w[0] <= 0.0f && w[1] <= 0.0f) continue;

    const Transform& hip = model_[leg.hip];
    const Transform& knee = model_[leg.knee];
    const Transform& ankle = model_[leg.ankle];
    TwoBoneIKInput in;
    in.start = hip;
    in.mid = knee;
    in.end = ankle;
    in.target = heading_inv * (ankle_target - origin);
    in.min_bend = p.min_knee_bend;
    in.max_bend = p.max_knee_bend;
    in.soften = p.soften;
    // The hinge: the input's own bend plane when bent the configured way, else the configured axis.
    const glm::vec3 configured = knee.rotation * leg.knee_axis;
    const glm::vec3 u = knee.translation - hip.translation, l = ankle.translation - knee.translation;
    const glm::vec3 bend = glm::cross(u, l);
    const float sin_min = 0.0523f;  // sin(3 deg)
    if (glm::dot(bend, bend) > sin_min * sin_min * glm::dot(u, u) * glm::dot(l, l) &&
        glm::dot(bend, configured) > 0.0f) {
      in.mid_axis = glm::conjugate(knee.rotation) * glm::normalize(bend);
    } else {
      in.mid_axis = leg.knee_axis;
    }
    const TwoBoneIKResult r = solve_two_bone_ik(in);
    if (!r.valid) {
      reached_[i] = false;
      continue;
    }
    reached_[i] = r.reached;
    apply_two_bone_ik(r, leg.hip, leg.knee, local);

    // The knee's subtree turned by M in model space; give the foot back its input orientation,
    // then, while the toe is locked, turn it about the ankle so the toe meets its lock.
    const glm::quat m = hip.rotation * r.start_correction * glm::conjugate(hip.rotation) *
                        knee.rotation * r.mid_correction * glm::conjugate(knee.rotation);
    glm::quat foot_turn = glm::conjugate(m);
    if (points == 2 && w[1] > 0.0f) {
      const glm::vec3 toe_now = r.end_position + (model_[leg.toe].translation - ankle.translation);
      const glm::vec3 toe_goal = heading_inv * (toe_target - origin);
      const glm::vec3 from = safe_normalize(toe_now - r.end_position);
      const glm::vec3 to = safe_normalize(toe_goal - r.end_position);
      if (glm::dot(from, from) > 0.0f && glm::dot(to, to) > 0.0f) {
        foot_turn = foot_turn * rotation_between(from, to);
      }
    }
    local[leg.ankle].rotation = glm::normalize(
        local[leg.ankle].rotation * (glm::conjugate(ankle.rotation) * foot_turn * ankle.rotation));
  }
  return {};
}

}  // namespace anima::constraints

namespace anima::constraints {

Result<Clip> foot_cleanup_clip(const Skeleton& skeleton, const Clip& clip,
                               std::span<const FootLeg> legs, FootCleanupParams params,
                               bool estimate_ground, ClipCleanupStats* stats) {
  if (clip.joint_count() != skeleton.joint_count()) {
    return make_error("clip '" + clip.name() + "' does not match the skeleton");
  }
  auto made = FootCleanup::create(skeleton, legs, params);
  if (!made) return made.error();
  FootCleanup& cleanup = *made;
  const int n = skeleton.joint_count();
  const int frames = clip.frame_count();
  // The root of frame f of pass `pass` (a looping clip's second pass is its next cycle, which
  // clip_sample_root carries on by the loop's ground displacement).
  const auto root_at = [&](int pass, int f) {
    RootState r;
    if (clip.has_root_motion()) {
      const RootSample s = clip_sample_root(clip, (pass * (frames - 1) + f) / clip.sample_rate());
      r.position = s.position;
      r.yaw = s.yaw;
    }
    return r;
  };
  std::vector<Transform> model(n);
  if (estimate_ground && frames > 2) {
    // Slow samples of every contact point (world x, height less rest lift, z).
    std::vector<glm::vec3> slow;
    std::vector<glm::vec3> prev(2 * cleanup.leg_count());
    const float rate = clip.sample_rate();
    for (int f = 0; f < frames; ++f) {
      fk_transforms(skeleton, clip.frame(f), model);
      const RootState r = root_at(0, f);
      const glm::quat heading = quat_from_yaw(r.yaw);
      const glm::vec3 origin(r.position.x, 0.0f, r.position.y);
      for (int i = 0; i < cleanup.leg_count(); ++i) {
        const FootLeg& l = cleanup.leg(i);
        for (int k = 0; k < (l.toe >= 0 ? 2 : 1); ++k) {
          const glm::vec3 x = heading * model[k == 0 ? l.ankle : l.toe].translation + origin;
          glm::vec3& before = prev[2 * i + k];
          if (f > 0 && glm::length(x - before) * rate < params.contact_speed) {
            slow.emplace_back(x.x, x.y - cleanup.rest_lift(i, k), x.z);
          }
          before = x;
        }
      }
    }
    if (slow.size() >= 3) {
      // Least squares y = a + b x + c z, through centred coordinates.
      glm::dvec3 mean(0.0);
      for (const glm::vec3& q : slow) mean += glm::dvec3(q);
      mean /= static_cast<double>(slow.size());
      double sxx = 0, sxz = 0, szz = 0, sxy = 0, szy = 0;
      for (const glm::vec3& q : slow) {
        const glm::dvec3 d = glm::dvec3(q) - mean;
        sxx += d.x * d.x, sxz += d.x * d.z, szz += d.z * d.z, sxy += d.x * d.y, szy += d.z * d.y;
      }
      const double det = sxx * szz - sxz * sxz;
      glm::dvec2 slope(0.0);
      if (det > 1e-9 * (sxx + szz) * (sxx + szz) && det > 0.0) {
        slope = {(sxy * szz - szy * sxz) / det, (szy * sxx - sxy * sxz) / det};
      }
      if (glm::length(slope) > std::tan(5.0 * 3.14159265358979 / 180.0)) slope = glm::dvec2(0.0);
      std::vector<double> above(slow.size());
      for (size_t q = 0; q < slow.size(); ++q) {
        above[q] = slow[q].y - (slope.x * slow[q].x + slope.y * slow[q].z);
      }
      std::nth_element(above.begin(), above.begin() + above.size() / 4, above.end());
      params.ground_height = static_cast<float>(above[above.size() / 4]);
      params.ground_slope = glm::vec2(slope);
      cleanup.set_params(params);
    }
  }
  const float dt = 1.0f / clip.sample_rate();
  std::vector<Transform> out(clip.frames().begin(), clip.frames().end());
  ClipCleanupStats st;
  st.ground_height = params.ground_height;
  st.ground_slope = params.ground_slope;
  const Task task;
  const int passes = clip.looping() && frames > 1 ? 2 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    const bool keep = pass == passes - 1;
    for (int f = 0; f < frames; ++f) {
      // A loop's last frame repeats its first: the second pass continues from frame 1.
      if (pass > 0 && f == 0) continue;
      std::span<Transform> pose(out.data() + static_cast<size_t>(f) * n, n);
      std::copy(clip.frame(f).begin(), clip.frame(f).end(), model.begin());
      if (FrameStatus s = cleanup.apply(f == 0 ? 0.0f : dt, task, root_at(pass, f), model); !s) {
        return make_error("clip '" + clip.name() + "' frame " + std::to_string(f) + ": " + s.what);
      }
      if (!keep) continue;
      std::copy(model.begin(), model.end(), pose.begin());
      bool locked = false, unreached = false;
      for (int i = 0; i < cleanup.leg_count(); ++i) {
        locked = locked || cleanup.contact(i, 0).locked || cleanup.contact(i, 1).locked;
        unreached = unreached || !cleanup.reached(i);
      }
      st.contact_frames += locked;
      st.unreached_frames += unreached;
    }
  }
  if (passes == 2) {
    // Frame 0 is the loop's last frame one cycle on (the second pass ends there).
    std::copy(out.end() - n, out.end(), out.begin());
  }
  if (stats) *stats = st;
  return Clip::create(clip.name(), clip.sample_rate(), n, std::move(out),
                      std::vector<RootSample>(clip.root_track().begin(), clip.root_track().end()),
                      clip.looping());
}

}  // namespace anima::constraints
