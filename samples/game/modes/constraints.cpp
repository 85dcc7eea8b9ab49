// Runtime constraints ("constraints"): the paper's Fig. 8 cases on a controller's output (Levine
// et al. 2012 §6.1-6.2, docs/constraints.md). One character runs through anima::Character with an
// anima::constraints::ConstraintStage: the conditional mean of the latent walk controller's model
// given the pose displayed last frame, then the foot-skate cleanup, then the constrained pose
// solve. W/S (or the HUD) pick a scene, Q toggles the cleanup, E the scene's constraint, Z the
// conditional mean:
//   1 foot-skate cleanup on the walk controller (the planted feet drawn as green markers)
//   2 hands on hips while the walk controller walks (Fig. 8c)
//   3 the walk controller pointing its right forearm at a target circling it (Fig. 8d)
//   4 punching with the left hand holding a pole (Fig. 8b)
//   5 punching a cylinder without penetrating it (Fig. 8a)
// The walking scenes use the hero's latent walk controller (CharacterAsset::locomotion().walk:
// walk_policy.anpk of the default content), steered to a new heading every 3 s (drawn as an
// orange arrow on the ground); without one they play the walk clip. The punches run on the punch
// controller (the strike policy in punch_policy.anpk beside the character's pack, read here with
// control::read_pack_policy) with a StrikeTask aimed at the cylinder's axis, or at a point beside
// the pole; the stage's conditional mean then comes from the strikes model. Without that pack
// they play the punch_forward clip. The HUD's "gain floor" is the stage's min_gain (0: the
// paper's conditional gain). The pole, the cylinder and the aim target are magenta lines, the
// strike target an orange cross.
#include <imgui.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "anima/character/character.h"
#include "anima/constraints/constraint_stage.h"
#include "anima/control/controller.h"
#include "anima/control/policy.h"
#include "anima/core/pack.h"
#include "anima/core/pose.h"
#include "hud.h"
#include "mode.h"
#include "world.h"

namespace game {
namespace {

namespace ac = anima::constraints;

constexpr glm::vec4 kPropColour{1.0f, 0.1f, 0.9f, 1.0f};   // magenta: the pole, cylinder, target
constexpr glm::vec4 kLockColour{0.1f, 1.0f, 0.2f, 1.0f};   // green: planted feet

// Orange: the controller's task (the walk's heading, the punch's strike target).
constexpr glm::vec4 kHeadingColour{1.0f, 0.45f, 0.0f, 1.0f};

enum Scene { kCleanup, kHips, kPoint, kPole, kCylinder, kSceneCount };
constexpr const char* kSceneNames[kSceneCount] = {"foot-skate cleanup", "hands on hips",
                                                  "pointing at a target", "punch, hand on a pole",
                                                  "punch without penetrating"};

class ConstraintsMode final : public GameMode {
 public:
  const char* name() const override { return "constraints"; }
  const char* keys() const override {
    return "W/S scene  Q cleanup on/off  E constraint on/off  Z conditional mean on/off";
  }

  void init(World& w) override {
    asset_ = w.hero().asset;
    const CharacterAsset& a = w.content().characters[size_t(asset_)];
    const anima::CharacterModel& m = *a.model;
    const anima::Skeleton& s = m.skeleton();
    model_.resize(size_t(s.joint_count()));
    if (auto stage = ac::ConstraintStage::create(s)) stage_.emplace(std::move(stage).value());
    // The content's walk policy (CharacterAsset::controllers, loaded from walk_policy.anpk).
    policy_ = a.locomotion().walk;
    for (const CharacterAsset::Controller& c : a.controllers) {
      if (c.policy.get() == policy_) policy_source_ = c.source + ": PLCY '" + c.name + "'";
    }
    hips_ = s.find("Hips");
    lhand_ = s.find("LeftHand"), rhand_ = s.find("RightHand");
    rforearm_ = s.find("RightLowerArm");
    walk_ = std::max(m.find_clip("walk"), 0);
    punch_ = m.find_clip("punch_forward");
    if (punch_ < 0) punch_ = walk_;
    load_punch_policy(a);
  }

  void enter(World& w, const GameMode*) override { start(w, scene_); }

  void update(World& w, const InputState& in, float dt) override {
    if (in.pressed(Key::kS) || in.pressed(Key::kDown)) start(w, (scene_ + 1) % kSceneCount);
    if (in.pressed(Key::kW) || in.pressed(Key::kUp)) start(w, (scene_ + kSceneCount - 1) % kSceneCount);
    if (in.pressed(Key::kE)) constraint_on_ = !constraint_on_;
    if (stage_ && in.pressed(Key::kQ)) stage_->cleanup_on = !stage_->cleanup_on;
    if (stage_ && in.pressed(Key::kZ)) stage_->conditional = !stage_->conditional;
    time_ += dt;
    configure();
    // The controller turns by 1 rad every 3 s (from the start heading, +Z).
    heading_.heading = std::floor(time_ / 3.0f);
    if (character_) (void)character_->update(dt, anima::Task(heading_, strike_));
  }

