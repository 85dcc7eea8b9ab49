// The doodle performer: queue, stage engine, root and COM placement, leg IK (performer.h).
#include "anima/doodle/performer.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <glm/gtx/quaternion.hpp>

#include "anima/constraints/two_bone_ik.h"

namespace anima::doodle {
namespace {

constexpr float kPi = 3.14159265358979f;

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = char(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

// 0 left, 1 right, -1 neither: "Left..."/"left_", "L..." followed by an upper-case letter, "..._l".
int side_of(std::string_view name) {
  const std::string l = lower(name);
  if (l.find("left") != std::string::npos) return 0;
  if (l.find("right") != std::string::npos) return 1;
  if (name.size() > 1 && (name[0] == 'L' || name[0] == 'l') && std::isupper(static_cast<unsigned char>(name[1]))) return 0;
  if (name.size() > 1 && (name[0] == 'R' || name[0] == 'r') && std::isupper(static_cast<unsigned char>(name[1]))) return 1;
  if (l.size() > 2 && (l.ends_with("_l") || l.ends_with(".l"))) return 0;
  if (l.size() > 2 && (l.ends_with("_r") || l.ends_with(".r"))) return 1;
  return -1;
}

int depth(const Skeleton& s, int j) {
  int d = 0;
  while (j > 0) j = s.parents()[size_t(j)], ++d;
  return d;
}

bool is_ancestor(const Skeleton& s, int a, int j) {
  while (j >= 0) {
    if (j == a) return true;
    j = s.parents()[size_t(j)];
  }
  return false;
}

// The shallowest joint per side whose name contains one of `words`.
void find_side(const Skeleton& s, std::initializer_list<const char*> words, int out[2]) {
  out[0] = out[1] = -1;
  for (int j = 0; j < s.joint_count(); ++j) {
    const std::string l = lower(s.names()[size_t(j)]);
    bool hit = false;
    for (const char* w : words) hit = hit || l.find(w) != std::string::npos;
    if (!hit) continue;
    const int side = side_of(s.names()[size_t(j)]);
    if (side < 0) continue;
    if (out[side] < 0 || depth(s, j) < depth(s, out[side])) out[side] = j;
  }
}

float hermite(float p0, float v0, float p1, float v1, float T, float t) {
  const float u = T > 1e-6f ? std::clamp(t / T, 0.0f, 1.0f) : 1.0f;
  const float u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * T * v0 + (-2 * u3 + 3 * u2) * p1 +
         (u3 - u2) * T * v1;
}

float smooth(float u) {
  u = std::clamp(u, 0.0f, 1.0f);
  return u * u * (3.0f - 2.0f * u);
}

}  // namespace

bool DoodleRig::find(const Skeleton& s, DoodleRig& rig, std::string& error) {
  rig = DoodleRig{};
  int feet[2];
  find_side(s, {"foot", "ankle"}, feet);
  for (int side = 0; side < 2; ++side) {
    const int f = feet[side];
    if (f < 0) {
      error = std::string("no ") + (side ? "right" : "left") + " foot or ankle joint";
      return false;
    }
    const int knee = s.parents()[size_t(f)];
    const int hip = knee > 0 ? s.parents()[size_t(knee)] : -1;
    if (knee <= 0 || hip <= 0) {
      error = "the foot '" + s.names()[size_t(f)] + "' has no knee and hip above it";
      return false;
    }
    rig.legs[side] = {hip, knee, f, -1};
    for (int j = f + 1; j < s.joint_count(); ++j)
      if (s.parents()[size_t(j)] == f) {
        rig.legs[side].toe = j;
        break;
      }
  }
  int a = rig.legs[0].hip;
  while (a >= 0 && !is_ancestor(s, a, rig.legs[1].hip)) a = s.parents()[size_t(a)];
  if (a < 0) {
    error = "the legs have no common ancestor";
    return false;
  }
  rig.pelvis = a;
  for (int j = 0; j < s.joint_count(); ++j)
    if (lower(s.names()[size_t(j)]).find("head") != std::string::npos && is_ancestor(s, a, j) &&
        (rig.head < 0 || depth(s, j) < depth(s, rig.head)))
      rig.head = j;
  if (rig.head >= 0) {
    // The path pelvis -> head: waist first, upper back two thirds up, neck the head's parent.
    int path[64], n = 0;
    for (int j = s.parents()[size_t(rig.head)]; j != a && j >= 0 && n < 64; j = s.parents()[size_t(j)]) path[n++] = j;
    if (n >= 1) rig.neck = path[0];
    if (n >= 2) rig.waist = path[n - 1];
    if (n >= 3) rig.upper_back = path[std::max(1, n / 3)];
  }
  int hands[2];
  find_side(s, {"hand", "wrist"}, hands);
  for (int side = 0; side < 2; ++side) {
    const int h = hands[side];
    if (h <= 0) continue;
    const int lo = s.parents()[size_t(h)];
    const int up = lo > 0 ? s.parents()[size_t(lo)] : -1;
    if (lo > 0 && up > 0) rig.arms[side] = {up, lo, h};
  }
  return true;
}

struct DoodlePerformer::Body {
  Pose key{};
  bool com_mode = false;
  glm::vec2 com{0.0f};  // sketch coordinates, when com_mode
  float pelvis_x = 0.0f, pelvis_y = 0.0f;
  float pitch = 0.0f, twist = 0.0f, spin = 0.0f;
  bool ik[2] = {true, true};
  float ik_weight[2] = {1.0f, 1.0f};
  glm::vec2 ankle[2]{};  // targets: sketch x, height
  float foot_pitch[2] = {0.0f, 0.0f};
  float hand_weight = 0.0f;  // handspring support: hands planted at hand_x (sketch x)
  float hand_x = 0.0f;
};

DoodlePerformer::DoodlePerformer(const Skeleton& skeleton, const DoodleRig& rig,
                                 const DoodleParams& params)
    : skel_(&skeleton), rig_(rig), p_(params), recognizer_(params.recognizer) {
  const size_t n = size_t(skeleton.joint_count());
  model_.resize(n);
  rest_model_.resize(n);
  rest_model_rot_.resize(n);
  fk_transforms(skeleton, skeleton.rest_pose(), rest_model_);
  // The ground: the lowest rest joint when it lies below the model origin, else the origin (the
  // humanoid's soles are at y = 0, its lowest joint, the toe, 2.5 cm above).
  float ground = 0.0f;
  body_.assign(n, 0);
  for (size_t j = 0; j < n; ++j) {
    rest_model_rot_[j] = rest_model_[j].rotation;
    ground = std::min(ground, rest_model_[j].translation.y);
    // Bones of the body: below the pelvis (a ground-level root joint is no body part).
    const int parent = skeleton.parents()[j];
    body_[j] = parent >= 0 && is_ancestor(skeleton, rig.pelvis, parent) ? 1 : 0;
  }
  const auto pos = [&](int j) { return rest_model_[size_t(j)].translation; };
  // The soles: the lowest joint is a toe or a foot; heights are measured from there.
  const glm::vec3 l = pos(rig.legs[0].hip), r = pos(rig.legs[1].hip);
  glm::vec3 lat = l - r;
  lat.y = 0.0f;
  lateral_ = glm::length(lat) > 1e-6f ? glm::normalize(lat) : glm::vec3(1, 0, 0);
  forward_ = glm::normalize(glm::cross(lateral_, up_));
  leg_length_ = glm::length(pos(rig.legs[0].knee) - pos(rig.legs[0].hip)) +
                glm::length(pos(rig.legs[0].ankle) - pos(rig.legs[0].knee));
  ankle_height_ = pos(rig.legs[0].ankle).y - ground;
  hip_height_ = pos(rig.pelvis).y - ground;
  if (rig.legs[0].toe >= 0) toe_forward_ = std::max(0.03f, glm::dot(pos(rig.legs[0].toe) - pos(rig.legs[0].ankle), forward_));
  root_offset_ = pos(rig.pelvis) - skeleton.rest_pose()[0].translation;
  for (int s = 0; s < 2; ++s) hip_offset_[s] = pos(rig.legs[s].hip) - pos(rig.pelvis);
  com_height_ = com_of(rest_model_).y - ground;
  if (p_.recognizer.leg_length <= 0.0f) p_.recognizer.leg_length = pos(rig.legs[0].hip).y - ground;
  recognizer_ = Recognizer(p_.recognizer);
  start_times_.assign(size_t(p_.recognizer.max_gestures), -1.0f);
  for (int m = 0; m <= int(Motion::kUnknown); ++m) (void)stage_table(Motion(m));  // build now
  reset();
  // The standing COM height: the neutral pose's (arms down), not the rest pose's.
  std::vector<Transform> scratch(n);
  Body b;
  evaluate(b);
  build_pose(b, scratch);
  com_height_ = com_.y;
  reset();
}

void DoodlePerformer::reset() {
  recognizer_.reset();
  std::fill(start_times_.begin(), start_times_.end(), -1.0f);
  clock_ = paused_ = 0.0f;
  next_ = 0;
  current_ = -1;
  stage_count_ = 0;
  Pose neutral = stage_table(Motion::kStand)[0].key;
  pose_ = neutral;
  const float half = 0.5f * p_.foot_spacing;
  foot_[0] = foot_start_[0] = foot_end_[0] = half;
  foot_[1] = foot_start_[1] = foot_end_[1] = -half;
  contact_[0] = contact_[1] = true;
  swing_ = 1;
  pelvis_x_ = prev_anchor_ = 0.0f;
  pelvis_y_ = hip_height_;
  origin_x_ = 0.0f;
  have_origin_ = false;
  com_ = {0.0f, com_height_};
  flip_turns_ = 0.0f;
}

float DoodlePerformer::started_at(int gesture) const {
  return gesture >= 0 && size_t(gesture) < start_times_.size() ? start_times_[size_t(gesture)] : -1.0f;
}

glm::vec3 DoodlePerformer::com_of(std::span<const Transform> model) const {
  glm::vec3 sum(0.0f);
  float w = 0.0f;
  for (int j = 1; j < skel_->joint_count(); ++j) {
    if (!body_[size_t(j)]) continue;
    const int p = skel_->parents()[size_t(j)];
    const glm::vec3 a = model[size_t(p)].translation, b = model[size_t(j)].translation;
    const float len = glm::length(b - a);
    sum += 0.5f * (a + b) * len;
    w += len;
  }
  return w > 0.0f ? sum / w : model[0].translation;
}

void DoodlePerformer::begin(int gi) {
  const Gesture& g = recognizer_.gestures()[size_t(gi)];
  if (!have_origin_) {
    origin_x_ = g.start.x;
    have_origin_ = true;
  }
  current_ = gi;
  seg_start_ = p_.replay ? std::max(clock_, g.t0) : clock_;
  start_times_[size_t(gi)] = seg_start_;
  const float total = std::max(0.05f, g.duration());
  float ascent = std::clamp(g.ascent(), 0.02f, total - 0.02f);
  if (g.motion == Motion::kShuffleTwoFeet || g.motion == Motion::kSkate) ascent = 0.5f * total;
  const float descent = total - ascent;
  const std::span<const Stage> stages = stage_table(g.motion);
  stage_count_ = int(std::min(stages.size(), stage_end_.size()));
  keys_[0] = pose_;
  const float S = g.start.x - origin_x_, E = g.end.x - origin_x_;
  const float dir = E >= S ? 1.0f : -1.0f;
  // The lead leg: the back foot swings (steps, slides); the front foot leads jumps and hops.
  const int back = dir * (foot_[0] - foot_[1]) < 0.0f ? 0 : (dir * (foot_[0] - foot_[1]) > 0.0f ? 1 : 1 - swing_);
  const bool airborne = stages[0].phase == Phase::kTakeoff;
  swing_ = airborne ? 1 - back : back;
  float t = 0.0f;
  t_takeoff_ = t_touch_ = 0.0f;
  for (int k = 0; k < stage_count_; ++k) {
    const Stage& st = stages[size_t(k)];
    const float base = st.base == Base::kTotal ? total : st.base == Base::kAscent ? ascent : descent;
    t += st.fraction * base;
    stage_end_[size_t(k)] = t;
    phases_[size_t(k)] = st.phase;
    Pose key = st.key;
    if (swing_ == 1) {  // the table's "L" is the lead leg: mirror for the right leg
      for (int c = 0; c < 3; ++c) std::swap(key[size_t(kHipL + c)], key[size_t(kHipR + c)]);
      std::swap(key[kArmL], key[kArmR]);
      std::swap(key[kElbowL], key[kElbowR]);
    }
    keys_[size_t(k + 1)] = key;
    if (st.phase == Phase::kTakeoff) t_takeoff_ = t;
    if (st.phase == Phase::kFlight) t_touch_ = t;
  }
  for (int k = 0; k < stage_count_; ++k) stage_end_[size_t(k)] *= total / std::max(t, 1e-6f);
  seg_len_ = total;
  t_apex_ = std::clamp(ascent, t_takeoff_ + 0.01f, std::max(t_takeoff_ + 0.01f, t_touch_ - 0.01f));
  for (int s = 0; s < 2; ++s) foot_start_[s] = foot_end_[s] = foot_[s];
  const float half = 0.5f * p_.foot_spacing;
  switch (g.motion) {
    case Motion::kInPlaceStomp:
      break;
    case Motion::kShuffleTwoFeet:
    case Motion::kSkate:
      foot_end_[0] = foot_start_[0] + (E - S);
      foot_end_[1] = foot_start_[1] + (E - S);
      break;
    case Motion::kHop:
      foot_end_[swing_] = E;
      foot_end_[1 - swing_] = E - dir * 0.15f * leg_length_;
      break;
    case Motion::kStand: {
      const float mid = 0.5f * (foot_[0] + foot_[1]);
      foot_end_[0] = mid + half;
      foot_end_[1] = mid - half;
      break;
    }
    default:
      if (airborne) {
        const bool together = g.motion != Motion::kLeap;
        foot_end_[swing_] = E;
        foot_end_[1 - swing_] = together ? E - dir * p_.foot_spacing : E - dir * 0.3f * leg_length_;
      } else {
        foot_end_[swing_] = E;
      }
  }
  // Flight: parabolas through takeoff, apex and touchdown (sketch coordinates).
  seg_com0_ = com_;
  if (airborne) {
    const float x0 = 0.5f * (foot_start_[0] + foot_start_[1]);
    const float x1 = 0.5f * (foot_end_[0] + foot_end_[1]);
    takeoff_pos_ = {x0 + dir * 0.05f * leg_length_, com_height_ + 0.02f};
    touch_pos_ = {x1 - dir * 0.03f * leg_length_, com_height_ - 0.03f};
    const float ax = g.motion == Motion::kHop ? 0.5f * (x0 + x1) : std::clamp(g.apex.x - origin_x_, std::min(x0, x1), std::max(x0, x1));
    apex_ = {ax, std::max(g.height + g.apex_offset, std::max(takeoff_pos_.y, touch_pos_.y) + 0.05f)};
    if (g.motion == Motion::kHop) apex_.y = std::max(takeoff_pos_.y + 0.08f, com_height_ + 0.5f * g.height);
    const float up = std::max(0.02f, t_apex_ - t_takeoff_), down = std::max(0.02f, t_touch_ - t_apex_);
    takeoff_vel_ = {(apex_.x - takeoff_pos_.x) / up, 2.0f * (apex_.y - takeoff_pos_.y) / up};
    touch_vel_ = {(touch_pos_.x - apex_.x) / down, -2.0f * (apex_.y - touch_pos_.y) / down};
  }
  float turns = 0.0f;
  switch (g.motion) {
    case Motion::kFrontFlip: turns = float(std::max(1, g.rotations)); break;
    case Motion::kBackFlip: turns = -float(std::max(1, g.rotations)); break;
    case Motion::kFrontLayout:
    case Motion::kFlipTwist:
    case Motion::kHandspring: turns = 1.0f; break;
    default: break;
  }
  flip_turns_ = turns * dir;  // travelling backwards mirrors the rotation
}

void DoodlePerformer::evaluate(Body& b) {
  const Gesture* g = current_ >= 0 ? &recognizer_.gestures()[size_t(current_)] : nullptr;
  const float u = std::clamp(clock_ - seg_start_, 0.0f, seg_len_);
  // Keyframes: Catmull-Rom over the stage times (finite-difference tangents, zero at the ends).
  int k = 0;
  if (g) {
    while (k + 1 < stage_count_ && u >= stage_end_[size_t(k)]) ++k;
    const float ta = k == 0 ? 0.0f : stage_end_[size_t(k - 1)], tb = stage_end_[size_t(k)];
    const float T = std::max(1e-4f, tb - ta);
    const Pose& A = keys_[size_t(k)];
    const Pose& Bk = keys_[size_t(k + 1)];
    const float tp = k == 0 ? ta : (k == 1 ? 0.0f : stage_end_[size_t(k - 2)]);
    for (int c = 0; c < kKeyCount; ++c) {
      const float va = k == 0 ? 0.0f
                              : (Bk[size_t(c)] - keys_[size_t(k - 1)][size_t(c)]) / std::max(1e-4f, tb - tp);
      const float vb = k + 1 >= stage_count_ ? 0.0f
                                              : (keys_[size_t(k + 2)][size_t(c)] - A[size_t(c)]) /
                                                    std::max(1e-4f, stage_end_[size_t(k + 1)] - ta);
      b.key[size_t(c)] = hermite(A[size_t(c)], va, Bk[size_t(c)], vb, T, u - ta);
    }
  } else {
    b.key = pose_;
  }
  const Phase phase = g ? phases_[size_t(k)] : Phase::kStance;
  const float L = leg_length_;
  for (int s = 0; s < 2; ++s) {
    b.ik[s] = true;
    b.ankle[s] = {foot_[s], ankle_height_};
    b.foot_pitch[s] = b.key[size_t(s == 0 ? kAnkleL : kAnkleR)];
  }
  b.com_mode = false;
  b.pitch = b.twist = b.spin = 0.0f;
  const int lead = swing_;
  const int other = 1 - swing_;
  auto toe_lift = [&](float pitch) {
    // Ankle height for a foot pitched `pitch` about its ball (tip-toe) or its heel.
    return pitch > 0.0f ? ankle_height_ + toe_forward_ * std::sin(pitch) : ankle_height_;
  };
  auto ground_step = [&](float h_scale, bool slide) {
    // The step window: every kStep / kSlide stage.
    float w0 = 0.0f, w1 = seg_len_;
    for (int i = 0; i < stage_count_; ++i)
      if (phases_[size_t(i)] == Phase::kStance) {
        w1 = i == 0 ? seg_len_ : stage_end_[size_t(i - 1)];
        break;
      }
    const float s = std::clamp((u - w0) / std::max(1e-4f, w1 - w0), 0.0f, 1.0f);
    const float a = g ? std::clamp(g->apex_ratio, 0.1f, 0.9f) : 0.5f;
    const float warped = s < a ? 0.5f * s / a : 0.5f + 0.5f * (s - a) / (1.0f - a);
    const float height = std::min(p_.max_swing_height, p_.swing_height * (g ? g->height : 0.0f)) * h_scale;
    const float sm = smooth(s);
    if (g && (g->motion == Motion::kShuffleTwoFeet || g->motion == Motion::kSkate)) {
      for (int f = 0; f < 2; ++f) foot_[f] = glm::mix(foot_start_[f], foot_end_[f], sm);
    } else {
      foot_[lead] = glm::mix(foot_start_[lead], foot_end_[lead], sm);
    }
    contact_[lead] = slide || s <= 0.0f || s >= 1.0f;
    contact_[other] = true;
    for (int f = 0; f < 2; ++f) b.ankle[f] = {foot_[f], toe_lift(std::max(0.0f, b.foot_pitch[f]))};
    if (!slide) b.ankle[lead].y += height * std::sin(kPi * warped);
  };
  const Motion m = g ? g->motion : Motion::kStand;
  if (phase != Phase::kFlight && phase != Phase::kStep) {
    for (int s = 0; s < 2; ++s) b.foot_pitch[s] = std::max(0.0f, b.foot_pitch[s]);  // planted
  }
  switch (phase) {
    case Phase::kStance:
      for (int f = 0; f < 2; ++f) {
        foot_[f] = foot_end_[f];
        contact_[f] = true;
        b.ankle[f] = {foot_[f], toe_lift(std::max(0.0f, b.foot_pitch[f]))};
      }
      break;
    case Phase::kStep:
      ground_step(m == Motion::kStompWalk ? 1.3f : m == Motion::kShuffleOneFoot ? 0.35f : 1.0f, false);
      break;
    case Phase::kSlide:
      ground_step(0.0f, true);
      break;
    case Phase::kTakeoff: {
      for (int f = 0; f < 2; ++f) {
        foot_[f] = foot_start_[f];
        contact_[f] = true;
        b.ankle[f] = {foot_[f], toe_lift(std::max(0.0f, b.foot_pitch[f]))};
      }
      b.com_mode = true;
      // Into the ascent parabola's position and velocity at takeoff, through a crouch that
      // starts and ends with zero vertical speed (sin^2).
      const float x = std::clamp(u / std::max(1e-4f, t_takeoff_), 0.0f, 1.0f);
      const float dip = std::sin(kPi * x);
      b.com.x = hermite(seg_com0_.x, 0.0f, takeoff_pos_.x, takeoff_vel_.x, t_takeoff_, u);
      b.com.y = hermite(seg_com0_.y, 0.0f, takeoff_pos_.y, takeoff_vel_.y, t_takeoff_, u) -
                keys_[1][kCrouch] * L * dip * dip;
      break;
    }
    case Phase::kFlight: {
      contact_[0] = contact_[1] = false;
      b.com_mode = true;
      if (u < t_apex_) {
        const float tau = (u - t_takeoff_) / std::max(1e-4f, t_apex_ - t_takeoff_);
        b.com = {glm::mix(takeoff_pos_.x, apex_.x, tau),
                 apex_.y - (apex_.y - takeoff_pos_.y) * (1.0f - tau) * (1.0f - tau)};
      } else {
        const float tau = (u - t_apex_) / std::max(1e-4f, t_touch_ - t_apex_);
        b.com = {glm::mix(apex_.x, touch_pos_.x, tau), apex_.y - (apex_.y - touch_pos_.y) * tau * tau};
      }
      // The feet leave the ground gradually after takeoff and reach for the landing spots before
      // touchdown (IK weight blends), so contact phases join the keyframed flight without a snap.
      const float leave = 1.0f - smooth((u - t_takeoff_) / std::max(1e-4f, 0.3f * (t_apex_ - t_takeoff_)));
      const float reach_w = smooth((u - t_touch_) / std::max(1e-4f, 0.35f * (t_touch_ - t_apex_)) + 1.0f);
      for (int f = 0; f < 2; ++f) {
        const bool late = u >= t_apex_;
        b.ik_weight[f] = late ? reach_w : leave;
        b.ik[f] = b.ik_weight[f] > 0.0f;
        foot_[f] = late ? foot_end_[f] : foot_start_[f];
        b.ankle[f] = {foot_[f], ankle_height_};
      }
      break;
    }
    case Phase::kLanding: {
      for (int f = 0; f < 2; ++f) {
        foot_[f] = foot_end_[f];
        contact_[f] = true;
        b.ankle[f] = {foot_[f], toe_lift(std::max(0.0f, b.foot_pitch[f]))};
      }
      b.com_mode = true;
      const float mid = 0.5f * (foot_end_[0] + foot_end_[1]);
      const float T = seg_len_ - t_touch_;
      b.com.x = hermite(touch_pos_.x, touch_vel_.x, mid, 0.0f, T, u - t_touch_);
      const float dip = std::sin(kPi * std::clamp((u - t_touch_) / std::max(1e-4f, T), 0.0f, 1.0f));
      b.com.y = hermite(touch_pos_.y, touch_vel_.y, com_height_, 0.0f, T, u - t_touch_) -
                keys_[1][kCrouch] * L * dip * dip;
      break;
    }
  }
  // Flips, twists, spins: the body turns about the COM over the flight (and the landing's start).
  if (g && phase == Phase::kFlight) {
    // The turn starts once the feet are off the ground and completes just before touchdown, so
    // the landing starts upright.
    const float flight = std::max(1e-4f, t_touch_ - t_takeoff_);
    const float f = smooth((u - t_takeoff_ - 0.12f * flight) / (0.78f * flight));
    b.pitch = 2.0f * kPi * flip_turns_ * f;
    if (m == Motion::kFlipTwist) b.twist = 2.0f * kPi * f;
    if (m == Motion::kButterfly) {
      b.pitch = 1.2f * std::sin(kPi * f);
      b.spin = 2.0f * kPi * f;
    }
    if (m == Motion::kHandspring) {
      // The turn lingers upside down (30% of its mean rate there), where the hands support the
      // body: fully within about 40 degrees of upside down, fading out by 70.
      const float g = f + 0.7f * std::sin(2.0f * kPi * f) / (2.0f * kPi);
      b.pitch = 2.0f * kPi * flip_turns_ * g;
      const float off = std::fabs(std::fabs(b.pitch) - kPi) / (70.0f * kPi / 180.0f);
      if (rig_.arms[0].hand >= 0) b.hand_weight = smooth(2.5f * (1.0f - off));
      b.hand_x = apex_.x;
    }
  }
  if (!b.com_mode) {
    // The root halfway between the feet; as high as the stance allows.
    b.pelvis_x = 0.5f * (foot_[0] + foot_[1]);
    float y = hip_height_ - b.key[kCrouch] * L;
    const float reach = 0.995f * L;
    for (int f = 0; f < 2; ++f) {
      if (!b.ik[f]) continue;
      const float dz = b.ankle[f].x - (b.pelvis_x + glm::dot(hip_offset_[f], forward_));
      const float limit = b.ankle[f].y + std::sqrt(std::max(0.0f, reach * reach - dz * dz)) -
                          hip_offset_[f].y;
      y = std::min(y, limit);
    }
    b.pelvis_y = y;
  }
}

void DoodlePerformer::build_pose(const Body& b, std::span<Transform> local) {
  const std::span<const Transform> rest = skel_->rest_pose();
  std::copy(rest.begin(), rest.end(), local.begin());
  auto apply = [&](int j, const glm::quat& d) {
    if (j < 0) return;
    const glm::quat& rm = rest_model_rot_[size_t(j)];
    local[size_t(j)].rotation = glm::normalize(rest[size_t(j)].rotation * (glm::inverse(rm) * d * rm));
  };
  auto pitch = [&](float a) { return glm::angleAxis(a, lateral_); };
  const Pose& k = b.key;
  apply(rig_.pelvis, glm::angleAxis(b.spin, up_) * pitch(b.pitch) * glm::angleAxis(b.twist, up_));
  const float bend = k[kLean] + k[kTuck];
  apply(rig_.waist, pitch(rig_.upper_back >= 0 ? 0.5f * bend : bend));
  apply(rig_.upper_back, pitch(0.5f * bend));
  apply(rig_.neck, pitch(-0.3f * k[kLean]));
  for (int s = 0; s < 2; ++s) {
    const DoodleRig::Leg& leg = rig_.legs[s];
    apply(leg.hip, pitch(-k[size_t(s ? kHipR : kHipL)]));
    apply(leg.knee, pitch(k[size_t(s ? kKneeR : kKneeL)]));
    apply(leg.ankle, pitch(k[size_t(s ? kAnkleR : kAnkleL)]));
    const DoodleRig::Arm& arm = rig_.arms[s];
    if (arm.upper < 0) continue;
    const glm::vec3 dir = glm::normalize(rest_model_[size_t(arm.lower)].translation -
                                         rest_model_[size_t(arm.upper)].translation);
    const float side = s == 0 ? 1.0f : -1.0f;
    const float raise = k[kArmRaise];
    const glm::vec3 want = glm::normalize(side * std::sin(raise) * lateral_ - std::cos(raise) * up_ + 1e-4f * forward_);
    const glm::quat lower = glm::rotation(dir, want);
    apply(arm.upper, pitch(-k[size_t(s ? kArmR : kArmL)]) * lower);
    const glm::vec3 elbow_axis = glm::inverse(lower) * lateral_;
    apply(arm.lower, glm::angleAxis(-k[size_t(s ? kElbowR : kElbowL)], elbow_axis));
  }
  // Place the pelvis: at (0, y, 0) in the heading frame, or so that the COM is on target.
  auto place = [&](const glm::vec3& pelvis) {
    if (rig_.pelvis == 0) {
      local[0].translation = pelvis;
    } else {
      local[0].translation = pelvis - root_offset_;
    }
  };
  float anchor = b.pelvis_x;
  place({0.0f, b.com_mode ? hip_height_ : b.pelvis_y, 0.0f});
  fk_transforms(*skel_, local, model_);
  if (b.com_mode) {
    const glm::vec3 c = com_of(model_);
    const float cz = glm::dot(c, forward_);
    anchor = b.com.x - cz;
    const float py = hip_height_ + (b.com.y - c.y);
    place({0.0f, py, 0.0f});
    fk_transforms(*skel_, local, model_);
  }
  // Leg IK to the ankle targets (heading frame: forward = sketch x - anchor). Where the COM is
  // placed, a second pass moves the root by the COM error the IK caused and solves again.
  const int passes = b.com_mode ? 3 : 1;
  std::array<Transform, 3> leg_rest[2];
  for (int s = 0; s < 2; ++s) {
    const DoodleRig::Leg& leg = rig_.legs[s];
    leg_rest[s] = {local[size_t(leg.hip)], local[size_t(leg.knee)], local[size_t(leg.ankle)]};
  }
  for (int pass = 0; pass < passes; ++pass) {
  if (pass > 0) {
    const glm::vec3 c = com_of(model_);
    const glm::vec2 err = b.com - glm::vec2(anchor + glm::dot(c, forward_), c.y);
    anchor += err.x;
    local[0].translation += err.y * up_;
    for (int s = 0; s < 2; ++s) {
      const DoodleRig::Leg& leg = rig_.legs[s];
      local[size_t(leg.hip)] = leg_rest[s][0];
      local[size_t(leg.knee)] = leg_rest[s][1];
      local[size_t(leg.ankle)] = leg_rest[s][2];
    }
    fk_transforms(*skel_, local, model_);
  }
  bool solved = false;
  for (int s = 0; s < 2; ++s) {
    if (!b.ik[s]) continue;
    const DoodleRig::Leg& leg = rig_.legs[s];
    constraints::TwoBoneIKInput in;
    in.start = model_[size_t(leg.hip)];
    in.mid = model_[size_t(leg.knee)];
    in.end = model_[size_t(leg.ankle)];
    const float lat = glm::dot(rest_model_[size_t(leg.ankle)].translation, lateral_);
    in.target = lat * lateral_ + b.ankle[s].y * up_ + (b.ankle[s].x - anchor) * forward_;
    in.pole = forward_;
    in.mid_axis = glm::inverse(model_[size_t(leg.knee)].rotation) * lateral_;
    in.min_bend = 0.0f;
    in.weight = b.ik_weight[s];
    const constraints::TwoBoneIKResult r = constraints::solve_two_bone_ik(in);
    if (!r.valid) continue;
    constraints::apply_two_bone_ik(r, leg.hip, leg.knee, local);
    solved = true;
  }
  if (solved) {
    fk_transforms(*skel_, local, model_);
    for (int s = 0; s < 2; ++s) {
      if (!b.ik[s]) continue;
      const DoodleRig::Leg& leg = rig_.legs[s];
      const glm::quat want = pitch(b.foot_pitch[s]) * rest_model_rot_[size_t(leg.ankle)];
      local[size_t(leg.ankle)].rotation = glm::normalize(glm::inverse(model_[size_t(leg.knee)].rotation) * want);
    }
    fk_transforms(*skel_, local, model_);
  }
  }
  if (b.hand_weight > 0.0f) plant_hands(b, anchor, local);
  const glm::vec3 c = com_of(model_);
  com_ = {anchor + glm::dot(c, forward_), c.y};
  pelvis_x_ = anchor;
}

// Handspring support: the body comes down until the lower hand reaches the ground, then arm IK
// puts both hands on it at b.hand_x (weights fade in and out with b.hand_weight).
void DoodlePerformer::plant_hands(const Body& b, float anchor, std::span<Transform> local) {
  float low = 1e9f;
  for (const DoodleRig::Arm& arm : rig_.arms)
    if (arm.hand >= 0) low = std::min(low, model_[size_t(arm.hand)].translation.y);
  const float drop = (low - hand_height_) * b.hand_weight;  // down to reach, up if below
  local[0].translation -= drop * up_;
  fk_transforms(*skel_, local, model_);
  bool solved = false;
  for (int s = 0; s < 2; ++s) {
    const DoodleRig::Arm& arm = rig_.arms[s];
    if (arm.hand < 0) continue;
    constraints::TwoBoneIKInput in;
    in.start = model_[size_t(arm.upper)];
    in.mid = model_[size_t(arm.lower)];
    in.end = model_[size_t(arm.hand)];
    const float lat = glm::dot(model_[size_t(arm.hand)].translation, lateral_);
    in.target = lat * lateral_ + hand_height_ * up_ + (b.hand_x - anchor) * forward_;
    in.pole = -forward_;
    in.mid_axis = glm::inverse(model_[size_t(arm.lower)].rotation) * lateral_;
    in.weight = b.hand_weight;
    const constraints::TwoBoneIKResult r = constraints::solve_two_bone_ik(in);
    if (!r.valid) continue;
    constraints::apply_two_bone_ik(r, arm.upper, arm.lower, local);
    solved = true;
  }
  if (solved) fk_transforms(*skel_, local, model_);
}

bool DoodlePerformer::advance(float dt, const Task& task, const RootState&,
                              std::span<Transform> local_pose, RootDelta& delta) {
  if (local_pose.size() != size_t(skel_->joint_count())) return false;
  if (const SketchTask* sketch = task.get<SketchTask>()) recognizer_.update(*sketch);
  clock_ += dt;
  const std::span<const Gesture> gs = recognizer_.gestures();
  if (gs.size() < next_) {
    // The task's sketch shrank (a new sketch): the recognizer started over, so does the queue.
    current_ = -1;
    next_ = 0;
  }
  // The queue: gestures the recognizer has completed and not yet started (unknown ones skipped).
  // A finished gesture hands its last keys on as the next one's first keyframe.
  if (current_ >= 0 && clock_ - seg_start_ >= seg_len_) current_ = -1;
  if (current_ < 0) {
    while (next_ < gs.size() && gs[next_].motion == Motion::kUnknown) ++next_;
    if (next_ < gs.size() && (!p_.replay || clock_ >= gs[next_].t0)) {
      begin(int(next_));
      ++next_;
    } else if (next_ > 0 && !p_.replay) {
      paused_ += dt;
    }
  }
  Body b;
  evaluate(b);
  pose_ = b.key;
  build_pose(b, local_pose);
  delta.translation = {0.0f, pelvis_x_ - prev_anchor_};
  delta.yaw = 0.0f;
  prev_anchor_ = pelvis_x_;
  return true;
}

MethodStatus DoodlePerformer::status() const {
  MethodStatus s;
  if (current_ >= 0) {
    s.state = motion_name(recognizer_.gestures()[size_t(current_)].motion);
    s.clip_time = clock_ - seg_start_;
  } else {
    s.state = next_ > 0 ? "pause" : "stand";
  }
  return s;
}

std::unique_ptr<DoodlePerformer> make_doodle_performer(const Skeleton& skeleton,
                                                       const DoodleParams& params,
                                                       std::string& error) {
  DoodleRig rig;
  if (!DoodleRig::find(skeleton, rig, error)) return nullptr;
  return std::make_unique<DoodlePerformer>(skeleton, rig, params);
}

}  // namespace anima::doodle
