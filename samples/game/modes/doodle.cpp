// Motion doodles ("doodle"): draw a character's motion with the mouse on a side-view plane and
// watch it performed live as it is drawn (Thorne et al. 2004; docs/doodles.md). The left button
// draws on a vertical plane (z = 9 m, in front of the props; x along the ground, y up, the ground at y = 0; the blue line
// is the jump line); the character, the hero's model driven by anima::doodle::DoodlePerformer,
// performs each gesture as soon as it is recognized. Space plays a scripted demo sketch (drawn by
// the sketch synthesizer in real time; a headless run starts it by itself), K replays the sketch
// with its exact timing, J clears it. Z switches to 3D: the camera looks down on the ground and
// each gesture drawn over the scene is mapped as in the paper's §4.4 (start and end back-projected
// onto the ground, the rest onto the vertical plane through them); the character walks, jumps,
// leaps and flips along the resulting path, turning between gestures. The camera is fixed.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "anima/doodle/performer.h"
#include "anima/doodle/sketch_synth.h"
#include "hud.h"
#include "mode.h"
#include "world.h"

namespace game {
namespace {

using namespace anima::doodle;
using anima::SketchPoint;

constexpr size_t kMaxPoints = 20000;
constexpr float kStartX = -4.0f;  // where the demo sketch starts, world x
constexpr float kPlaneZ = 9.0f;   // the sketch plane z = kPlaneZ, in front of the props

class DoodleMode final : public GameMode {
 public:
  const char* name() const override { return "doodle"; }
  const char* keys() const override { return "Mouse draw  Space demo  K replay  J clear  Z 2D/3D"; }

  void init(World& w) override {
    points_.reserve(kMaxPoints);
    rays_.reserve(kMaxPoints);
    world_pts_.reserve(kMaxPoints);
    path_.reserve(1024);
    const CharacterAsset& a = w.content().characters[size_t(w.hero().asset)];
    asset_ = w.hero().asset;
    std::string err;
    auto perf = make_doodle_performer(a.model->skeleton(), {}, err);
    if (!perf) {
      error_ = "doodle: " + err;
      return;
    }
    performer_ = perf.get();
    character_ = std::make_unique<anima::Character>(*a.model, std::move(perf));
    // The scripted sketch: a cursive line of motions, drawn by the synthesizer.
    SketchSynth s(2026);
    s.set_style({});
    for (Motion m : {Motion::kWalk, Motion::kWalk, Motion::kLeap, Motion::kWalk, Motion::kFrontFlip,
                     Motion::kWalk, Motion::kHop, Motion::kStand, Motion::kJump, Motion::kBackFlip,
                     Motion::kShuffleTwoFeet, Motion::kSkate})
      s.add(m);
    demo_ = s.sample();
    if (demo_.size() > kMaxPoints) demo_.resize(kMaxPoints);
  }

  void enter(World&, const GameMode*) override { start(true); }

  void update(World& w, const InputState& in, float dt) override {
    if (!character_) return;
    // A fixed side view: undo this frame's orbit drag (World::update_camera applies it next).
    OrbitCamera& cam = w.camera();
    cam.yaw = anima::wrap_angle(kPi + in.drag.x * 0.006f);
    cam.pitch = (three_d_ ? 0.55f : 0.08f) - in.drag.y * 0.004f;
    cam.distance = three_d_ ? 11.0f : 6.5f;
    if (in.pressed(Key::kZ)) {
      three_d_ = !three_d_;
      start(false);
      settle_ = 3;  // the camera jumps: demo and pen wait for the new view
      return;
    }
    if (settle_ > 0) {
      --settle_;
      return;
    }
    if (in.pressed(Key::kSpace)) start(true);
    if (in.pressed(Key::kJ)) start(false);
    if (in.pressed(Key::kK) && !points_.empty()) {
      performer_->set_replay(true);
      character_->set_root({origin_, kPlaneZ}, kPi * 0.5f);
      clock_ = 0.0f;
      replaying_ = true;
    }
    clock_ += dt;
    if (three_d_) {
      update_3d(w, in);
    } else if (demo_on_) {
      while (demo_next_ < demo_.size() && demo_[demo_next_].t <= clock_) {
        SketchPoint p = demo_[demo_next_++];
        points_.push_back(p);
      }
      if (demo_next_ == demo_.size()) demo_on_ = false, complete_ = true;
    } else if (!replaying_) {
      // The pen: the cursor's ray onto the sketch plane, through the last frame's view.
      if (in.pen && in.screen.x > 0.0f && in.screen.y > 0.0f && points_.size() < kMaxPoints) {
        glm::vec2 p;
        if (unproject(w, in, p)) {
          if (points_.empty()) {
            origin_ = p.x;
            character_->set_root({origin_, kPlaneZ}, kPi * 0.5f);
          }
          points_.push_back({clock_, {p.x - origin_, p.y}});
          complete_ = false;
        }
      } else if (!points_.empty()) {
        complete_ = true;  // pen lifted: the stroke ends
      }
    }
    const anima::SketchTask task{points_, complete_ || replaying_};
    character_->update(dt, anima::Task(task));
  }

