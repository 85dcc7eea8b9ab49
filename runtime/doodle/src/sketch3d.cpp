// 3D sketches: image-space segmentation, back-projection onto the ground and V (sketch3d.h).
#include "anima/doodle/sketch3d.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "anima/core/random.h"

#include "sketch_rows.h"

namespace anima::doodle {
namespace {
float wrap(float a) {
  constexpr float kTwoPi = 6.28318530718f;
  a = std::fmod(a + 3.14159265359f, kTwoPi);
  if (a < 0.0f) a += kTwoPi;
  return a - 3.14159265359f;
}
}  // namespace

Sketch3D::Sketch3D(const Sketch3DParams& params) : p_(params) {
  rays_.reserve(p_.max_points);
  world_.reserve(p_.max_points);
  points_.reserve(p_.max_points);
  path_.reserve(std::max<size_t>(16, p_.max_points / 8));
}

void Sketch3D::reset() {
  rays_.clear();
  world_.clear();
  points_.clear();
  path_.clear();
  gesture_start_ = ext_ = 0;
  dir_ = 0;
  unrolled_ = 0.0f;
  max_speed_ = 0.0f;
  complete_ = false;
}

glm::vec3 Sketch3D::ground_point(const PenRay& r) const {
  if (r.dir.y > -1e-4f || r.origin.y <= 0.0f) return r.origin + r.dir * p_.far;  // meets no ground
  return r.origin + r.dir * std::min(p_.far, -r.origin.y / r.dir.y);
}

void Sketch3D::add(const PenRay& r) {
  if (rays_.size() >= p_.max_points) return;
  if (r.first && !rays_.empty()) end_stroke();
  complete_ = false;
  if (r.first || rays_.empty()) gesture_start_ = rays_.size(), dir_ = 0;
  rays_.push_back(r);
  world_.push_back(ground_point(r));
  const size_t i = rays_.size() - 1;
  if (i > 0 && !r.first) {
    const float dt = r.t - rays_[i - 1].t;
    if (dt > 1e-6f) max_speed_ = std::max(max_speed_, glm::length(r.px - rays_[i - 1].px) / dt);
  }
  if (i == gesture_start_) {
    ext_ = i;
    return;
  }
  // Vertical direction in the image (y down), with hysteresis; a down-to-up turn at a corner
  // ends the gesture there.
  const float y = -r.px.y, ye = -rays_[ext_].px.y;
  if (dir_ >= 0 && y >= ye) {
    ext_ = i, dir_ = 1;
  } else if (dir_ <= 0 && y <= ye) {
    ext_ = i, dir_ = -1;
  } else if (std::fabs(y - ye) > p_.hysteresis_px) {
    if (dir_ < 0 && is_corner(ext_)) finish_gesture(ext_);
    dir_ = -dir_;
    ext_ = i;
  }
}

bool Sketch3D::is_corner(size_t m) const {
  // The turn of the pen's direction across m, over corner_px each side: a cusp turns by 90
  // degrees or more there, a loop's bottom (tens of pixels across) by far less.
  size_t a = m, b = m;
  while (a > gesture_start_ && glm::length(rays_[a].px - rays_[m].px) < p_.corner_px) --a;
  while (b + 1 < rays_.size() && glm::length(rays_[b].px - rays_[m].px) < p_.corner_px) ++b;
  const glm::vec2 u = rays_[m].px - rays_[a].px, v = rays_[b].px - rays_[m].px;
  // The bottom of a loop moves against the direction of travel; a cusp between gestures with it.
  const float travel = rays_[m].px.x - rays_[gesture_start_].px.x;
  if (travel * (rays_[b].px.x - rays_[a].px.x) <= 0.0f) return false;
  if (glm::length(u) < 1e-3f || glm::length(v) < 1e-3f) return true;
  if (glm::dot(glm::normalize(u), glm::normalize(v)) < p_.corner_cos) return true;
  // The corner metric's speed rule: a pen that slows down there (below corner_speed of the
  // sketch's top image speed) ends a gesture; a loop's bottom is drawn at speed.
  const float dt = rays_[b].t - rays_[a].t;
  return dt > 1e-6f && glm::length(rays_[b].px - rays_[a].px) / dt < p_.corner_speed * max_speed_;
}

void Sketch3D::end_stroke() {
  if (rays_.size() > gesture_start_ + 1) finish_gesture(rays_.size() - 1);
  gesture_start_ = rays_.size();
  complete_ = true;
}

// Start and end onto the ground, the rest onto the vertical plane V through them; the samples in
// V's frame continue the unrolled sketch.
void Sketch3D::finish_gesture(size_t end) {
  const size_t s0 = gesture_start_;
  gesture_start_ = end;
  if (end <= s0 + 1) return;
  const glm::vec3 S = ground_point(rays_[s0]), E = ground_point(rays_[end]);
  glm::vec3 d = E - S;
  d.y = 0.0f;
  float len = glm::length(d);
  const bool in_place = len <= p_.in_place;
  glm::vec3 dir = path_.empty() ? glm::vec3(1, 0, 0) : path_.back().dir;
  if (!in_place) dir = d / len;
  if (in_place) len = 0.0f;
  const glm::vec3 n = glm::normalize(glm::cross(dir, glm::vec3(0, 1, 0)));
  const float x0 = unrolled_;
  for (size_t k = s0; k <= end; ++k) {
    const PenRay& r = rays_[k];
    const float den = glm::dot(n, r.dir);
    float s = std::fabs(den) > 1e-5f ? glm::dot(n, S - r.origin) / den : -1.0f;
    glm::vec3 X = s > 0.0f ? r.origin + r.dir * std::min(s, p_.far) : S;
    if (k == s0) X = S;
    if (k == end) X = S + dir * len;
    world_[k] = X;
    const float u = glm::dot(X - S, dir), v = std::max(0.0f, X.y);
    // The cusp sample ends this gesture and starts the next: it is in the unrolled sketch once.
    if (k == s0 && !points_.empty() && !r.first) continue;
    points_.push_back({r.t, {x0 + u, v}});
  }
  unrolled_ = x0 + len;
  if (path_.size() < path_.capacity()) path_.push_back({x0, S, dir, len, std::atan2(dir.x, dir.z)});
}

void Sketch3D::place(float x, glm::vec3& at, float& yaw) const {
  if (path_.empty()) {
    at = glm::vec3(x, 0.0f, 0.0f);
    yaw = 1.5707963f;
    return;
  }
  size_t i = 0;
  while (i + 1 < path_.size() && x >= path_[i + 1].x0) ++i;
  const PathSegment& p = path_[i];
  at = p.start + p.dir * std::clamp(x - p.x0, -0.5f, p.length + 0.5f);
  at.y = 0.0f;
  yaw = p.yaw;
  if (i > 0) {
    const float f = std::clamp((x - p.x0) / std::max(1e-4f, p_.turn_length), 0.0f, 1.0f);
    yaw = path_[i - 1].yaw + wrap(p.yaw - path_[i - 1].yaw) * f;
  }
}

glm::vec3 Sketch3D::world_at(glm::vec2 q) const {
  if (path_.empty()) return {q.x, q.y, 0.0f};
  size_t i = 0;
  while (i + 1 < path_.size() && q.x >= path_[i + 1].x0) ++i;
  return path_[i].start + path_[i].dir * (q.x - path_[i].x0) + glm::vec3(0.0f, q.y, 0.0f);
}

glm::vec2 PenCamera::project(const glm::vec3& X) const {
  const glm::vec3 f = glm::normalize(target - eye);
  const glm::vec3 r = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0)));
  const glm::vec3 u = glm::cross(r, f);
  const glm::vec3 d = X - eye;
  const float z = glm::dot(d, f);
  if (z < 1e-4f) return glm::vec2(1e6f);
  return {focal * glm::dot(d, r) / z, -focal * glm::dot(d, u) / z};
}

