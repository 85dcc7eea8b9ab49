// Path following ("path_follow", docs/segments.md): the player draws a path on the ground with a
// pen (the mouse: with the left button held the pen follows the cursor's point on the ground, at
// most kMousePace; or WASD / the left stick move it at walking pace; where it moves fast, the path
// asks for a fast walk: spacing encodes speed) and the character walks it live, interpreted by the
// streaming fixed-lag variant of example-based control (anima/segments/stream.h) over a walk
// database built at start-up from the character's own walk clips (anima-bake's default walk
// database). Untouched, the pen draws a slow S curve by itself. The character trails the pen by
// the stream's lag plus one segment; committed segments are played with a short blend at each
// boundary (a causal version of the offline boundary smoothing); that pose drives a Character
// whose constraints stage is the constraints module's foot-skate cleanup (FootCleanup, automatic
// contacts), so planted feet stay planted; Z toggles it.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "anima/bake/segments/build.h"
#include "anima/character/character.h"
#include "anima/constraints/foot_cleanup.h"
#include "anima/segments/stream.h"
#include "input.h"
#include "mode.h"
#include "world.h"

namespace game {
namespace {

namespace sg = anima::segments;
namespace bs = anima::bake::segments;

constexpr float kSolveRate = 10.0f;       // Hz, as the paper's walk
constexpr float kBlend = 0.25f;           // s of boundary blend
constexpr int kTrail = 600;               // pen samples kept for drawing (60 s)
constexpr int kPlacements = 64;
constexpr float kMousePace = 2.0f;        // m/s: the mouse pen's speed limit (a fast walk)

// The played pose (world space, written by the mode each frame) as the character's method: the
// character keeps yaw 0, its root follows the pose's root on the ground, so that
// Character::update runs the constraints stage (the foot cleanup) on it.
class PlacedPose final : public anima::MotionMethod {
 public:
  explicit PlacedPose(const std::vector<anima::Transform>& pose) : pose_(&pose) {}
  const char* name() const override { return "segment playback"; }
  void reset() override {}
  bool advance(float, const anima::Task&, const anima::RootState& root, std::span<anima::Transform> local,
               anima::RootDelta& delta) override {
    if (local.size() != pose_->size() || pose_->empty()) return false;
    std::copy(pose_->begin(), pose_->end(), local.begin());
    const glm::vec2 at((*pose_)[0].translation.x, (*pose_)[0].translation.z);
    local[0].translation -= glm::vec3(at.x, 0.0f, at.y);
    delta.translation = at - root.position;  // yaw 0: heading frame = world axes
    delta.yaw = -root.yaw;
    return true;
  }
  anima::MethodStatus status() const override {
    anima::MethodStatus st;
    st.state = "play";
    return st;
  }

 private:
  const std::vector<anima::Transform>* pose_;
};

class PathFollowMode final : public GameMode {
 public:
  const char* name() const override { return "path_follow"; }
  const char* keys() const override { return "mouse (left button) / WASD / stick draw the path  Z foot cleanup  E restart"; }

  void init(World& w) override {
    // The first character with walk clips and the joints a walk database needs.
    const Content& content = w.content();
    for (size_t i = 0; i < content.characters.size() && asset_ < 0; ++i) {
      const auto& m = *content.characters[i].model;
      auto built = bs::default_walk_database(m.skeleton(), m.clips(), {});
      if (!built) {
        error_ = built.error().message;
        continue;
      }
      asset_ = int(i);
      db_ = std::move(built->db);
      clips_ = std::move(built->clips.clips);
    }
    if (asset_ < 0) return;
    auto in = sg::Interpreter::create(db_, kSolveRate, 0.2f);
    if (!in) {
      error_ = in.error().message, asset_ = -1;
      return;
    }
    interpreter_ = std::move(*in);
    sg::StreamOptions so;
    so.solve.beam_width = 0.5f;
    auto s = sg::StreamingInterpreter::create(*interpreter_, so);
    if (!s) {
      error_ = s.error().message, asset_ = -1;
      return;
    }
    stream_ = std::move(*s);
    const anima::CharacterModel& model = *content.characters[size_t(asset_)].model;
    const anima::Skeleton& sk = model.skeleton();
    if (auto legs = anima::constraints::FootCleanup::find_legs(sk)) {
      if (auto c = anima::constraints::FootCleanup::create(sk, *legs)) cleanup_ = std::move(*c);
    }
    character_.emplace(model, std::make_unique<PlacedPose>(pose_));
    const size_t J = size_t(content.characters[size_t(asset_)].model->skeleton().joint_count());
    pose_.resize(J), from_.resize(J), to_.resize(J);
    trail_.resize(kTrail);
    placements_.resize(kPlacements);
  }

  void enter(World&, const GameMode*) override { restart(); }

