// Motion doodles ("doodle"): draw a character's motion with the mouse on a side-view plane and
// watch it performed live as it is drawn (Thorne et al. 2004; docs/doodles.md). The left button
// draws on a vertical plane (z = 9 m, in front of the props; x along the ground, y up, the ground at y = 0; the blue line
// is the jump line); the character, the hero's model driven by anima::doodle::DoodlePerformer,
// performs each gesture as soon as it is recognized. Space plays a scripted demo sketch (drawn by
// the sketch synthesizer in real time; a headless run starts it by itself), K replays the sketch
// with its exact timing, J clears it. The camera is fixed to the side view.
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
  const char* keys() const override { return "Mouse draw  Space demo  K replay  J clear"; }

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
    cam.pitch = 0.08f - in.drag.y * 0.004f;
    cam.distance = 6.5f;
    if (in.pressed(Key::kSpace)) start(true);
    if (in.pressed(Key::kJ)) start(false);
    if (in.pressed(Key::kK) && !points_.empty()) {
      performer_->set_replay(true);
      character_->set_root({origin_, kPlaneZ}, kPi * 0.5f);
      clock_ = 0.0f;
      replaying_ = true;
    }
    clock_ += dt;
    if (demo_on_) {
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
    g.focus = {at.x + 1.0f, 1.0f, kPlaneZ};
    g.subject_height = w.content().characters[size_t(asset_)].height;
    return g;
  }

  void build_frame(World& w, FrameBuilder& fb) override {
    if (!character_) return;
    const CharacterAsset& a = w.content().characters[size_t(asset_)];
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
    ImGui::Text("%s  %s", replaying_ ? "replay" : demo_on_ ? "demo sketch" : "live", st.state);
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
  }

  bool unproject(World& w, const InputState& in, glm::vec2& out) const {
    const SceneView& v = w.last_view();
    const glm::mat4 inv = glm::inverse(v.proj * v.view);
    const glm::vec2 ndc(2.0f * in.cursor.x / in.screen.x - 1.0f, 2.0f * in.cursor.y / in.screen.y - 1.0f);
    glm::vec4 a = inv * glm::vec4(ndc, 0.0f, 1.0f), b = inv * glm::vec4(ndc, 1.0f, 1.0f);
    if (std::fabs(a.w) < 1e-9f || std::fabs(b.w) < 1e-9f) return false;
    const glm::vec3 p = glm::vec3(a) / a.w, q = glm::vec3(b) / b.w;
    const float dz = q.z - p.z;
    if (std::fabs(dz) < 1e-6f) return false;
    const float s = (kPlaneZ - p.z) / dz;
    if (s < 0.0f) return false;
    const glm::vec3 hit = p + s * (q - p);
    out = {hit.x, std::max(0.0f, hit.y)};
    return true;
  }

  int asset_ = 0;
  std::string error_;
  std::unique_ptr<anima::Character> character_;
  DoodlePerformer* performer_ = nullptr;  // owned by character_
  std::vector<SketchPoint> points_, demo_;
  size_t demo_next_ = 0;
  bool demo_on_ = false, complete_ = false, replaying_ = false;
  float clock_ = 0.0f, origin_ = 0.0f;
};

}  // namespace

std::unique_ptr<GameMode> make_doodle_mode() { return std::make_unique<DoodleMode>(); }

}  // namespace game
