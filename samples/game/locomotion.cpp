#include "locomotion.h"

#include <algorithm>
#include <string_view>

namespace game {
namespace {

constexpr float kIdleSpeed = 0.2f;  // m/s: below this the latent walk gives way to idle

bool striking(const anima::MotionMethod& m) {
  const std::string_view s = m.status().state;
  return s == "punch" || s == "kick" || s == "jump";
}

}  // namespace

float role_speed(const anima::CharacterModel& m, anima::ClipRole role, float fallback) {
  const int c = m.clip_for(role);
  return c >= 0 && m.stats(c).speed > 0.1f ? m.stats(c).speed : fallback;
}

const char* locomotion_name(Locomotion l) {
  switch (l) {
    case Locomotion::kLatent: return "latent controller";
    case Locomotion::kMatching: return "motion matching";
    default: return "clip selection";
  }
}

const char* locomotion_flag_name(Locomotion l) {
  switch (l) {
    case Locomotion::kLatent: return "latent";
    case Locomotion::kMatching: return "matching";
    default: return "clips";
  }
}

bool parse_locomotion(std::string_view name, Locomotion& out) {
  for (int i = 0; i < int(Locomotion::kCount); ++i) {
    if (name == locomotion_flag_name(Locomotion(i))) {
      out = Locomotion(i);
      return true;
    }
  }
  return false;
}

bool LocomotionAssets::available(Locomotion l) const {
  switch (l) {
    case Locomotion::kLatent: return walk != nullptr;
    case Locomotion::kMatching: return matching != nullptr;
    default: return true;
  }
}

anima::Result<std::unique_ptr<SwitchedLocomotion>> SwitchedLocomotion::create(
    const anima::CharacterModel& model, const LocomotionAssets& assets, Locomotion selected) {
  std::unique_ptr<SwitchedLocomotion> s(new SwitchedLocomotion(model));
  s->assets_ = assets;
  s->clips_ = anima::make_clip_selection(model);
  if (assets.walk) {
    auto c = anima::control::make_latent_controller(model.skeleton(), *assets.walk);
    if (!c) return c.error();
    s->walk_ = std::move(c).value();
  }
  if (assets.run) {
    auto c = anima::control::make_latent_controller(model.skeleton(), *assets.run);
    if (!c) return c.error();
    s->run_ = std::move(c).value();
  }
  if (assets.matching) {
    auto m = anima::matching::make_motion_matching(model, *assets.matching);
    if (!m) return m.error();
    s->matching_ = std::move(m).value();
  }
  const size_t joints = size_t(model.skeleton().joint_count());
  s->inert_.resize(int(joints));
  s->previous_.resize(joints);
  s->run_speed_ = 0.5f * (role_speed(model, anima::ClipRole::kWalk, 1.4f) +
                          role_speed(model, anima::ClipRole::kRun, 3.5f));
  s->active_ = s->clips_.get();
  if (!s->select(selected)) s->select(Locomotion::kClips);
  return s;
}

void SwitchedLocomotion::reset() {
  for (anima::MotionMethod* m : {clips_.get(), static_cast<anima::MotionMethod*>(walk_.get()),
                                 static_cast<anima::MotionMethod*>(run_.get()),
                                 static_cast<anima::MotionMethod*>(matching_.get())}) {
    if (m) m->reset();
  }
  active_ = clips_.get();
  inert_.reset();
}

bool SwitchedLocomotion::select(Locomotion l) {
  if (!assets_.available(l)) return false;
  selected_ = l;
  return true;
}

void SwitchedLocomotion::set_inertialize(bool on) {
  inertialize_ = on;
  if (matching_) matching_->params().inertialize = on;
  if (!on) inert_.reset();
}

const anima::control::LatentController* SwitchedLocomotion::active_controller() const {
  if (active_ == walk_.get()) return walk_.get();
  if (active_ == run_.get()) return run_.get();
  return nullptr;
}

anima::MotionMethod* SwitchedLocomotion::choose(const anima::Task& task) const {
  if (selected_ == Locomotion::kClips) return clips_.get();
  // Strikes and jumps: clip selection, until the action's clip has played.
  const anima::StrikeTask* strike = task.get<anima::StrikeTask>();
  if ((active_ == clips_.get() && striking(*clips_)) ||
      (strike && strike->action != anima::Action::kNone)) {
    return clips_.get();
  }
  if (selected_ == Locomotion::kMatching) return matching_.get();
  const anima::HeadingTask* h = task.get<anima::HeadingTask>();
  const float speed = h ? h->speed : 0.0f;
  if (!(speed >= kIdleSpeed)) return clips_.get();
  if (speed >= run_speed_) return run_ ? run_.get() : clips_.get();
  return walk_.get();
}

void SwitchedLocomotion::start(anima::MotionMethod* next) {
  anima::control::LatentController* controller =
      next == walk_.get() ? walk_.get() : next == run_.get() ? run_.get() : nullptr;
  const anima::MethodStatus from = active_->status();
  next->reset();
  if (controller && from.clip >= 0) {
    // Start on the training frame of the clip on show when the model was trained on it.
    const anima::latent::LatentModel& lm = controller->policy().model();
    const std::string_view clip = model_->clips()[size_t(from.clip)].name();
    for (const anima::latent::LatentClipRange& r : lm.desc().clips) {
      if (r.mirrored || r.name != clip || r.count < 2) continue;
      const int f = std::clamp(int(from.clip_time * lm.desc().sample_rate + 0.5f), 1, r.count - 1);
      const int q = lm.latent_dim();
      float x[anima::latent::kMaxLatentDim], xp[anima::latent::kMaxLatentDim];
      const auto a = lm.latent_point(r.start + f), b = lm.latent_point(r.start + f - 1);
      for (int c = 0; c < q; ++c) x[c] = float(a[size_t(c)]), xp[c] = float(b[size_t(c)]);
      controller->set_state(std::span<const float>(x, size_t(q)),
                            std::span<const float>(xp, size_t(q)));
      break;
    }
  }
  active_ = next;
  ++switches_;
}

bool SwitchedLocomotion::advance(float dt, const anima::Task& task, const anima::RootState& root,
                                 std::span<anima::Transform> local_pose, anima::RootDelta& delta) {
  anima::MotionMethod* next = choose(task);
  const bool changed = next != active_;
  if (changed) {
    start(next);
    if (inertialize_) {
      anima::RootDelta unused;
      if (!active_->advance(0.0f, task, root, previous_, unused)) return false;
    }
  }
  if (!active_->advance(dt, task, root, local_pose, delta)) return false;
  if (changed && inertialize_) inert_.transition(local_pose, previous_, dt);
  inert_.apply(dt, local_pose);
  return true;
}

}  // namespace game
