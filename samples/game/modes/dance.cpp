// Dance partner ("dance", docs/segments.md): a recorded leader plays and a synthetic follower
// dances with it, both skinned. The follower is interpreted (example-based control, the offline
// DP at 7.5 Hz refined at 30 Hz) from the leader's hands and feet by the segment database of a
// loaded pack: `anima-bake segments --dance ... --demo LEADER.bvh -o salsa.anpk`, then
// `anima-game --pack humanoid.anpk --pack salsa.anpk --mode dance`. The leader is the pack's
// `<database>_demo` clip; both dancers use the database character's skeleton and mesh (the CMU
// salsa pairs share one skeleton). Space pauses, E restarts.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "anima/bake/segments/build.h"
#include "anima/core/pack.h"
#include "anima/core/pose.h"
#include "anima/core/sections.h"
#include "anima/segments/interpret.h"
#include "input.h"
#include "mode.h"
#include "world.h"

namespace game {
namespace {

namespace sg = anima::segments;
namespace bs = anima::bake::segments;

class DanceMode final : public GameMode {
 public:
  const char* name() const override { return "dance"; }
  const char* keys() const override { return "Space pause  E restart"; }

  void init(World& w) override {
    status_ = "no dance database among the loaded packs (docs/segments.md: anima-bake segments --dance ... --demo)";
    const Content& content = w.content();
    for (size_t i = 0; i < content.characters.size() && asset_ < 0; ++i) {
      const CharacterAsset& a = content.characters[i];
      if (a.source.size() < 5 || a.source.substr(a.source.size() - 5) != ".anpk") continue;
      auto bytes = anima::read_file_bytes(a.source);
      if (!bytes) continue;
      auto pack = anima::Pack::open(*bytes);
      if (!pack) continue;
      auto db = sg::read_segment_database(*pack);
      if (!db || db->kind != sg::ControlKind::kLeaderEffectors) continue;
      auto set = anima::read_clip_set(*pack, db->clip_set);
      auto demo = anima::read_clip_set(*pack, db->clip_set + "_demo");
      const anima::Skeleton& sk = a.model->skeleton();
      if (!set || !demo || demo->clips.empty() || set->clips.at(0).joint_count() != sk.joint_count() ||
          demo->clips[0].joint_count() != sk.joint_count()) {
        status_ = a.source + ": the dance database has no usable demo leader clip";
        continue;
      }
      const auto control = bs::leader_control(sk, demo->clips[0]);
      auto coarse = sg::Interpreter::create(*db, 7.5f, 0.15f);
      auto full = sg::Interpreter::create(*db, db->sample_rate, 0.15f);
      if (!coarse || !full || control.empty()) continue;
      auto r = sg::interpret_multirate(*coarse, *full, control, demo->clips[0].frame_count());
      if (!r) {
        status_ = r.error().message;
        continue;
      }
      auto out = sg::assemble(*db, set->clips, *r, "follower");
      if (!out) {
        status_ = out.error().message;
        continue;
      }
      asset_ = int(i);
      leader_ = std::move(demo->clips[0]);
      follower_ = std::move(out->clip);
      handhold_ = std::move(out->annotations);
      segments_ = int(r->segments.size());
      database_ = int(db->segments.size());
    }
    if (asset_ < 0) return;
    const size_t J = size_t(content.characters[size_t(asset_)].model->skeleton().joint_count());
    pose_.resize(J);
    model_.resize(J);
  }

  void enter(World&, const GameMode*) override {
    time_ = 0.0f;
    framed_ = false;
  }

  void update(World&, const InputState& in, float dt) override {
    if (asset_ < 0) return;
    if (in.pressed(Key::kSpace)) playing_ = !playing_;
    if (in.pressed(Key::kE)) time_ = 0.0f;
    if (playing_) time_ += dt;
    const float d = std::min(leader_->duration(), follower_->duration());
    if (d > 0.0f && time_ > d) time_ = std::fmod(time_, d);
  }

  CameraGoal camera(World& w) override {
    CameraGoal g;
    g.focus = focus_;
    if (asset_ >= 0) g.subject_height = 1.5f * w.content().characters[size_t(asset_)].height;
    g.frame = !framed_;
    framed_ = true;
    return g;
  }

  void build_frame(World& w, FrameBuilder& fb) override {
    if (asset_ < 0) return;
    const CharacterAsset& a = w.content().characters[size_t(asset_)];
    const glm::vec3 l = draw(fb, a, *leader_, glm::vec3(1.0f, 0.5f, 0.15f));
    const glm::vec3 f = draw(fb, a, *follower_, glm::vec3(0.2f, 0.55f, 1.0f));
    focus_ = glm::vec3(0.5f * (l.x + f.x), 0.5f * a.height, 0.5f * (l.z + f.z));
  }

  void hud_status(World&) override {
    if (asset_ < 0) {
      ImGui::TextWrapped("%s", status_.c_str());
      return;
    }
    const int frame = std::clamp(int(time_ * follower_->sample_rate()), 0, int(handhold_.size()) - 1);
    ImGui::Text("leader '%s' %.1f / %.1f s, follower: %d segments of %d", leader_->name().c_str(),
                double(time_), double(leader_->duration()), segments_, database_);
    ImGui::Text("follower annotation: %s%s%s", handhold_[size_t(frame)] & sg::kHandhold ? "handhold " : "",
                handhold_[size_t(frame)] & sg::kLeftFootContact ? "left-foot " : "",
                handhold_[size_t(frame)] & sg::kRightFootContact ? "right-foot" : "");
  }

 private:
  // One dancer: the clip's world-space pose, drawn at its ground position (the renderer picks
  // the level of detail from the world transform). Returns the root position.
  glm::vec3 draw(FrameBuilder& fb, const CharacterAsset& a, const anima::Clip& clip, const glm::vec3& tint) {
    anima::clip_sample(clip, time_, pose_);
    const glm::vec3 root = pose_[0].translation;
    pose_[0].translation -= glm::vec3(root.x, 0.0f, root.z);
    anima::fk_matrices(a.model->skeleton(), pose_, model_);
    glm::mat4 place(1.0f);
    place[3] = glm::vec4(root.x, 0.0f, root.z, 1.0f);
    fb.character(a, model_, place, tint);
    return root;
  }

  int asset_ = -1, segments_ = 0, database_ = 0;
  std::string status_;
  std::optional<anima::Clip> leader_, follower_;
  std::vector<uint8_t> handhold_;
  std::vector<anima::Transform> pose_;
  std::vector<glm::mat4> model_;
  float time_ = 0.0f;
  bool playing_ = true, framed_ = false;
  glm::vec3 focus_{0.0f, 1.0f, 0.0f};
};

}  // namespace

std::unique_ptr<GameMode> make_dance_mode() { return std::make_unique<DanceMode>(); }

}  // namespace game