  CameraGoal camera(World& w) override {
    CameraGoal g;
    const glm::vec2 at = character_ ? character_->position() : glm::vec2(0.0f);
    g.focus = three_d_ ? glm::vec3(0.0f, 0.5f, 4.0f) : glm::vec3(at.x + 1.0f, 1.0f, kPlaneZ);
    g.subject_height = w.content().characters[size_t(asset_)].height;
    return g;
  }

  void build_frame(World& w, FrameBuilder& fb) override {
    if (!character_) return;
    const CharacterAsset& a = w.content().characters[size_t(asset_)];
    if (three_d_) {
      fb.character(a, character_->model_matrices(), world_3d(),
                   a.has_vertex_colors ? glm::vec3(1.0f) : glm::vec3(0.85f, 0.8f, 0.75f), true);
      for (size_t i = 1; i < world_pts_.size(); ++i)
        if (!stroke_break(i)) fb.line(world_pts_[i - 1], world_pts_[i], {1.0f, 0.45f, 0.2f, 1.0f});
      for (const PathSegment& p : path_)
        fb.line(p.start + glm::vec3(0, 0.01f, 0), p.start + p.dir * p.length + glm::vec3(0, 0.01f, 0),
                {0.2f, 0.4f, 1.0f, 1.0f});
      return;
    }
    fb.character(a, character_->model_matrices(), character_->world_matrix(),
                 a.has_vertex_colors ? glm::vec3(1.0f) : glm::vec3(0.85f, 0.8f, 0.75f), true);
    // The plane's ground and jump lines, then the sketch, coloured by recognized gesture.
    const float x0 = origin_ - 3.0f, x1 = origin_ + 14.0f, zline = kPlaneZ + 0.02f;
    fb.line({x0, 0.005f, zline}, {x1, 0.005f, zline}, {0.25f, 0.25f, 0.25f, 1.0f});
    const float hw = performer_->params().recognizer.h_walk;
    fb.line({x0, hw, zline}, {x1, hw, zline}, {0.45f, 0.55f, 1.0f, 0.9f});
    const auto gs = performer_->recognizer().gestures();
    size_t g = 0;
    static const glm::vec4 kColours[] = {{1.0f, 0.35f, 0.25f, 1.0f}, {0.25f, 0.55f, 1.0f, 1.0f},
                                         {0.2f, 0.85f, 0.35f, 1.0f}, {1.0f, 0.7f, 0.1f, 1.0f},
                                         {0.8f, 0.35f, 0.95f, 1.0f}};
    const int current = performer_->current();
    for (size_t i = 1; i < points_.size(); ++i) {
      while (g < gs.size() && int(i) > gs[g].last_point) ++g;
      glm::vec4 c(0.1f, 0.1f, 0.1f, 1.0f);
      if (g < gs.size() && int(i) > gs[g].first_point && gs[g].motion != Motion::kStand)
        c = int(g) == current ? glm::vec4(1.0f) : kColours[g % 5];
      const glm::vec2 p0 = points_[i - 1].position, p1 = points_[i].position;
      fb.line({p0.x + origin_, p0.y, zline}, {p1.x + origin_, p1.y, zline}, c);
    }
  }

