// Locomotion: the free-roam characters' motion method, one object per agent, that runs one of
// three locomotion methods the player can switch between at any time (docs/game.md, "Locomotion
// methods"):
//   - the latent controllers (Levine et al. 2012 §5), all in one anima::control::ControllerSwitcher
//     (walk, run, punch, kick, whichever policies are loaded): the walk policy steers walking, the
//     run policy running (else the run clips); a punch or kick with a target (the nearest prop)
//     inside the strike policy's task grid (within reach: 1 m, ±90° on the default content)
//     plays the punch or kick strike controller aimed at the target (StrikeTask, re-expressed in
//     the root frame at every step) until the caller reports the hit (finish_strike) or 2.5 s
//     have passed, then locomotion resumes;
//     a switch between two of them is the switcher's latent inversion plus blending (§6.3);
//     standing uses the idle clip (the walk model has one speed and no idle); a strike without a
//     target in reach or without its strike policy, and jumps, use the clips;
//   - motion matching (anima::matching::MotionMatching): idle, walk and run from one database;
//     strikes and jumps from the clips;
//   - clip selection (anima::make_clip_selection): the clips chosen by role.
//
// Which of the methods runs changes between frames (the player's choice, or the task: standing,
// running, striking). A change between two latent controllers goes through the switcher; any
// other change of method starts the new method where the character is: a strike controller
// starts on the switcher's strike entry frame for its target (switcher.h), another latent
// controller on the training frame of the clip and time on show when the model was trained on it
// (a lookup, not an inversion), else at its policy's first sample; the jump to the new method's pose
// is inertialized (anima::Inertializer) unless switched off.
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
#include "anima/control/switcher.h"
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
  const anima::control::Policy* punch = nullptr;  // strike policies (TaskKind::kStrike)
  const anima::control::Policy* kick = nullptr;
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
  // matching's clip); a strike controller reports state "punch" or "kick".
  anima::MethodStatus status() const override;

  Locomotion selected() const { return selected_; }
  // Takes effect at the next advance; an unavailable method is refused (returns false).
  bool select(Locomotion l);
  // Inertialize the pose jump at a change of method (and motion matching's own transitions).
  void set_inertialize(bool on);
  bool inertialize() const { return inertialize_; }

  // The method running now, and what it is: the latent controller running now (walk, run, punch
  // or kick; inside the switcher), motion matching or clip selection.
  const anima::MotionMethod& active() const;
  const anima::control::LatentController* active_controller() const;
  const anima::control::ControllerSwitcher* switcher() const { return latent_.get(); }
  // A strike controller's strike in flight: its action (kNone: none) and the seconds it has played.
  anima::Action strike_action() const { return strike_left_ > 0.0f ? strike_.action : anima::Action::kNone; }
  float strike_time() const { return strike_time_; }
  // The strike has landed: the strike controller plays at most `follow_through` s more, then
  // locomotion resumes. Without this call it plays 2.5 s (a miss gives up).
  void finish_strike(float follow_through);
  const anima::matching::MotionMatching* matching() const { return matching_.get(); }
  int switches() const { return switches_; }
  // Largest offset the inertializer is still blending out (m), 0 when settled.
  float blending() const { return inert_.max_translation_offset(); }

 private:
  SwitchedLocomotion(const anima::CharacterModel& model) : model_(&model) {}
  // The method for this frame's task, and for the switcher the controller index it should run.
  anima::MotionMethod* choose(const anima::Task& task, const anima::RootState& root, int& controller);
  // The strike's target lies inside strike controller `index`'s task grid (distance up to the
  // grid's far edge, angle within its range): the strikes barely move the root, so a target
  // beyond reach is left to the clips, which turn towards it.
  bool in_reach(int index, const anima::StrikeTask& strike, const anima::RootState& root) const;
  // A strike controller starts on the switcher's strike entry frame for the task's target.
  void start(anima::MotionMethod* next, int controller, const anima::Task& task,
             const anima::RootState& root);
  int strike_controller(anima::Action a) const {
    return a == anima::Action::kPunch ? punch_ : a == anima::Action::kKick ? kick_ : -1;
  }

  const anima::CharacterModel* model_;
  LocomotionAssets assets_;
  Locomotion selected_ = Locomotion::kClips;
  bool inertialize_ = true;
  std::unique_ptr<anima::MotionMethod> clips_;
  std::unique_ptr<anima::control::ControllerSwitcher> latent_;
  int walk_ = -1, run_ = -1, punch_ = -1, kick_ = -1;  // latent_ controller indices
  std::unique_ptr<anima::matching::MotionMatching> matching_;
  anima::MotionMethod* active_ = nullptr;
  anima::Inertializer inert_;
  std::vector<anima::Transform> previous_;  // the new method's pose at dt = 0 at a change
  float run_speed_ = 2.5f;  // m/s: at or above, the run controller (or the run clips)
  anima::StrikeTask strike_;       // the strike in flight (latched from the press)
  float strike_left_ = 0.0f, strike_time_ = 0.0f;
  int switches_ = 0;
};

}  // namespace game
