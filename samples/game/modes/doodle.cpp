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

#include "anima/doodle/character_sketch.h"
#include "anima/doodle/performer.h"
#include "anima/doodle/sketch3d.h"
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
  const char* keys() const override {
    return "Mouse draw  Space demo  K replay  J clear  Z 2D/3D  X draw a character (X again: build; none drawn: the "
           "demo character; X: back to the hero)";
  }

  void init(World& w) override {
    points_.reserve(kMaxPoints);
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
    if (in.pressed(Key::kX) && !three_d_) {
      character_key();
      return;
    }
    if (sketching_) {
      sketch_character(w, in);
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
      const auto pts = map_.world_points();
      const auto rays = map_.rays();
      for (size_t i = 1; i < pts.size(); ++i)
        if (!rays[i].first) fb.line(pts[i - 1], pts[i], {1.0f, 0.45f, 0.2f, 1.0f});
      for (const PathSegment& p : map_.path())
        fb.line(p.start + glm::vec3(0, 0.01f, 0), p.start + p.dir * p.length + glm::vec3(0, 0.01f, 0),
                {0.2f, 0.4f, 1.0f, 1.0f});
      return;
    }
    if (drawn_active_) {
      draw_drawn(fb);
    } else {
      fb.character(a, character_->model_matrices(), character_->world_matrix(),
                   a.has_vertex_colors ? glm::vec3(1.0f) : glm::vec3(0.85f, 0.8f, 0.75f), true);
    }
    // The strokes of a character being drawn, on the plane.
    for (const auto& st : char_strokes_)
      for (size_t i = 1; i < st.size(); ++i)
        fb.line({st[i - 1].x, st[i - 1].y, kPlaneZ + 0.02f}, {st[i].x, st[i].y, kPlaneZ + 0.02f}, {0.1f, 0.1f, 0.1f, 1.0f});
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
    if (sketching_) {
      ImGui::Text("drawing a character: %zu of 7 link strokes (then annotations); X builds it", char_strokes_.size());
      ImGui::TextDisabled("none drawn: X uses the demo character");
      return;
    }
    if (!char_error_.empty()) ImGui::TextUnformatted(char_error_.c_str());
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
    map_.reset();
    pen_was_down_ = false;
    if (three_d_) {
      origin_ = 0.0f;
      character_->set_root({0.0f, 0.0f}, kPi * 0.5f);  // the unrolled path runs along +X
    }
  }

  // ---- The drawn character (paper §3, character_sketch.h) ----
  // X: start drawing (strokes on the plane); X again: build the armature from the strokes (the
  // demo character when none were drawn) and perform with it; X once more: back to the hero.
  void character_key() {
    if (drawn_active_) {
      character_ = std::move(hero_);  // the drawn character goes before its model
      performer_ = hero_performer_;
      drawn_model_.reset();
      drawn_.reset();
      drawn_active_ = false;
      start(true);
      return;
    }
    if (!sketching_) {
      sketching_ = true;
      char_strokes_.clear();
      char_error_.clear();
      return;
    }
    sketching_ = false;
    std::vector<std::vector<glm::vec2>> strokes = char_strokes_;
    char_strokes_.clear();
    if (strokes.empty()) {
      const Link order[] = {Link::kHead, Link::kTorso, Link::kUpperArm, Link::kLowerArm, Link::kUpperLeg,
                            Link::kLowerLeg, Link::kFoot};
      strokes = draw_character(order, 1.0f, 1.0f, true, 11);
    } else {
      // Drawn on the plane: the lowest point is the ground, x from the drawing's middle.
      glm::vec2 lo(1e9f);
      for (const auto& st : strokes)
        for (const glm::vec2& q : st) lo = glm::min(lo, q);
      for (auto& st : strokes)
        for (glm::vec2& q : st) q -= glm::vec2(lo.x, lo.y);
    }
    auto drawn = std::make_unique<SketchedCharacter>();
    if (std::string e = build_character(strokes, {}, *drawn); !e.empty()) {
      char_error_ = "character: " + e;
      return;
    }
    std::vector<anima::Clip> clips{anima::clip_from_rest_pose(drawn->skeleton, "rest", 2, 30.0f)};
    auto model = anima::CharacterModel::create("drawn", drawn->skeleton, std::move(clips));
    std::string err;
    auto perf = model ? make_doodle_performer(drawn->skeleton, {}, err) : nullptr;
    if (!model || !perf) {
      char_error_ = "character: " + (model ? err : model.error().message);
      return;
    }
    drawn_ = std::move(drawn);
    drawn_model_ = std::make_unique<anima::CharacterModel>(std::move(*model));
    DoodlePerformer* p = perf.get();
    auto c = std::make_unique<anima::Character>(*drawn_model_, std::move(perf));
    hero_ = std::move(character_);
    hero_performer_ = performer_;
    character_ = std::move(c);
    performer_ = p;
    drawn_active_ = true;
    char_error_.clear();
    start(true);
  }

  void sketch_character(World& w, const InputState& in) {
    glm::vec2 p;
    if (in.pen && in.screen.x > 0.0f && unproject(w, in, p)) {
      if (!pen_was_down_) char_strokes_.emplace_back();
      if (char_strokes_.back().size() < 4096) char_strokes_.back().push_back(p);
      pen_was_down_ = true;
    } else {
      pen_was_down_ = false;
    }
  }

  // The drawn character: its strokes on its bones, each point in its joint's frame.
  void draw_drawn(FrameBuilder& fb) const {
    const glm::mat4 world = character_->world_matrix();
    const auto model = character_->model_matrices();
    for (const SketchedCharacter::Drawing& d : drawn_->drawings) {
      const glm::vec4 colour = d.annotation ? glm::vec4(0.1f, 0.9f, 0.9f, 1.0f) : glm::vec4(0.95f, 0.95f, 0.9f, 1.0f);
      glm::vec3 prev(0.0f);
      for (size_t i = 0; i < d.local.size(); ++i) {
        const glm::vec3 q = glm::vec3(world * model[size_t(d.joint[i])] * glm::vec4(d.local[i], 1.0f));
        if (i > 0) fb.line(prev, q, colour);
        prev = q;
      }
    }
  }

  // ---- 3D (paper §4.4): anima::doodle::Sketch3D maps the pen's rays (sketch3d.h) ----
  void update_3d(World& w, const InputState& in) {
    const glm::vec2 virtual_screen(1600.0f, 1600.0f);
    if (demo_on_) {
      if (demo3d_.empty()) make_demo_3d(w, virtual_screen);
      while (demo_next_ < demo3d_.size() && demo3d_[demo_next_].t <= clock_) map_.add(demo3d_[demo_next_++]);
      if (demo_next_ == demo3d_.size()) {
        demo_on_ = false;
        map_.end_stroke();
      }
    } else if (!replaying_) {
      if (in.pen && in.screen.x > 0.0f) {
        PenRay r;
        r.t = clock_;
        r.px = in.cursor;
        r.first = !pen_was_down_;
        if (view_ray(w.last_view(), in.cursor, in.screen, r.origin, r.dir)) map_.add(r);
        pen_was_down_ = true;
      } else if (pen_was_down_) {
        pen_was_down_ = false;
        map_.end_stroke();
      }
    }
    points_.assign(map_.points().begin(), map_.points().end());
    complete_ = map_.complete();
  }

  // Where the character stands: its place along the unrolled path, turning on its heel.
  glm::mat4 world_3d() const {
    glm::vec3 at;
    float yaw;
    map_.place(performer_->sketch_x(), at, yaw);
    glm::mat4 m = glm::mat4_cast(anima::quat_from_yaw(yaw));
    m[3] = glm::vec4(at.x, 0.0f, at.z, 1.0f);
    return m;
  }

  // The 3D demo: synthesized gestures placed on vertical planes along a zig-zag path over the
  // ground (place_sketch), projected through the camera into a virtual screen, then processed
  // like pen input. Mostly across the view (gestures towards the camera lose their vertical
  // turns, the paper's own limitation), turning left and right by 0.5 rad between gestures.
  void make_demo_3d(World& w, glm::vec2 screen) {
    SketchSynth s(7);
    s.set_style({});
    const Motion seq[] = {Motion::kWalk, Motion::kWalk, Motion::kLeap, Motion::kWalk,
                          Motion::kFrontFlip, Motion::kWalk, Motion::kWalk, Motion::kJump};
    for (Motion m : seq) s.add(m, false, 1);
    std::vector<float> yaws;
    for (size_t k = 0; k < s.labels().size(); ++k) yaws.push_back(kPi * 0.5f + (k % 2 ? -0.25f : 0.25f));
    const std::vector<glm::vec4> pts = place_sketch(s.sample(), s.labels(), glm::vec3(-3.0f, 0.0f, 6.0f), yaws);
    const SceneView& v = w.last_view();
    for (size_t k = 0; k < pts.size(); ++k) {
      const glm::vec4 c = v.proj * v.view * glm::vec4(pts[k].y, pts[k].z, pts[k].w, 1.0f);
      PenRay r;
      r.t = pts[k].x;
      r.px = {(c.x / c.w * 0.5f + 0.5f) * screen.x, (c.y / c.w * 0.5f + 0.5f) * screen.y};
      r.first = k == 0;
      if (view_ray(v, r.px, screen, r.origin, r.dir)) demo3d_.push_back(r);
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
  // The drawn character: the hero waits in hero_ while it performs.
  std::unique_ptr<anima::Character> hero_;
  DoodlePerformer* hero_performer_ = nullptr;
  std::unique_ptr<SketchedCharacter> drawn_;
  std::unique_ptr<anima::CharacterModel> drawn_model_;
  std::vector<std::vector<glm::vec2>> char_strokes_;
  std::string char_error_;
  bool sketching_ = false, drawn_active_ = false;
  std::vector<SketchPoint> points_, demo_;
  size_t demo_next_ = 0;
  bool three_d_ = false;
  int settle_ = 0;
  Sketch3D map_;  // the 3D mapping (its own buffers, reserved once)
  std::vector<PenRay> demo3d_;
  bool pen_was_down_ = false;
  bool demo_on_ = false, complete_ = false, replaying_ = false;
  float clock_ = 0.0f, origin_ = 0.0f;
};

}  // namespace

std::unique_ptr<GameMode> make_doodle_mode() { return std::make_unique<DoodleMode>(); }

}  // namespace game
