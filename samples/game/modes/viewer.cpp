// The pack viewer ("viewer"): one character at the origin playing one clip of the loaded packs,
// for technical artists. Picks the character and clip, plays/pauses, scrubs, changes speed
// (0.05x to 4x), toggles the skeleton overlay, the mesh and root motion ("in place"). Samples
// clips itself (anima::clip_sample, fk_matrices); the crowd stands still meanwhile.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "anima/core/pose.h"
#include "hud.h"
#include "mode.h"
#include "world.h"

namespace game {
namespace {

class ViewerMode final : public GameMode {
 public:
  const char* name() const override { return "viewer"; }
  const char* keys() const override {
    return "W/S clip  A/D character  Space play/pause  Left/Right step  Z/X speed";
  }

  void init(World& w) override {
    size_t max_joints = 1;
    for (const CharacterAsset& a : w.content().characters) {
      max_joints = std::max(max_joints, size_t(a.model->skeleton().joint_count()));
    }
    local_.resize(max_joints);
    model_.resize(max_joints);
    asset_ = w.hero().asset;
  }

  void enter(World& w, const GameMode* previous) override {
    framed_asset_ = -1;
    if (!previous) return;  // starting in the viewer: the hero's character, clip 0
    // Show what the hero was doing.
    const AgentStatus st = w.status(w.hero());
    asset_ = w.hero().asset;
    clip_ = st.clip >= 0 ? st.clip : 0;
    time_ = 0.0f;
  }

  void update(World& w, const InputState& in, float dt) override {
    const Content& content = w.content();
    const int n_assets = static_cast<int>(content.characters.size());
    asset_ = std::clamp(asset_, 0, n_assets - 1);
    const CharacterAsset& a = content.characters[size_t(asset_)];
    const int n_clips = static_cast<int>(a.model->clips().size());
    if (in.pressed(Key::kDown) || in.pressed(Key::kS)) clip_ = (clip_ + 1) % n_clips, time_ = 0;
    if (in.pressed(Key::kUp) || in.pressed(Key::kW))
      clip_ = (clip_ + n_clips - 1) % n_clips, time_ = 0;
    if (in.pressed(Key::kD) && n_assets > 1)
      asset_ = (asset_ + 1) % n_assets, clip_ = 0, time_ = 0;
    if (in.pressed(Key::kA) && n_assets > 1)
      asset_ = (asset_ + n_assets - 1) % n_assets, clip_ = 0, time_ = 0;
    clip_ = std::clamp(clip_, 0, int(content.characters[size_t(asset_)].model->clips().size()) - 1);
    const anima::Clip& c = content.characters[size_t(asset_)].model->clips()[size_t(clip_)];
    if (in.pressed(Key::kSpace) || in.pressed(Button::kA)) playing_ = !playing_;
    const float frame = 1.0f / c.sample_rate();
    if (in.pressed(Key::kRight)) playing_ = false, time_ += frame;
    if (in.pressed(Key::kLeft)) playing_ = false, time_ -= frame;
    if (in.pressed(Key::kX)) speed_ = std::min(speed_ * 1.25f, 4.0f);
    if (in.pressed(Key::kZ)) speed_ = std::max(speed_ / 1.25f, 0.05f);
    if (playing_) time_ += dt * speed_;
    const float d = c.duration();
    if (d <= 0.0f) {
      time_ = 0.0f;
    } else if (time_ > d || time_ < 0.0f) {
      time_ = std::fmod(std::fmod(time_, d) + d, d);  // both looping and one-shot wrap
    }
  }

  CameraGoal camera(World& w) override {
    // Follow the root joint as last drawn (clips without a root track move it), framing each
    // character once by its height: imported skeletons come in any size.
    CameraGoal g;
    g.focus = focus_;
    g.subject_height = w.content().characters[size_t(asset_)].height;
    g.frame = framed_asset_ != asset_;
    framed_asset_ = asset_;
    return g;
  }

  void build_frame(World& w, FrameBuilder& fb) override {
    const CharacterAsset& a = w.content().characters[size_t(asset_)];
    const anima::Skeleton& sk = a.model->skeleton();
    const size_t n = size_t(sk.joint_count());
    const anima::Clip& c = a.model->clips()[size_t(clip_)];
    std::span<anima::Transform> local(local_.data(), n);
    std::span<glm::mat4> model(model_.data(), n);
    anima::clip_sample(c, time_, local);
    anima::fk_matrices(sk, local, model);
    const anima::RootSample r = in_place_ ? anima::RootSample{} : anima::clip_sample_root(c, time_);
    glm::mat4 world = glm::mat4_cast(anima::quat_from_yaw(r.yaw));
    world[3] = glm::vec4(r.position.x, 0.0f, r.position.y, 1.0f);
    fb.character(a, model, world,
                 a.has_vertex_colors ? glm::vec3(1.0f) : glm::vec3(0.8f, 0.8f, 0.85f),
                 show_mesh_);
    if (show_skeleton_) fb.skeleton_lines(sk, model, world);
    const glm::vec3 root = glm::vec3(world * model[0][3]);
    focus_ = glm::vec3(root.x, 0.55f * a.height, root.z);
  }