PenRay PenCamera::ray(float t, const glm::vec3& through, bool first) const {
  PenRay r;
  r.t = t;
  r.px = project(through);
  r.origin = eye;
  const glm::vec3 d = through - eye;
  r.dir = glm::length(d) > 1e-9f ? glm::normalize(d) : glm::vec3(0, -1, 0);
  r.first = first;
  return r;
}

std::string parse_sketch3d(std::string_view text, Sketch3DFile& out) {
  out.rays.clear();
  out.camera = PenCamera{};
  bool have_eye = false, have_target = false;
  std::vector<glm::vec4> pts;
  std::vector<uint8_t> first;
  auto vec3_after = [](std::string_view s, const char* word, glm::vec3& v, bool& found) -> std::string {
    const size_t b = s.find_first_not_of(" \t");
    const size_t n = std::string_view(word).size();
    if (b == std::string_view::npos || s.substr(b).rfind(word, 0) != 0) return {};
    if (b + n < s.size() && s[b + n] != ' ' && s[b + n] != '\t') return {};  // "# eyes ...": a comment
    const std::string rest(s.substr(b + n));
    char* e = nullptr;
    const char* c = rest.c_str();
    for (int k = 0; k < 3; ++k) {
      v[k] = std::strtof(c, &e);
      if (e == c || !std::isfinite(v[k])) return std::string("'# ") + word + " X Y Z' needs three finite numbers";
      c = e;
    }
    found = true;
    return {};
  };
  std::string err = parse_rows(
      text, 4,
      [&](const float* v, bool new_stroke) {
        pts.push_back({v[0], v[1], v[2], v[3]});
        first.push_back(new_stroke ? 1 : 0);
      },
      [&](std::string_view c) {
        if (std::string e = vec3_after(c, "eye", out.camera.eye, have_eye); !e.empty()) return e;
        return vec3_after(c, "target", out.camera.target, have_target);
      });
  if (!err.empty()) return err;
  if (!have_eye) return "no '# eye X Y Z' line (the camera the sketch was drawn from)";
  if (!have_target) {
    glm::vec3 m(0.0f);
    for (const glm::vec4& p : pts) m += glm::vec3(p.y, p.z, p.w);
    out.camera.target = m / float(pts.size());
  }
  if (glm::length(out.camera.target - out.camera.eye) < 1e-3f) return "the eye and the target coincide";
  out.rays.reserve(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const glm::vec3 X(pts[i].y, pts[i].z, pts[i].w);
    if (glm::length(X - out.camera.eye) < 1e-6f) return "a point is at the eye (no ray)";
    out.rays.push_back(out.camera.ray(pts[i].x, X, first[i] != 0));
  }
  return {};
}