  void hud_status(World&) override {
    if (!error_.empty()) {
      ImGui::TextUnformatted(error_.c_str());
      return;
    }
    const auto gs = performer_->recognizer().gestures();
    const anima::MethodStatus st = performer_->status();
    ImGui::Text("%s %s  %s", three_d_ ? "3D" : "2D", replaying_ ? "replay" : demo_on_ ? "demo sketch" : "live",
                st.state);
    ImGui::Text("points %zu  gestures %zu", points_.size(), gs.size());
    if (!gs.empty()) {
      const Gesture& last = gs.back();
      ImGui::Text("last: %s%s (%s)", motion_name(last.motion), last.backward ? " backward" : "",
                  last.tokens.data());
    } else {
      ImGui::TextDisabled("draw arcs, lines and loops on the plane");
    }
    ImGui::Text("live pauses %.2f s", performer_->paused_time());
  }

 private:
  void start(bool demo) {
    if (!character_) return;
    points_.clear();
    performer_->set_replay(false);
    clock_ = 0.0f;
    demo_on_ = demo;
    demo_next_ = 0;
    complete_ = false;
    replaying_ = false;
    origin_ = demo ? kStartX : 0.0f;
    character_->set_root({origin_, kPlaneZ}, kPi * 0.5f);  // facing +X: the plane's travel direction
    rays_.clear();
    world_pts_.clear();
    path_.clear();
    gesture_start_ = 0;
    unrolled_ = 0.0f;
    pen_was_down_ = false;
    dir_ = 0;
    if (three_d_) {
      origin_ = 0.0f;
      character_->set_root({0.0f, 0.0f}, kPi * 0.5f);  // the unrolled path runs along +X
    }
  }

  // ---- 3D (paper §4.4) ----
  struct Ray {
    float t;
    glm::vec2 px;     // screen position (pixels, y down) for the segmentation
    glm::vec3 o, d;   // the pen's ray in the world when it was drawn
    bool first;       // first point of a stroke
  };
  struct PathSegment {
    float x0;          // unrolled start
    glm::vec3 start;   // on the ground
    glm::vec3 dir;     // horizontal unit vector along the gesture
    float length;
    float yaw;
  };

  bool stroke_break(size_t i) const { return i < rays_.size() && rays_[i].first; }

  void update_3d(World& w, const InputState& in) {
    const glm::vec2 virtual_screen(1600.0f, 1600.0f);
    if (demo_on_) {
      if (demo3d_.empty()) make_demo_3d(w, virtual_screen);
      while (demo_next_ < demo3d_.size() && demo3d_[demo_next_].t <= clock_) add_ray(demo3d_[demo_next_++]);
      if (demo_next_ == demo3d_.size()) {
        demo_on_ = false;
        end_stroke_3d();
      }
    } else if (!replaying_) {
      if (in.pen && in.screen.x > 0.0f && rays_.size() < kMaxPoints) {
        Ray r{clock_, in.cursor, {}, {}, !pen_was_down_};
        if (view_ray(w.last_view(), in.cursor, in.screen, r.o, r.d)) add_ray(r);
        pen_was_down_ = true;
      } else if (pen_was_down_) {
        pen_was_down_ = false;
        end_stroke_3d();
      }
    }
  }

  // Segmentation in the image: a gesture ends where the pen turns from going down to going up
  // at a corner (the cusp between two arcs); a loop's smooth bottom is no end.
  void add_ray(const Ray& r) {
    if (r.first && !rays_.empty()) end_stroke_3d();
    if (r.first) gesture_start_ = rays_.size(), dir_ = 0;
    rays_.push_back(r);
    world_pts_.push_back(ground_point(r));
    const size_t i = rays_.size() - 1;
    if (i == gesture_start_) {
      ext_ = i;
      return;
    }
    const float y = -r.px.y, ye = -rays_[ext_].px.y;
    constexpr float kHysteresis = 6.0f;  // pixels
    if (dir_ >= 0 && y >= ye) {
      ext_ = i, dir_ = 1;
    } else if (dir_ <= 0 && y <= ye) {
      ext_ = i, dir_ = -1;
    } else if (std::fabs(y - ye) > kHysteresis) {
      if (dir_ < 0 && is_corner(ext_)) finish_gesture(ext_);
      dir_ = -dir_;
      ext_ = i;
    }
  }