  void hud_panels(World& w, HudContext& hud) override {
    const Content& content = w.content();
    ImGuiIO& io = ImGui::GetIO();
    ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - 10, 10), ImGuiCond_Always, ImVec2(1, 0));
    ImGui::SetNextWindowSize(ImVec2(340, 0), ImGuiCond_Always);
    ImGui::SetNextWindowBgAlpha(0.0f);
    if (!ImGui::Begin("Pack viewer", nullptr,
                      ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize)) {
      ImGui::End();  // collapsed: only the title bar
      return;
    }
    hud.panel_background(true);
    const CharacterAsset& cur = content.characters[size_t(asset_)];
    if (ImGui::BeginCombo("character", cur.model->name().c_str())) {
      for (size_t i = 0; i < content.characters.size(); ++i) {
        const CharacterAsset& a = content.characters[i];
        char label[320];
        std::snprintf(label, sizeof label, "%s##%zu", a.model->name().c_str(), i);
        if (ImGui::Selectable(label, int(i) == asset_)) asset_ = int(i), clip_ = 0, time_ = 0.0f;
      }
      ImGui::EndCombo();
    }
    const CharacterAsset& a = content.characters[size_t(asset_)];
    ImGui::TextDisabled("%s", a.source.c_str());
    ImGui::TextDisabled("%d joints, %zu clips", a.model->skeleton().joint_count(),
                        a.model->clips().size());
    ImGui::TextDisabled("%s mesh: %u/%u/%u/%u triangles", a.generated_mesh ? "generated" : "pack",
                        a.triangles[0], a.triangles[1], a.triangles[2], a.triangles[3]);
    const auto clips = a.model->clips();
    if (ImGui::BeginListBox("##clips", ImVec2(-1, 180))) {
      for (size_t i = 0; i < clips.size(); ++i) {
        char label[320];
        std::snprintf(label, sizeof label, "%s##%zu", clips[i].name().c_str(), i);
        if (ImGui::Selectable(label, int(i) == clip_)) clip_ = int(i), time_ = 0.0f;
      }
      ImGui::EndListBox();
    }
    const anima::Clip& c = clips[size_t(std::clamp(clip_, 0, int(clips.size()) - 1))];
    if (ImGui::Button(playing_ ? "pause" : "play")) playing_ = !playing_;
    ImGui::SameLine();
    ImGui::SliderFloat("speed", &speed_, 0.05f, 4.0f, "%.2fx", ImGuiSliderFlags_Logarithmic);
    ImGui::SliderFloat("time", &time_, 0.0f, std::max(c.duration(), 1e-3f), "%.3f s");
    const anima::ClipStats& s = a.model->stats(clip_);
    ImGui::Text("frame %d / %d  at %.0f Hz  %s", int(time_ * c.sample_rate() + 0.5f),
                c.frame_count(), c.sample_rate(), c.looping() ? "loop" : "once");
    ImGui::Text("root: %.2f m/s, turn %+.0f deg/s", s.speed, glm::degrees(s.turn_rate));
    ImGui::Checkbox("skeleton", &show_skeleton_);
    ImGui::SameLine();
    ImGui::Checkbox("mesh", &show_mesh_);
    ImGui::SameLine();
    ImGui::Checkbox("in place", &in_place_);
    ImGui::End();
  }

  LatentSubject latent_subject(const World& w) const override {
    const CharacterAsset& a = w.content().characters[size_t(asset_)];
    LatentSubject s;
    s.asset = asset_;
    s.clip = a.model->clips()[size_t(clip_)].name();
    s.time = time_;
    // The viewer's panel fills the right side: below the (short) status window instead.
    s.place = LatentSubject::kBelowStatus;
    return s;
  }

 private:
  int asset_ = 0;
  int clip_ = 0;
  float time_ = 0.0f;
  bool playing_ = true;
  float speed_ = 1.0f;
  bool show_skeleton_ = true;
  bool show_mesh_ = true;
  bool in_place_ = false;
  glm::vec3 focus_{0.0f, 1.0f, 0.0f};  // the root as last drawn, at 0.55 of the height
  int framed_asset_ = -1;
  // Scratch, sized to the largest skeleton once.
  std::vector<anima::Transform> local_;
  std::vector<glm::mat4> model_;
};

}  // namespace

std::unique_ptr<GameMode> make_viewer_mode() { return std::make_unique<ViewerMode>(); }

}  // namespace game
