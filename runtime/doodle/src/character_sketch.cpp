// The drawn character: oriented boxes, joints, topology, skeleton, drawings (character_sketch.h).
#include "anima/doodle/character_sketch.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "anima/core/random.h"

namespace anima::doodle {
namespace {

constexpr float kPi = 3.14159265358979f;

float segment_distance(glm::vec2 p, glm::vec2 a, glm::vec2 b, glm::vec2& closest) {
  const glm::vec2 d = b - a;
  const float len2 = glm::dot(d, d);
  const float s = len2 > 0.0f ? std::clamp(glm::dot(p - a, d) / len2, 0.0f, 1.0f) : 0.0f;
  closest = a + s * d;
  return glm::length(p - closest);
}

float stroke_distance(glm::vec2 p, std::span<const glm::vec2> s, glm::vec2& closest) {
  closest = s[0];
  float best = glm::length(p - s[0]);
  for (size_t k = 0; k + 1 < s.size(); ++k) {
    glm::vec2 c;
    const float d = segment_distance(p, s[k], s[k + 1], c);
    if (d < best) best = d, closest = c;
  }
  return best;
}

// The rest frame: sketch x (times facing) is +Z forward, sketch y is up.
glm::vec3 to_rest(glm::vec2 v, float facing) { return {0.0f, v.y, facing * v.x}; }

}  // namespace

const char* link_name(Link l) {
  static const char* kNames[] = {"head", "torso", "upper arm", "lower arm", "upper leg", "lower leg", "foot"};
  return kNames[size_t(l)];
}

bool fit_box(std::span<const glm::vec2> s, LinkBox& out) {
  if (s.size() < 2) return false;
  glm::vec2 m(0.0f);
  for (const glm::vec2& p : s) m += p;
  m /= float(s.size());
  float sxx = 0.0f, sxy = 0.0f, syy = 0.0f;
  for (const glm::vec2& p : s) {
    const glm::vec2 d = p - m;
    sxx += d.x * d.x, sxy += d.x * d.y, syy += d.y * d.y;
  }
  sxx /= float(s.size()), sxy /= float(s.size()), syy /= float(s.size());
  // The covariance's eigenvectors (closed form for 2x2; the paper's QL gives the same).
  const float tr = sxx + syy, det = sxx * syy - sxy * sxy;
  const float l0 = 0.5f * tr + std::sqrt(std::max(0.0f, 0.25f * tr * tr - det));
  glm::vec2 u = std::fabs(sxy) > 1e-12f ? glm::vec2(l0 - syy, sxy) : (sxx >= syy ? glm::vec2(1, 0) : glm::vec2(0, 1));
  if (glm::length(u) < 1e-12f) return false;
  u = glm::normalize(u);
  const glm::vec2 v(-u.y, u.x);
  float a0 = 1e30f, b0 = -1e30f, a1 = 1e30f, b1 = -1e30f;
  for (const glm::vec2& p : s) {
    const float x = glm::dot(u, p - m), y = glm::dot(v, p - m);
    a0 = std::min(a0, x), b0 = std::max(b0, x), a1 = std::min(a1, y), b1 = std::max(b1, y);
  }
  out.axis = u;
  out.centre = m + 0.5f * (a0 + b0) * u + 0.5f * (a1 + b1) * v;
  out.half = {0.5f * (b0 - a0), 0.5f * (b1 - a1)};
  return out.half.x > 1e-3f && std::isfinite(out.half.x) && std::isfinite(out.half.y);
}

std::string build_character(std::span<const std::vector<glm::vec2>> strokes, const CharacterSketchParams& p,
                            SketchedCharacter& out) {
  out = SketchedCharacter{};
  if (strokes.size() < size_t(kLinkCount))
    return "a character needs seven link strokes (head, torso, upper arm, lower arm, upper leg, lower leg, foot); got " +
           std::to_string(strokes.size());
  for (const auto& s : strokes)
    for (const glm::vec2& q : s)
      if (!std::isfinite(q.x) || !std::isfinite(q.y)) return "a stroke point is not finite";
  std::array<LinkBox, kLinkCount> box;
  for (int i = 0; i < kLinkCount; ++i)
    if (!fit_box(strokes[size_t(i)], box[size_t(i)]))
      return "stroke " + std::to_string(i + 1) + " is degenerate (a dot: its box has no length)";
  // Joint candidates: for each end of each link, its closest other link.
  struct Candidate {
    int i, j;
    float dist;
    glm::vec2 at;
  };
  std::vector<Candidate> cand;
  for (int i = 0; i < kLinkCount; ++i) {
    for (int e = 0; e < 2; ++e) {
      const glm::vec2 P = box[size_t(i)].end(e);
      int best = -1;
      float bd = 1e30f;
      glm::vec2 bc(0.0f);
      for (int j = 0; j < kLinkCount; ++j) {
        if (j == i) continue;
        glm::vec2 c;
        const float d = stroke_distance(P, strokes[size_t(j)], c);
        if (d < bd) bd = d, best = j, bc = c;
      }
      const glm::vec2 u = box[size_t(i)].axis, w = box[size_t(best)].axis;
      const float cross = u.x * w.y - u.y * w.x;
      glm::vec2 at = 0.5f * (P + bc);
      if (std::fabs(cross) > std::sin(p.aligned_angle)) {
        // Intersection of the extended major axes: P + s u = C_j + t w.
        const glm::vec2 d = box[size_t(best)].centre - P;
        const float s = (d.x * w.y - d.y * w.x) / cross;
        const glm::vec2 X = P + s * u;
        if (std::fabs(s) <= p.max_reach * 2.0f * box[size_t(i)].half.x) at = X;
      }
      cand.push_back({std::min(i, best), std::max(i, best), bd, at});
    }
  }
  // One joint per pair of links (the closest end's), then the six closest pairs forming a tree.
  std::sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) { return a.dist < b.dist; });
  std::array<int, kLinkCount> root;
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int x) {
    while (root[size_t(x)] != x) x = root[size_t(x)];
    return x;
  };
  std::vector<Candidate> joints;
  for (const Candidate& c : cand) {
    const int a = find(c.i), b = find(c.j);
    if (a == b) continue;  // a duplicate, or a cycle
    root[size_t(a)] = b;
    joints.push_back(c);
  }
  if (joints.size() != size_t(kLinkCount - 1)) return "the link strokes do not connect into one figure";
  std::array<std::vector<int>, kLinkCount> nb;
  for (size_t k = 0; k < joints.size(); ++k) nb[size_t(joints[k].i)].push_back(joints[k].j), nb[size_t(joints[k].j)].push_back(joints[k].i);
  int torso = -1;
  for (int i = 0; i < kLinkCount; ++i)
    if (nb[size_t(i)].size() == 3) {
      if (torso >= 0) return "two links have three joints (expected only the torso)";
      torso = i;
    }
  if (torso < 0) {
    std::string found;
    for (const Candidate& c : joints) found += (found.empty() ? "" : ", ") + std::to_string(c.i + 1) + "-" + std::to_string(c.j + 1);
    return "no link has three joints (the torso joins the head, the arm and the leg); joined strokes: " + found;
  }
  // The chain hanging off the torso through neighbour n: its links in order.
  auto chain = [&](int n, std::vector<int>& out_chain) {
    int prev = torso, cur = n;
    out_chain.clear();
    while (true) {
      out_chain.push_back(cur);
      if (nb[size_t(cur)].size() > 2) return false;  // branches
      int next = -1;
      for (int x : nb[size_t(cur)])
        if (x != prev) next = x;
      if (next < 0) return true;
      prev = cur, cur = next;
    }
  };
  std::array<int, kLinkCount> link_of{};  // stroke index per Link
  bool seen[4] = {false, false, false, false};
  for (int n : nb[size_t(torso)]) {
    std::vector<int> c;
    if (!chain(n, c) || c.size() > 3 || seen[c.size()])
      return "the links attached to the torso are not a head, a two-link arm and a three-link leg";
    seen[c.size()] = true;
    if (c.size() == 1) link_of[size_t(Link::kHead)] = c[0];
    if (c.size() == 2) link_of[size_t(Link::kUpperArm)] = c[0], link_of[size_t(Link::kLowerArm)] = c[1];
    if (c.size() == 3)
      link_of[size_t(Link::kUpperLeg)] = c[0], link_of[size_t(Link::kLowerLeg)] = c[1], link_of[size_t(Link::kFoot)] = c[2];
  }
  link_of[size_t(Link::kTorso)] = torso;
  out.stroke_of = link_of;
  for (int l = 0; l < kLinkCount; ++l) out.boxes[size_t(l)] = box[size_t(link_of[size_t(l)])];
  auto joint_between = [&](Link a, Link b) {
    const int x = link_of[size_t(a)], y = link_of[size_t(b)];
    for (const Candidate& c : joints)
      if ((c.i == x && c.j == y) || (c.i == y && c.j == x)) return c.at;
    return glm::vec2(0.0f);
  };
  auto far_end = [&](Link l, glm::vec2 from) {
    const LinkBox& b = out.boxes[size_t(l)];
    return glm::length(b.end(0) - from) > glm::length(b.end(1) - from) ? b.end(0) : b.end(1);
  };
  const glm::vec2 neck = joint_between(Link::kTorso, Link::kHead), shoulder = joint_between(Link::kTorso, Link::kUpperArm),
                  elbow = joint_between(Link::kUpperArm, Link::kLowerArm), hip = joint_between(Link::kTorso, Link::kUpperLeg),
                  knee = joint_between(Link::kUpperLeg, Link::kLowerLeg), ankle = joint_between(Link::kLowerLeg, Link::kFoot);
  const glm::vec2 head_top = far_end(Link::kHead, neck), hand = far_end(Link::kLowerArm, elbow), toe = far_end(Link::kFoot, ankle);
  out.joints = {neck, shoulder, elbow, hip, knee, ankle, head_top, hand, toe};
  const float facing = toe.x >= ankle.x ? 1.0f : -1.0f;
  // Lengths.
  const float l_torso = glm::length(neck - hip), l_head = glm::length(head_top - neck);
  const float l_up_arm = glm::length(elbow - shoulder), l_lo_arm = glm::length(hand - elbow);
  const float l_up_leg = glm::length(knee - hip), l_lo_leg = glm::length(ankle - knee), l_foot = glm::length(toe - ankle);
  for (float l : {l_torso, l_head, l_up_arm, l_lo_arm, l_up_leg, l_lo_leg, l_foot})
    if (!(l > 1e-3f)) return "two joints coincide (a link with no length between its joints)";
  // The ankle's height: the foot stroke's extent below the ankle (at least 4% of the leg).
  float low = 1e30f;
  for (const glm::vec2& q : strokes[size_t(link_of[size_t(Link::kFoot)])]) low = std::min(low, q.y);
  const float leg = l_up_leg + l_lo_leg;
  const float ankle_h = std::clamp(ankle.y - low, 0.04f * leg, 0.4f * l_foot);
  // Skeleton in the reference pose.
  std::vector<std::string> names;
  std::vector<int16_t> parents;
  std::vector<glm::vec3> model;  // rest model positions
  auto add = [&](const char* name, int parent, glm::vec3 pos) {
    names.emplace_back(name);
    parents.push_back(int16_t(parent));
    model.push_back(pos);
    return int(names.size()) - 1;
  };
  const float hip_y = ankle_h + leg;
  // The shoulder keeps its place relative to the torso (the torso turned upright): `along` the
  // torso and `across` it (+: the side the character faces).
  const glm::vec2 td = (neck - hip) / l_torso;
  const glm::vec2 rel = shoulder - hip;
  const float along = glm::dot(rel, td), across = facing * glm::dot(rel, glm::vec2(td.y, -td.x));
  // Depth-first order: the pelvis, the legs, the spine and head, the arms.
  const int pelvis = add("pelvis", -1, {0.0f, hip_y, 0.0f});
  int arm_j[2][3], leg_j[2][5];
  static const char* kArm[2][3] = {{"LeftArm", "LeftForeArm", "LeftHand"}, {"RightArm", "RightForeArm", "RightHand"}};
  static const char* kLeg[2][5] = {{"LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "LeftToeEnd"},
                                   {"RightUpLeg", "RightLeg", "RightFoot", "RightToeBase", "RightToeEnd"}};
  for (int s = 0; s < 2; ++s) {
    const glm::vec3 H((s == 0 ? 1.0f : -1.0f) * p.hip_width * leg, hip_y, 0.0f);
    leg_j[s][0] = add(kLeg[s][0], pelvis, H);
    leg_j[s][1] = add(kLeg[s][1], leg_j[s][0], H - glm::vec3(0.0f, l_up_leg, 0.0f));
    const glm::vec3 A = H - glm::vec3(0.0f, leg, 0.0f);
    leg_j[s][2] = add(kLeg[s][2], leg_j[s][1], A);
    leg_j[s][3] = add(kLeg[s][3], leg_j[s][2], A + glm::vec3(0.0f, 0.0f, p.ball * l_foot));
    leg_j[s][4] = add(kLeg[s][4], leg_j[s][3], A + glm::vec3(0.0f, 0.0f, l_foot));
  }
  const int waist = add("waist", pelvis, {0.0f, hip_y + p.waist * l_torso, 0.0f});
  const int upper = add("upper_back", waist, {0.0f, hip_y + p.upper_back * l_torso, 0.0f});
  const int neck_j = add("neck", upper, {0.0f, hip_y + l_torso, 0.0f});
  const int head_j = add("head", neck_j, {0.0f, hip_y + l_torso + l_head, 0.0f});
  for (int s = 0; s < 2; ++s) {
    const glm::vec3 S((s == 0 ? 1.0f : -1.0f) * p.shoulder_width * l_torso, hip_y + along, across);
    arm_j[s][0] = add(kArm[s][0], upper, S);
    arm_j[s][1] = add(kArm[s][1], arm_j[s][0], S - glm::vec3(0.0f, l_up_arm, 0.0f));
    arm_j[s][2] = add(kArm[s][2], arm_j[s][1], S - glm::vec3(0.0f, l_up_arm + l_lo_arm, 0.0f));
  }
  std::vector<Transform> rest(names.size());
  for (size_t j = 0; j < names.size(); ++j)
    rest[j].translation = parents[j] < 0 ? model[j] : model[j] - model[size_t(parents[j])];
  auto sk = Skeleton::create(names, parents, rest);
  if (!sk) return "the armature: " + sk.error().message;
  out.skeleton = std::move(*sk);
  // Drawings: each link's stroke moved rigidly from its sketched bone onto its rest bone.
  struct Bone {
    glm::vec2 a, b;          // sketch: proximal joint, distal end
    glm::vec3 ra, rb;        // rest model positions of the same
  };
  auto rigid = [&](const Bone& bone, glm::vec2 q, float lateral) {
    const glm::vec2 d = glm::normalize(bone.b - bone.a);
    const glm::vec3 r3 = glm::normalize(bone.rb - bone.ra);
    const glm::vec2 r(facing * r3.z, r3.y);  // rest direction in the sketch frame
    const float c = glm::dot(d, r), s = d.x * r.y - d.y * r.x;
    const glm::vec2 v = q - bone.a;
    const glm::vec2 rot(c * v.x - s * v.y, s * v.x + c * v.y);
    glm::vec3 out3 = bone.ra + to_rest(rot, facing);
    out3.x = lateral;
    return out3;
  };
  const float lat_arm = p.shoulder_width * l_torso, lat_leg = p.hip_width * leg;
  auto emit_points = [&](std::span<const glm::vec2> pts, Link l, int side, bool annotation, int stroke) {
    SketchedCharacter::Drawing d;
    d.annotation = annotation;
    d.stroke = stroke;
    const float lat = side == 0 ? 1.0f : -1.0f;
    for (const glm::vec2& q : pts) {
      int j = 0;
      glm::vec3 m;
      switch (l) {
        case Link::kHead:
          m = rigid({neck, head_top, model[size_t(neck_j)], model[size_t(head_j)]}, q, 0.0f), j = neck_j;
          break;
        case Link::kTorso: {
          m = rigid({hip, neck, model[size_t(pelvis)], model[size_t(neck_j)]}, q, 0.0f);
          const float f = glm::dot(q - hip, td) / l_torso;
          j = f < p.waist ? pelvis : f < p.upper_back ? waist : upper;
          break;
        }
        case Link::kUpperArm:
          m = rigid({shoulder, elbow, model[size_t(arm_j[side][0])], model[size_t(arm_j[side][1])]}, q, lat * lat_arm),
          j = arm_j[side][0];
          break;
        case Link::kLowerArm:
          m = rigid({elbow, hand, model[size_t(arm_j[side][1])], model[size_t(arm_j[side][2])]}, q, lat * lat_arm),
          j = arm_j[side][1];
          break;
        case Link::kUpperLeg:
          m = rigid({hip, knee, model[size_t(leg_j[side][0])], model[size_t(leg_j[side][1])]}, q, lat * lat_leg),
          j = leg_j[side][0];
          break;
        case Link::kLowerLeg:
          m = rigid({knee, ankle, model[size_t(leg_j[side][1])], model[size_t(leg_j[side][2])]}, q, lat * lat_leg),
          j = leg_j[side][1];
          break;
        case Link::kFoot: {
          m = rigid({ankle, toe, model[size_t(leg_j[side][2])], model[size_t(leg_j[side][4])]}, q, lat * lat_leg);
          const float f = glm::dot(q - ankle, toe - ankle) / (l_foot * l_foot);
          j = f < p.ball ? leg_j[side][2] : leg_j[side][3];
          break;
        }
      }
      d.joint.push_back(j);
      d.local.push_back(m - model[size_t(j)]);
    }
    out.drawings.push_back(std::move(d));
  };
  auto is_limb = [](Link l) { return l != Link::kHead && l != Link::kTorso; };
  for (int l = 0; l < kLinkCount; ++l)
    for (int side = 0; side < (is_limb(Link(l)) ? 2 : 1); ++side)
      emit_points(strokes[size_t(link_of[size_t(l)])], Link(l), side, false, link_of[size_t(l)]);
  // Annotations: bound to the link whose stroke is nearest the annotation's centroid.
  for (size_t a = kLinkCount; a < strokes.size(); ++a) {
    if (strokes[a].empty()) continue;
    glm::vec2 m(0.0f);
    for (const glm::vec2& q : strokes[a]) m += q;
    m /= float(strokes[a].size());
    int best = 0;
    float bd = 1e30f;
    for (int l = 0; l < kLinkCount; ++l) {
      glm::vec2 c;
      const float d = stroke_distance(m, strokes[size_t(link_of[size_t(l)])], c);
      if (d < bd) bd = d, best = l;
    }
    out.annotation_link.push_back(best);
    for (int side = 0; side < (is_limb(Link(best)) ? 2 : 1); ++side)
      emit_points(strokes[a], Link(best), side, true, int(a));
  }
  return {};
}