  bool is_corner(size_t m) const {
    // The turn of the pen's direction across m, over about 6 pixels each side: a cusp turns by
    // 90 degrees or more there, a loop's bottom (tens of pixels across) by far less.
    size_t a = m, b = m;
    while (a > gesture_start_ && glm::length(rays_[a].px - rays_[m].px) < 6.0f) --a;
    while (b + 1 < rays_.size() && glm::length(rays_[b].px - rays_[m].px) < 6.0f) ++b;
    const glm::vec2 u = rays_[m].px - rays_[a].px, v = rays_[b].px - rays_[m].px;
    // The bottom of a loop moves against the direction of travel; a cusp between two gestures
    // moves with it.
    const float travel = rays_[m].px.x - rays_[gesture_start_].px.x;
    if (travel * (rays_[b].px.x - rays_[a].px.x) <= 0.0f) return false;
    if (glm::length(u) < 1e-3f || glm::length(v) < 1e-3f) return true;
    return glm::dot(glm::normalize(u), glm::normalize(v)) < 0.5f;  // turned by more than 60 degrees
  }

  static glm::vec3 ground_point(const Ray& r) {
    if (r.d.y > -1e-4f) return r.o + r.d * 50.0f;  // above the horizon: far away
    return r.o + r.d * (-r.o.y / r.d.y);
  }

  void end_stroke_3d() {
    if (rays_.size() > gesture_start_ + 1) finish_gesture(rays_.size() - 1);
    complete_ = true;
  }

  // Start and end onto the ground, the rest onto the vertical plane V through them; the points
  // in V's frame (u along the gesture, v up) continue the unrolled 2D sketch the performer reads.
  void finish_gesture(size_t end) {
    const size_t s0 = gesture_start_;
    gesture_start_ = end;
    if (end <= s0 + 1) return;
    const glm::vec3 S = ground_point(rays_[s0]), E = ground_point(rays_[end]);
    glm::vec3 d = E - S;
    d.y = 0.0f;
    float len = glm::length(d);
    // An in-place gesture (a stomp) keeps the last heading (V through S along it).
    const glm::vec3 dir = len > 0.1f ? d / len : (path_.empty() ? glm::vec3(1, 0, 0) : path_.back().dir);
    if (len <= 0.1f) len = 0.0f;
    const glm::vec3 n = glm::normalize(glm::cross(dir, glm::vec3(0, 1, 0)));
    const float x0 = unrolled_;
    for (size_t k = s0; k <= end; ++k) {
      const Ray& r = rays_[k];
      const float den = glm::dot(n, r.d);
      glm::vec3 X = std::fabs(den) > 1e-5f ? r.o + r.d * (glm::dot(n, S - r.o) / den) : S;
      if (k == s0) X = S;
      if (k == end) X = S + dir * len;
      world_pts_[k] = X;
      const float u = glm::dot(X - S, dir), v = std::max(0.0f, X.y);
      if (points_.size() < kMaxPoints) points_.push_back({r.t, {x0 + u, v}});
    }
    unrolled_ = x0 + len;
    if (path_.size() < path_.capacity())
      path_.push_back({x0, S, dir, len, std::atan2(dir.x, dir.z)});
    complete_ = false;
  }

  // Where the character stands: its unrolled x along the path; the heading turns to each
  // gesture's direction over its first 30 cm (the walker turns on its heel).
  glm::mat4 world_3d() const {
    const float x = character_->position().x;
    if (path_.empty()) return glm::mat4(1.0f);
    size_t i = 0;
    while (i + 1 < path_.size() && x >= path_[i + 1].x0) ++i;
    const PathSegment& p = path_[i];
    const glm::vec3 at = p.start + p.dir * std::clamp(x - p.x0, -0.5f, p.length + 0.5f);
    float yaw = p.yaw;
    if (i > 0) {
      const float f = std::clamp((x - p.x0) / 0.3f, 0.0f, 1.0f);
      yaw = path_[i - 1].yaw + anima::wrap_angle(p.yaw - path_[i - 1].yaw) * f;
    }
    glm::mat4 m = glm::mat4_cast(anima::quat_from_yaw(yaw));
    m[3] = glm::vec4(at.x, 0.0f, at.z, 1.0f);
    return m;
  }