  void update(World& w, const InputState& in, float dt) override {
    if (asset_ < 0) return;
    if (in.pressed(Key::kE)) restart();
    if (in.pressed(Key::kZ)) {
      cleanup_on_ = !cleanup_on_;
      if (cleanup_) cleanup_->reset();
    }
    // The pen: keys or stick, world axes (+z forward, +x left); untouched, an S curve at 1.2 m/s.
    glm::vec2 dir{0.0f};
    if (in.down(Key::kW)) dir.y += 1.0f;
    if (in.down(Key::kS)) dir.y -= 1.0f;
    if (in.down(Key::kA)) dir.x += 1.0f;
    if (in.down(Key::kD)) dir.x -= 1.0f;
    dir += glm::vec2(-in.left_stick.x, in.left_stick.y);
    glm::vec2 hit;
    if (in.pen && ground_point(w, in, hit)) {
      // The mouse: toward the cursor's ground point, at most kMousePace. The left drag would
      // orbit the camera too (World::update_camera, next): undo that while drawing.
      manual_ = true;
      OrbitCamera& cam = w.camera();
      cam.yaw = anima::wrap_angle(cam.yaw + in.drag.x * 0.006f);
      cam.pitch -= in.drag.y * 0.004f;
      const glm::vec2 to = hit - pen_;
      const float d = glm::length(to), step = kMousePace * dt;
      pen_ = d > step ? pen_ + to * (step / d) : hit;
    } else {
      if (glm::length(dir) > 1e-3f) manual_ = true;
      if (!manual_) {
        dir = {std::sin(0.5f * clock_) * 0.8f, 1.0f};
      }
      const float len = glm::length(dir);
      if (len > 1e-3f) pen_ += dir / std::max(len, 1.0f) * (manual_ ? 1.4f : 1.2f) * dt;
    }
    clock_ += dt;
    // Sample the pen at the solve rate and stream each sample's hip-like control frame.
    while (clock_ >= float(samples_) / kSolveRate) {
      trail_[size_t(samples_ % kTrail)] = pen_;
      const glm::vec2 prev = samples_ > 0 ? trail_[size_t((samples_ - 1) % kTrail)] : pen_ - glm::vec2(0, 0.01f);
      const float pts[4] = {prev.x, prev.y, pen_.x, pen_.y};
      float control[12];
      sg::control_from_path(pts, db_.hip_separation, control);
      stream_->push(std::span<const float>(control + 6, 6));
      ++samples_;
      sg::Placement p;
      while (stream_->pop(p)) {
        placements_[size_t(committed_ % kPlacements)] = p;
        ++committed_;
      }
    }
    // Play the committed segments: time in solve frames, never past what is committed.
    if (committed_ > 0) {
      const float end = float(placements_[size_t((committed_ - 1) % kPlacements)].end);
      play_ = std::min(play_ + dt * kSolveRate, end);
      waiting_ = play_ >= end;
      play_pose();
      // The character: the played pose, then its constraints stage (planted feet stay planted).
      character_->set_constraint(cleanup_ && cleanup_on_ ? &*cleanup_ : nullptr);
      if (!character_->update(dt, anima::Task{}) && cleanup_) cleanup_->reset();
    }
  }

  CameraGoal camera(World& w) override {
    CameraGoal g;
    g.focus = focus_;
    if (asset_ >= 0) g.subject_height = w.content().characters[size_t(asset_)].height;
    g.frame = !framed_;
    framed_ = true;
    return g;
  }

  void build_frame(World& w, FrameBuilder& fb) override {
    // The pen's trail and the pen itself.
    const int first = std::max(0, samples_ - kTrail + 1);
    for (int i = first + 1; i < samples_; ++i) {
      const glm::vec2 a = trail_[size_t((i - 1) % kTrail)], b = trail_[size_t(i % kTrail)];
      fb.line({a.x, 0.02f, a.y}, {b.x, 0.02f, b.y}, {1.0f, 0.8f, 0.2f, 1.0f});
    }
    fb.line({pen_.x, 0.0f, pen_.y}, {pen_.x, 0.5f, pen_.y}, {1.0f, 0.3f, 0.2f, 1.0f});
    if (asset_ < 0 || committed_ == 0) return;
    const CharacterAsset& a = w.content().characters[size_t(asset_)];
    // The renderer takes a world transform at the character (it picks the level of detail from
    // it) and the joints relative to it: the character's heading frame and model matrices.
    const glm::vec2 root = character_->position();
    glm::mat4 place(1.0f);
    place[3] = glm::vec4(root.x, 0.0f, root.y, 1.0f);
    fb.character(a, character_->model_matrices(), place, glm::vec3(0.75f, 0.85f, 1.0f));
    focus_ = glm::vec3(root.x, 0.55f * a.height, root.y);
  }