  CameraGoal camera(World& w) override {
    CameraGoal g;
    const glm::vec2 p = character_ ? character_->position() : glm::vec2(0.0f);
    g.focus = glm::vec3(p.x, 0.55f * w.content().characters[size_t(asset_)].height, p.y);
    g.subject_height = w.content().characters[size_t(asset_)].height;
    g.frame = reframe_;
    reframe_ = false;
    return g;
  }

  void build_frame(World& w, FrameBuilder& fb) override {
    if (!character_ || !stage_) return;
    const CharacterAsset& a = w.content().characters[size_t(asset_)];
    fb.character(a, character_->model_matrices(), character_->world_matrix(),
                 a.has_vertex_colors ? glm::vec3(1.0f) : glm::vec3(0.8f, 0.8f, 0.85f));
    fb.skeleton_lines(a.model->skeleton(), character_->model_matrices(), character_->world_matrix());
    if (scene_ == kPole || scene_ == kCylinder) {
      const float r = scene_ == kPole ? 0.03f : cylinder_radius_;
      wire_cylinder(fb, prop_, r, 0.0f, 2.0f);
    }
    if (scene_ == kPoint) {
      const glm::vec3 t = target();
      for (int k = 0; k < 3; ++k) {
        glm::vec3 d(0.0f);
        d[k] = 0.12f;
        fb.line(t - d, t + d, kPropColour);
      }
      wire_cylinder(fb, t - glm::vec3(0.0f, 0.08f, 0.0f), 0.08f, 0.0f, 0.16f);
    }
    if (controller_ && (scene_ == kPole || scene_ == kCylinder)) {
      // The strike target (the cylinder's axis, or the point beside the pole) at fist height.
      const glm::vec3 t(strike_.target.x, 1.35f, strike_.target.z);
      for (float k : {-0.01f, 0.0f, 0.01f}) {  // a thick plus sign, upright (the x-y plane)
        fb.line(t - glm::vec3(0.1f, k, 0.0f), t + glm::vec3(0.1f, -k, 0.0f), kHeadingColour);
        fb.line(t - glm::vec3(k, 0.1f, 0.0f), t + glm::vec3(-k, 0.1f, 0.0f), kHeadingColour);
      }
    } else if (controller_) {
      // The heading the controller is asked to walk: an arrow on the ground from the character.
      const glm::vec2 p = character_->position();
      const glm::vec3 o(p.x, 0.02f, p.y);
      const glm::vec3 d(std::sin(heading_.heading), 0.0f, std::cos(heading_.heading));
      const glm::vec3 side(d.z, 0.0f, -d.x), tip = o + 1.2f * d;
      for (float k : {-0.02f, 0.0f, 0.02f}) fb.line(o + k * side, tip + k * side, kHeadingColour);
      fb.line(tip, tip - 0.25f * d + 0.15f * side, kHeadingColour);
      fb.line(tip, tip - 0.25f * d - 0.15f * side, kHeadingColour);
    }
    if (const ac::FootCleanup* cleanup = stage_->cleanup(); cleanup && stage_->cleanup_on) {
      for (int i = 0; i < cleanup->leg_count(); ++i) {
        for (int k = 0; k < 2; ++k) {
          const ac::ContactState& c = cleanup->contact(i, k);
          if (!c.locked) continue;
          const glm::vec3 p(c.lock.x, 0.005f, c.lock.z);
          fb.line(p - glm::vec3(0.05f, 0, 0), p + glm::vec3(0.05f, 0, 0), kLockColour);
          fb.line(p - glm::vec3(0, 0, 0.05f), p + glm::vec3(0, 0, 0.05f), kLockColour);
        }
      }
    }
  }

  void hud_status(World&) override {
    ImGui::Text("scene  %s", kSceneNames[scene_]);
    ImGui::Text("constraint  %s", constraint_on_ ? "on" : "off");
  }