  // The 3D demo: synthesized gestures placed on vertical planes along a zig-zag path over the
  // ground, projected through the camera into a virtual screen, then processed like pen input.
  void make_demo_3d(World& w, glm::vec2 screen) {
    SketchSynth s(7);
    s.set_style({});
    const Motion seq[] = {Motion::kWalk, Motion::kWalk, Motion::kLeap, Motion::kWalk,
                          Motion::kFrontFlip, Motion::kWalk, Motion::kWalk, Motion::kJump};
    for (Motion m : seq) s.add(m, false, 1);
    const std::vector<SketchPoint> pts = s.sample();
    const SceneView& v = w.last_view();
    glm::vec3 at(-3.0f, 0.0f, 6.0f);
    float yaw = kPi * 0.5f + 0.25f;  // towards +X, a little towards the camera
    size_t k = 0;
    bool first = true;
    int g = 0;
    for (const Label& l : s.labels()) {
      while (k < pts.size() && pts[k].t < l.t0) ++k;
      if (k >= pts.size()) break;
      const glm::vec3 dir(std::sin(yaw), 0.0f, std::cos(yaw));
      const float x_start = pts[k].position.x;
      float x_end = x_start;
      for (; k < pts.size() && pts[k].t <= l.t1; ++k) {
        const glm::vec3 X = at + dir * (pts[k].position.x - x_start) + glm::vec3(0, pts[k].position.y, 0);
        const glm::vec4 c = v.proj * v.view * glm::vec4(X, 1.0f);
        const glm::vec2 px((c.x / c.w * 0.5f + 0.5f) * screen.x, (c.y / c.w * 0.5f + 0.5f) * screen.y);
        Ray r{pts[k].t, px, {}, {}, first};
        if (view_ray(v, px, screen, r.o, r.d)) demo3d_.push_back(r);
        first = false;
        x_end = pts[k].position.x;
      }
      at += dir * (x_end - x_start);
      // Mostly across the view (gestures towards the camera lose their vertical turns, the
      // paper's own limitation), turning left and right by 0.5 rad between gestures.
      yaw = kPi * 0.5f + (++g % 2 ? -0.25f : 0.25f);
    }
  }

  bool unproject(World& w, const InputState& in, glm::vec2& out) const {
    glm::vec3 o, d;
    if (!view_ray(w.last_view(), in.cursor, in.screen, o, d)) return false;
    if (std::fabs(d.z) < 1e-6f) return false;
    const float s = (kPlaneZ - o.z) / d.z;
    if (s < 0.0f) return false;
    const glm::vec3 hit = o + s * d;
    out = {hit.x, std::max(0.0f, hit.y)};
    return true;
  }

  int asset_ = 0;
  std::string error_;
  std::unique_ptr<anima::Character> character_;
  DoodlePerformer* performer_ = nullptr;  // owned by character_
  std::vector<SketchPoint> points_, demo_;
  size_t demo_next_ = 0;
  bool three_d_ = false;
  int settle_ = 0;
  std::vector<Ray> rays_, demo3d_;
  std::vector<glm::vec3> world_pts_;
  std::vector<PathSegment> path_;
  size_t gesture_start_ = 0, ext_ = 0;
  int dir_ = 0;
  float unrolled_ = 0.0f;
  bool pen_was_down_ = false;
  bool demo_on_ = false, complete_ = false, replaying_ = false;
  float clock_ = 0.0f, origin_ = 0.0f;
};

}  // namespace

std::unique_ptr<GameMode> make_doodle_mode() { return std::make_unique<DoodleMode>(); }

}  // namespace game