  void hud_status(World&) override {
    if (asset_ < 0) {
      ImGui::TextWrapped("no walk database: %s", error_.c_str());
      return;
    }
    ImGui::Text("%s pen, %d segments committed, lag %.1f s%s", manual_ ? "your" : "auto", committed_,
                (float(samples_) - play_) / kSolveRate, waiting_ ? " (waiting)" : "");
    ImGui::Text("character at (%.1f, %.1f), pen at (%.1f, %.1f)", double(focus_.x), double(focus_.z), double(pen_.x),
                double(pen_.y));
    int planted = 0;
    if (cleanup_) {
      for (int l = 0; l < cleanup_->leg_count(); ++l) planted += cleanup_->contact(l, 0).locked || cleanup_->contact(l, 1).locked;
    }
    ImGui::Text("foot cleanup %s (Z): %d feet planted", !cleanup_ ? "unavailable" : cleanup_on_ ? "on" : "off", planted);
    ImGui::Text("database: %zu segments, %d pairs at %.0f Hz", db_.segments.size(),
                interpreter_ ? interpreter_->pair_count() : 0, double(kSolveRate));
  }

 private:
  void restart() {
    if (stream_) stream_->reset();
    if (cleanup_) cleanup_->reset();
    if (character_) character_->set_root({0.0f, 0.0f}, 0.0f);
    pen_ = {0.0f, 0.0f};
    clock_ = play_ = 0.0f;
    samples_ = committed_ = 0;
    current_ = -1;
    manual_ = waiting_ = has_blend_ = false;
    framed_ = false;
  }

  // The played pose (world space) at play_: the committed placement covering it, blended out of
  // the previous one over kBlend.
  void play_pose() {
    // The placement covering play_ (the oldest kept first).
    int k = std::max(0, committed_ - kPlacements);
    while (k + 1 < committed_ && float(placements_[size_t(k % kPlacements)].end) < play_) ++k;
    const sg::Placement& p = placements_[size_t(k % kPlacements)];
    const float u = std::clamp((play_ - float(p.start)) / float(std::max(1, p.end - p.start)), 0.0f, 1.0f);
    sample(p, u, pose_);
    // Blend out of the previous segment's end pose over kBlend seconds.
    if (k != current_) {
      if (current_ >= 0 && k > 0) {
        sample(placements_[size_t((k - 1) % kPlacements)], 1.0f, from_);
        sample(p, 0.0f, to_);
        has_blend_ = true;
      } else {
        has_blend_ = false;
      }
      current_ = k;
    }
    const float since = (play_ - float(p.start)) / kSolveRate;
    if (has_blend_ && since < kBlend) {
      const float fade = 1.0f - since / kBlend;
      for (size_t j = 0; j < pose_.size(); ++j) {
        pose_[j].translation += (from_[j].translation - to_[j].translation) * fade;
        const glm::quat off = from_[j].rotation * glm::inverse(to_[j].rotation);
        pose_[j].rotation = glm::normalize(anima::quat_slerp(glm::quat(1, 0, 0, 0), off, fade) * pose_[j].rotation);
      }
    }
  }

  // The cursor's ray (through the last frame's view) onto the ground plane y = 0.
  static bool ground_point(World& w, const InputState& in, glm::vec2& out) {
    glm::vec3 o, d;
    if (!view_ray(w.last_view(), in.cursor, in.screen, o, d)) return false;
    if (!(o.y > 0.0f && d.y < 0.0f)) return false;  // looking up or level: the ray misses the ground
    const glm::vec3 hit = o - (o.y / d.y) * d;
    if (!std::isfinite(hit.x) || !std::isfinite(hit.z)) return false;
    out = {hit.x, hit.z};
    return true;
  }

  // The placement's source pose at u in [0, 1], root placed in the world.
  void sample(const sg::Placement& p, float u, std::vector<anima::Transform>& out) const {
    const sg::Segment& g = db_.segments[size_t(p.segment)];
    const anima::Clip& c = clips_[g.clip];
    anima::clip_sample(c, (float(g.start) + u * float(g.frames - 1)) / c.sample_rate(), out);
    out[0].translation = p.transform.apply(out[0].translation);
    out[0].rotation = glm::normalize(anima::quat_from_yaw(p.transform.yaw()) * out[0].rotation);
  }

  int asset_ = -1;
  std::string error_;
  sg::SegmentDatabase db_;
  std::vector<anima::Clip> clips_;
  std::optional<sg::Interpreter> interpreter_;
  std::optional<sg::StreamingInterpreter> stream_;
  std::optional<anima::constraints::FootCleanup> cleanup_;
  bool cleanup_on_ = true;
  std::vector<anima::Transform> pose_, from_, to_;  // pose_: what the character's method plays
  std::optional<anima::Character> character_;
  std::vector<glm::vec2> trail_;
  std::vector<sg::Placement> placements_;
  glm::vec2 pen_{0.0f};
  float clock_ = 0.0f, play_ = 0.0f;
  int samples_ = 0, committed_ = 0, current_ = -1;
  bool manual_ = false, waiting_ = false, has_blend_ = false, framed_ = false;
  glm::vec3 focus_{0.0f, 1.0f, 0.0f};
};

}  // namespace

std::unique_ptr<GameMode> make_path_follow_mode() { return std::make_unique<PathFollowMode>(); }

}  // namespace game