  void hud_panels(World& w, HudContext& hud) override {
    ImGuiIO& io = ImGui::GetIO();
    ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - 10, 10), ImGuiCond_Always, ImVec2(1, 0));
    ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_Always);
    ImGui::SetNextWindowBgAlpha(0.0f);
    if (!ImGui::Begin("Constraints", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize)) {
      ImGui::End();
      return;
    }
    hud.panel_background(true);
    for (int i = 0; i < kSceneCount; ++i) {
      if (ImGui::RadioButton(kSceneNames[i], scene_ == i)) start(w, i);
    }
    if (stage_) {
      ImGui::Checkbox("foot-skate cleanup", &stage_->cleanup_on);
      ImGui::Checkbox("scene constraint", &constraint_on_);
      ImGui::Checkbox("conditional mean", &stage_->conditional);
      ImGui::SliderFloat("gain floor", &stage_->min_gain, 0.0f, 0.95f, "%.2f");  // 0: the paper's
      if (controller_) {
        ImGui::Text("driven by the latent controller");
        ImGui::Text("  %s", (scene_ == kPole || scene_ == kCylinder ? punch_source_ : policy_source_).c_str());
        ImGui::Text("conditional gain %.3f  sigma %.2e", stage_->gain(), stage_->variance());
      } else {
        ImGui::Text("driven by clip playback");
      }
      ImGui::Text("solver: %d rows, %s", stage_->solver().active_rows(),
                  stage_->solver().reached() ? "reached" : "best effort");
    }
    if (scene_ == kCylinder && character_) ImGui::Text("fist depth  %.1f cm", 100.0f * depth());
    ImGui::End();
  }

 private:
  void start(World& w, int scene) {
    scene_ = scene;
    const anima::CharacterModel& m = *w.content().characters[size_t(asset_)].model;
    const bool walking = scene != kPole && scene != kCylinder;
    const int clip = walking ? walk_ : punch_;
    controller_ = nullptr;
    std::unique_ptr<anima::MotionMethod> method;
    const anima::control::Policy* policy = walking ? policy_ : punch_policy_.policy.get();
    if (policy) {
      if (auto c = anima::control::make_latent_controller(m.skeleton(), *policy)) {
        controller_ = c->get();
        method = std::move(c).value();
      }
    }
    if (!method) method = anima::make_clip_playback(m, clip);
    character_ = std::make_unique<anima::Character>(m, std::move(method));
    if (stage_) {
      if (!stage_->set_controller(controller_)) controller_ = nullptr;
      character_->set_constraint(&*stage_);
      stage_->reset();
    }
    time_ = 0.0f;
    reframe_ = true;
    cylinder_radius_ = 0.15f;
    if (controller_ && !walking) {
      // The punch controller (facing +Z from the origin): the cylinder 0.55 m ahead, its axis the
      // strike target; the pole on the left, the target beside it.
      prop_ = scene == kCylinder ? glm::vec3(0.0f, 0.0f, 0.55f) : glm::vec3(0.3f, 0.0f, 0.4f);
      strike_ = {anima::Action::kPunch, scene == kCylinder ? prop_ : glm::vec3(-0.1f, 0.0f, 0.6f), true};
      configure();
      return;
    }
    // Props in front of the clip's character (it faces +Z): the pole at the left hand's side, the
    // cylinder where the punching fist goes at full reach, 8 cm nearer.
    const anima::Clip& c = m.clips()[size_t(clip)];
    float reach = 0.6f;
    glm::vec3 fist(0.0f, 1.3f, 0.6f), left(0.3f, 1.0f, 0.2f);
    for (int f = 0; f < c.frame_count() && rhand_ >= 0 && lhand_ >= 0; ++f) {
      anima::fk_transforms(m.skeleton(), c.frame(f), model_);
      const glm::vec3 p = model_[size_t(rhand_)].translation;
      if (f == 0) left = model_[size_t(lhand_)].translation;
      if (p.z > reach || f == 0) reach = p.z, fist = p;
    }
    if (scene == kCylinder) prop_ = glm::vec3(fist.x, 0.0f, fist.z + cylinder_radius_ - 0.08f);
    if (scene == kPole) prop_ = glm::vec3(left.x + 0.1f, 0.0f, left.z + 0.25f);
    configure();
  }

  // The strike policy of punch_policy.anpk beside the character's pack (the default content's
  // punch controller), when it poses this character; else the punches play the clip.
  void load_punch_policy(const CharacterAsset& a) {
    if (a.source == "builtin") return;
    const std::string path = (std::filesystem::path(a.source).parent_path() / "punch_policy.anpk").string();
    auto bytes = anima::read_file_bytes(path);
    if (!bytes) return;
    auto pack = anima::Pack::open(*bytes);
    if (!pack) return;
    auto p = anima::control::read_pack_policy(*pack);
    if (!p || p->policy->desc().task != anima::control::TaskKind::kStrike ||
        p->model->desc().skeleton != a.model->name() ||
        p->model->joint_count() != a.model->skeleton().joint_count()) {
      return;
    }
    punch_policy_ = std::move(p).value();
    punch_source_ = path + ": PLCY '" + punch_policy_.name + "'";
  }

  glm::vec3 target() const {
    const float a = 0.6f * time_;
    const glm::vec2 p = character_ ? character_->position() : glm::vec2(0.0f);
    return glm::vec3(p.x + 2.0f * std::sin(a), 1.6f + 0.3f * std::sin(1.7f * a), p.y + 2.0f * std::cos(a));
  }

  float depth() const {
    if (rhand_ < 0) return 0.0f;
    const glm::vec3 p = glm::vec3(character_->world_matrix() * character_->model_matrices()[size_t(rhand_)][3]);
    return std::max(0.0f, cylinder_radius_ + 0.04f - glm::length(glm::vec2(p.x - prop_.x, p.z - prop_.z)));
  }

  // The solver's constraints for the scene on show.
  void configure() {
    if (!stage_) return;
    stage_->set_count(0);
    if (!constraint_on_ || !character_) return;
    const auto cs = stage_->constraints();
    std::fill(cs.begin(), cs.end(), ac::Constraint{});
    int used = 0;
    switch (scene_) {
      case kCleanup:
        break;
      case kHips:
        if (hips_ < 0 || lhand_ < 0 || rhand_ < 0) break;
        for (int side = 0; side < 2; ++side) {
          ac::Constraint& c = cs[size_t(used++)];
          c.kind = ac::ConstraintKind::kPosition;
          c.joint = side == 0 ? lhand_ : rhand_;
          c.local = true;
          // Beside the hips (their height in the walk, about 1 m), 20 cm out, a little forward.
          c.target = glm::vec3(side == 0 ? 0.2f : -0.2f, 1.0f, 0.03f);
        }
        break;
      case kPoint:
        if (rforearm_ < 0) break;
        cs[0].kind = ac::ConstraintKind::kAim;
        cs[0].joint = rforearm_;
        cs[0].offset = {-1.0f, 0.0f, 0.0f};  // the right arm's bones run along -X
        cs[0].target = target();
        used = 1;
        break;
      case kPole:
        if (lhand_ < 0) break;
        cs[0].kind = ac::ConstraintKind::kPosition;
        cs[0].joint = lhand_;
        cs[0].target = glm::vec3(prop_.x - 0.03f, 1.05f, prop_.z);  // gripping the pole's side
        used = 1;
        break;
      case kCylinder:
        if (rforearm_ < 0 || rhand_ < 0) break;
        cs[0].kind = ac::ConstraintKind::kNonPenetration;
        cs[0].joint = rforearm_;
        cs[0].child = rhand_;
        cs[0].samples = 3;
        cs[0].radius = 0.04f;
        cs[0].shape.kind = ac::ShapeKind::kCylinder;
        cs[0].shape.a = prop_;
        cs[0].shape.b = prop_ + glm::vec3(0.0f, 2.0f, 0.0f);
        cs[0].shape.radius = cylinder_radius_;
        used = 1;
        break;
    }
    stage_->set_count(used);
  }

  static void wire_cylinder(FrameBuilder& fb, const glm::vec3& base, float r, float y0, float y1) {
    constexpr int kSides = 16;
    for (int i = 0; i < kSides; ++i) {
      const float a0 = 6.2831853f * i / kSides, a1 = 6.2831853f * (i + 1) / kSides;
      const glm::vec3 p0 = base + glm::vec3(r * std::cos(a0), 0.0f, r * std::sin(a0));
      const glm::vec3 p1 = base + glm::vec3(r * std::cos(a1), 0.0f, r * std::sin(a1));
      for (float y : {y0, 0.5f * (y0 + y1), y1}) {
        fb.line(p0 + glm::vec3(0, y, 0), p1 + glm::vec3(0, y, 0), kPropColour);
      }
      fb.line(p0 + glm::vec3(0, y0, 0), p0 + glm::vec3(0, y1, 0), kPropColour);
    }
  }

  int asset_ = 0;
  int scene_ = kCleanup;
  bool constraint_on_ = true;
  bool reframe_ = true;
  float time_ = 0.0f;
  int hips_ = -1, lhand_ = -1, rhand_ = -1, rforearm_ = -1, walk_ = 0, punch_ = 0;
  float cylinder_radius_ = 0.15f;
  glm::vec3 prop_{0.0f};
  anima::HeadingTask heading_;
  std::optional<ac::ConstraintStage> stage_;
  const anima::control::Policy* policy_ = nullptr;  // the content's walk policy, or none
  std::string policy_source_;
  anima::control::PackPolicy punch_policy_;  // the punch controller's policy, or none
  std::string punch_source_;
  anima::StrikeTask strike_;
  anima::control::LatentController* controller_ = nullptr;  // owned by character_
  std::unique_ptr<anima::Character> character_;
  std::vector<anima::Transform> model_;
};

}  // namespace

std::unique_ptr<GameMode> make_constraints_mode() { return std::make_unique<ConstraintsMode>(); }

}  // namespace game