std::vector<std::vector<glm::vec2>> draw_character(std::span<const Link> order, float limbs, float torso,
                                                   bool annotate, uint64_t seed) {
  SplitMix64 rng{seed * 0x9E3779B97F4A7C15ull + 1};
  auto uniform = [&](float a, float b) { return a + (b - a) * float(rng.uniform()); };
  auto dir = [](float deg) { return glm::vec2(std::sin(deg * kPi / 180.0f), std::cos(deg * kPi / 180.0f)); };
  // A side view facing +x, a little bent so that neighbouring links meet at an angle.
  const glm::vec2 ankle(0.0f, 0.09f * limbs);
  const glm::vec2 knee = ankle + 0.43f * limbs * dir(12.0f);
  const glm::vec2 hip = knee + 0.45f * limbs * dir(-14.0f);
  const glm::vec2 neck = hip + 0.55f * torso * dir(4.0f);
  const glm::vec2 shoulder = hip + 0.74f * (neck - hip) + glm::vec2(0.03f, 0.0f);
  const glm::vec2 elbow = shoulder + 0.3f * limbs * dir(128.0f);
  const glm::vec2 hand = elbow + 0.27f * limbs * dir(70.0f);
  const glm::vec2 toe = ankle + glm::vec2(0.24f * limbs, -0.06f * limbs);
  const glm::vec2 head_top = neck + glm::vec2(0.03f, 0.26f);
  struct Seg {
    glm::vec2 a, b;
    float width;
  };
  std::array<Seg, kLinkCount> seg;
  seg[size_t(Link::kHead)] = {neck + glm::vec2(0.0f, 0.06f), head_top, 0.17f};
  seg[size_t(Link::kTorso)] = {hip - glm::vec2(0.0f, 0.03f), neck, 0.18f};
  seg[size_t(Link::kUpperArm)] = {shoulder, elbow, 0.08f};
  seg[size_t(Link::kLowerArm)] = {elbow, hand, 0.07f};
  seg[size_t(Link::kUpperLeg)] = {hip, knee, 0.12f};
  seg[size_t(Link::kLowerLeg)] = {knee, ankle, 0.09f};
  seg[size_t(Link::kFoot)] = {ankle + glm::vec2(-0.04f, 0.0f), toe, 0.07f};
  std::vector<std::vector<glm::vec2>> out;
  auto outline = [&](glm::vec2 a, glm::vec2 b, float w) {
    // An elongated loop around the segment, drawn from a random phase, with a hand's wobble.
    std::vector<glm::vec2> s;
    const glm::vec2 c = 0.5f * (a + b), u = glm::normalize(b - a), v(-u.y, u.x);
    const float L = 0.5f * glm::length(b - a) + 0.3f * w, ph = uniform(0.0f, 2.0f * kPi);
    for (int k = 0; k <= 48; ++k) {
      const float th = ph + 2.0f * kPi * float(k) / 48.0f;
      const float wob = 1.0f + 0.04f * std::sin(3.0f * th + ph);
      s.push_back(c + u * (L * std::cos(th) * wob) + v * (0.5f * w * std::sin(th) * wob));
    }
    return s;
  };
  for (Link l : order) out.push_back(outline(seg[size_t(l)].a, seg[size_t(l)].b, seg[size_t(l)].width));
  if (annotate) {
    std::vector<glm::vec2> eye;  // a small circle in the head
    const glm::vec2 e = neck + glm::vec2(0.08f, 0.16f);
    for (int k = 0; k <= 12; ++k) eye.push_back(e + 0.015f * glm::vec2(std::cos(0.5236f * k), std::sin(0.5236f * k)));
    out.push_back(eye);
    out.push_back({head_top + glm::vec2(-0.1f, 0.02f), head_top + glm::vec2(-0.05f, 0.14f),
                   head_top + glm::vec2(0.05f, 0.14f), head_top + glm::vec2(0.1f, 0.02f)});  // a hat
    out.push_back({ankle + glm::vec2(-0.06f, -0.05f), toe + glm::vec2(0.02f, -0.02f)});  // a sole
  }
  return out;
}

}  // namespace anima::doodle