std::vector<glm::vec4> place_sketch(std::span<const SketchPoint> pts, std::span<const Label> labels,
                                    glm::vec3 at, std::span<const float> yaws) {
  std::vector<glm::vec4> out;
  out.reserve(pts.size());
  size_t next = 0;  // next label to start
  float yaw = yaws.empty() ? 1.5707963f : yaws[0];
  float x_start = pts.empty() ? 0.0f : pts[0].position.x;
  glm::vec3 origin = at;
  for (const SketchPoint& p : pts) {
    while (next < labels.size() && p.t >= labels[next].t0) {
      // A new plane where the pen is now (on the ground, where the last gesture ended).
      origin += glm::vec3(std::sin(yaw), 0.0f, std::cos(yaw)) * (p.position.x - x_start);
      x_start = p.position.x;
      if (labels[next].motion != Motion::kInPlaceStomp && !yaws.empty())
        yaw = yaws[std::min(next, yaws.size() - 1)];
      ++next;
    }
    const glm::vec3 X = origin + glm::vec3(std::sin(yaw), 0.0f, std::cos(yaw)) * (p.position.x - x_start) +
                        glm::vec3(0.0f, p.position.y, 0.0f);
    out.push_back({p.t, X});
  }
  return out;
}

std::span<const Motion> motions_3d() {
  static constexpr Motion kMotions3D[] = {Motion::kWalk, Motion::kTipToe, Motion::kStompWalk,
                                          Motion::kInPlaceStomp, Motion::kJump, Motion::kLeap,
                                          Motion::kFrontFlip, Motion::kBackFlip};
  return kMotions3D;
}

Evaluation evaluate_corpus_3d(uint64_t seed, int sketches, int per_sketch, const RecognizerParams& params) {
  Evaluation ev;
  ev.counts.assign(kMotionCount, std::vector<int>(kMotionCount + 2, 0));
  Recognizer rec(params);
  Sketch3D map;
  for (int n = 0; n < sketches; ++n) {
    SketchSynth synth(seed * 1000003ull + uint64_t(n) + 0x3D000000ull);
    synth.set_style(synth.random_style());
    synth.add_random(per_sketch, motions_3d(), false);
    const std::vector<SketchPoint> pts = synth.sample();
    // The scene: headings about a base, the camera across the path.
    SplitMix64 rng{seed * 7919ull + uint64_t(n) * 104729ull + 17ull};
    auto uniform = [&](float a, float b) { return a + (b - a) * float(rng.next() >> 40) / float(1ull << 24); };
    const float base = uniform(-3.14159f, 3.14159f);
    std::vector<float> yaws;
    for (size_t k = 0; k < synth.labels().size(); ++k) yaws.push_back(base + uniform(-0.5f, 0.5f));
    const std::vector<glm::vec4> world = place_sketch(pts, synth.labels(), glm::vec3(0.0f), yaws);
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (const glm::vec4& w : world) lo = glm::min(lo, glm::vec3(w.y, w.z, w.w)), hi = glm::max(hi, glm::vec3(w.y, w.z, w.w));
    PenCamera cam;
    cam.target = 0.5f * (lo + hi);
    cam.target.y = 0.5f;
    const float az = base - 1.5707963f + uniform(-0.61f, 0.61f);  // side-on to the base heading
    const float el = uniform(0.26f, 0.7f), dist = uniform(6.0f, 10.0f) + 0.5f * glm::length(hi - lo);
    cam.eye = cam.target + dist * glm::vec3(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
    map.reset();
    for (size_t i = 0; i < world.size(); ++i)
      map.add(cam.ray(world[i].x, glm::vec3(world[i].y, world[i].z, world[i].w), i == 0));
    map.end_stroke();
    rec.reset();
    for (const SketchPoint& p : map.points()) rec.add_point(p);
    rec.end_stroke();
    score(synth.labels(), rec.gestures(), ev);
  }
  return ev;
}

}  // namespace anima::doodle
