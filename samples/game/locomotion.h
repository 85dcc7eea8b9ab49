// Locomotion: the free-roam characters' motion method, one object per agent, that runs one of
// three locomotion methods the player can switch between at any time (docs/game.md, "Locomotion
// methods"):
//   - the latent controllers (anima::control::LatentController, Levine et al. 2012 §5): the walk
//     policy steers walking; running uses the run policy when the packs have one, else the run
//     clips; standing uses the idle clip (the walk model has one speed and no idle);
//   - motion matching (anima::matching::MotionMatching): idle, walk and run from one database;
//   - clip selection (anima::make_clip_selection): the clips chosen by role.
// Strikes and jumps always play through clip selection (it reads the StrikeTask, target
// included); the strike controllers are not in the default content yet.
//
// Which of the methods runs changes between frames (the player's choice, or the task: standing,
// running, striking). At a change the new method starts where the character is: a latent
// controller starts on the training frame of the clip and time on show when the model was
// trained on it (a lookup, not an inversion), else at its policy's first sample; the jump to the
// new method's pose is inertialized (anima::Inertializer) unless switched off.
//
// Allocation-free after construction; deterministic; every method is made once per agent.
#pragma once

#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "anima/character/inertialize.h"
#include "anima/character/method.h"
#include "anima/control/controller.h"
#include "anima/matching/motion_matching.h"

namespace game {

// In the order the HUD cycles through them.
enum class Locomotion : uint8_t { kLatent, kMatching, kClips, kCount };
const char* locomotion_name(Locomotion l);  // "latent controller", "motion matching", ...
// "latent", "matching", "clips" (command line); false for another name.
bool parse_locomotion(std::string_view name, Locomotion& out);
const char* locomotion_flag_name(Locomotion l);

// The measured speed of the clip bound to `role` (m/s), `fallback` without one.
float role_speed(const anima::CharacterModel& m, anima::ClipRole role, float fallback);

// The shared, immutable pieces the methods read (owned by the content; null when missing).
struct LocomotionAssets {
  const anima::control::Policy* walk = nullptr;
  const anima::control::Policy* run = nullptr;
  const anima::matching::MatchDatabase* matching = nullptr;
  bool available(Locomotion l) const;
};

class SwitchedLocomotion final : public anima::MotionMethod {
 public:
  // Fails when a method cannot be made for `model` (a policy or database for another skeleton).
  static anima::Result<std::unique_ptr<SwitchedLocomotion>> create(
      const anima::CharacterModel& model, const LocomotionAssets& assets, Locomotion selected);

  const char* name() const override { return locomotion_name(selected_); }
  void reset() override;
  bool advance(float dt, const anima::Task& task, const anima::RootState& root,
               std::span<anima::Transform> local_pose, anima::RootDelta& delta) override;
  // The running method's status (clip selection's clip for idle, strikes and clips; the motion
  // matching's clip).
  anima::MethodStatus status() const override { return active_->status(); }

  Locomotion selected() const { return selected_; }
  // Takes effect at the next advance; an unavailable method is refused (returns false).
  bool select(Locomotion l);
  // Inertialize the pose jump at a change of method (and motion matching's own transitions).
  void set_inertialize(bool on);
  bool inertialize() const { return inertialize_; }

  // The method running now, and what it is: a latent controller (walk or run), motion matching
  // or clip selection.
  const anima::MotionMethod& active() const { return *active_; }
  const anima::control::LatentController* active_controller() const;
  const anima::matching::MotionMatching* matching() const { return matching_.get(); }
  int switches() const { return switches_; }
  // Largest offset the inertializer is still blending out (m), 0 when settled.
  float blending() const { return inert_.max_translation_offset(); }

 private:
  SwitchedLocomotion(const anima::CharacterModel& model) : model_(&model) {}
  anima::MotionMethod* choose(const anima::Task& task) const;
  void start(anima::MotionMethod* next);

  const anima::CharacterModel* model_;
  LocomotionAssets assets_;
  Locomotion selected_ = Locomotion::kClips;
  bool inertialize_ = true;
  std::unique_ptr<anima::MotionMethod> clips_;
  std::unique_ptr<anima::control::LatentController> walk_, run_;
  std::unique_ptr<anima::matching::MotionMatching> matching_;
  anima::MotionMethod* active_ = nullptr;
  anima::Inertializer inert_;
  std::vector<anima::Transform> previous_;  // the new method's pose at dt = 0 at a change
  float run_speed_ = 2.5f;  // m/s: at or above, the run controller (or the run clips)
  int switches_ = 0;
};

}  // namespace game
