#include "locomotion.h"

#include <algorithm>
#include <string_view>

namespace game {
namespace {

constexpr float kIdleSpeed = 0.2f;  // m/s: below this the latent walk gives way to idle
constexpr float kStrikeLimit = 2.5f;  // s: a strike controller that has not landed gives up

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
  // One switcher over every loaded policy: walk first (its reset state), then run, punch, kick.
  std::vector<const anima::control::Policy*> policies;
  auto add = [&](const anima::control::Policy* p, int& index) {
    if (p) index = int(policies.size()), policies.push_back(p);
  };
  add(assets.walk, s->walk_);
  add(assets.run, s->run_);
  add(assets.punch, s->punch_);
  add(assets.kick, s->kick_);
  if (s->walk_ >= 0) {
    auto c = anima::control::make_controller_switcher(model.skeleton(), policies);
    if (!c) return c.error();
    s->latent_ = std::move(c).value();
  } else {
    s->run_ = s->punch_ = s->kick_ = -1;  // the latent method needs the walk policy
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
  for (anima::MotionMethod* m : {clips_.get(), static_cast<anima::MotionMethod*>(latent_.get()),
                                 static_cast<anima::MotionMethod*>(matching_.get())}) {
    if (m) m->reset();
  }
  active_ = clips_.get();
  inert_.reset();
  strike_ = {};
  strike_left_ = strike_time_ = 0.0f;
}

void SwitchedLocomotion::finish_strike(float follow_through) {
  strike_left_ = std::min(strike_left_, std::max(follow_through, 0.0f));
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
  return latent_ && active_ == latent_.get() ? &latent_->controller(latent_->active()) : nullptr;
}

const anima::MotionMethod& SwitchedLocomotion::active() const {
  if (const anima::control::LatentController* c = active_controller()) return *c;
  return *active_;
}

anima::MethodStatus SwitchedLocomotion::status() const {
  if (!latent_ || active_ != latent_.get()) return active_->status();
  anima::MethodStatus s;  // no clip: the switcher's clip field is a controller index
  s.state = strike_left_ > 0.0f ? anima::action_name(strike_.action) : "latent";
  s.clip_time = strike_left_ > 0.0f ? strike_time_ : 0.0f;
  return s;
}

bool SwitchedLocomotion::in_reach(int index, const anima::StrikeTask& strike,
                                   const anima::RootState& root) const {
  const anima::control::PolicyDesc& d = latent_->controller(index).policy().desc();
  float theta[2];
  anima::control::strike_theta({strike.target.x, strike.target.z}, root.position, root.yaw, theta);
  return theta[0] <= d.grid_max[0] && theta[1] >= d.grid_min[1] && theta[1] <= d.grid_max[1];
}

anima::MotionMethod* SwitchedLocomotion::choose(const anima::Task& task, const anima::RootState& root,
                                                int& controller) {
  controller = -1;
  if (selected_ == Locomotion::kClips) {
    strike_left_ = 0.0f;
    return clips_.get();
  }
  // A strike controller plays until its time is up.
  if (strike_left_ > 0.0f) {
    controller = strike_controller(strike_.action);
    return latent_.get();
  }
  const anima::StrikeTask* strike = task.get<anima::StrikeTask>();
  const bool clip_busy = active_ == clips_.get() && striking(*clips_);
  if (!clip_busy && strike && strike->has_target && selected_ == Locomotion::kLatent &&
      strike_controller(strike->action) >= 0 &&
      in_reach(strike_controller(strike->action), *strike, root)) {
    strike_ = *strike;
    strike_left_ = kStrikeLimit;
    strike_time_ = 0.0f;
    controller = strike_controller(strike->action);
    return latent_.get();
  }
  // Other strikes and jumps: clip selection, until the action's clip has played.
  if (clip_busy || (strike && strike->action != anima::Action::kNone)) return clips_.get();
  if (selected_ == Locomotion::kMatching) return matching_.get();
  const anima::HeadingTask* h = task.get<anima::HeadingTask>();
  const float speed = h ? h->speed : 0.0f;
  if (!(speed >= kIdleSpeed)) return clips_.get();
  if (speed >= run_speed_ && run_ < 0) return clips_.get();
  controller = speed >= run_speed_ ? run_ : walk_;
  return latent_.get();
}

void SwitchedLocomotion::start(anima::MotionMethod* next, int index, const anima::Task& task,
                               const anima::RootState& root) {
  const anima::MethodStatus from = active_->status();
  next->reset();
  if (next == latent_.get() && (index == punch_ || index == kick_)) {
    latent_->activate(index, task, root);  // the strike entry frame for the target
  } else if (next == latent_.get()) {
    latent_->activate(index);
    anima::control::LatentController& controller = latent_->controller(index);
    // Start on the training frame of the clip on show when the model was trained on it.
    const anima::latent::LatentModel& lm = controller.policy().model();
    const std::string_view clip =
        from.clip >= 0 ? model_->clips()[size_t(from.clip)].name() : std::string_view();
    for (const anima::latent::LatentClipRange& r : lm.desc().clips) {
      if (clip.empty() || r.mirrored || r.name != clip || r.count < 2) continue;
      const int f = std::clamp(int(from.clip_time * lm.desc().sample_rate + 0.5f), 1, r.count - 1);
      const int q = lm.latent_dim();
      float x[anima::latent::kMaxLatentDim], xp[anima::latent::kMaxLatentDim];
      const auto a = lm.latent_point(r.start + f), b = lm.latent_point(r.start + f - 1);
      for (int c = 0; c < q; ++c) x[c] = float(a[size_t(c)]), xp[c] = float(b[size_t(c)]);
      controller.set_state(std::span<const float>(x, size_t(q)),
                           std::span<const float>(xp, size_t(q)));
      break;
    }
  }
  active_ = next;
  ++switches_;
}

bool SwitchedLocomotion::advance(float dt, const anima::Task& task, const anima::RootState& root,
                                 std::span<anima::Transform> local_pose, anima::RootDelta& delta) {
  int controller = -1;
  anima::MotionMethod* next = choose(task, root, controller);
  // While a strike controller plays it reads the strike latched at the press (its target).
  anima::Task t = task;
  if (strike_left_ > 0.0f) t.set(strike_);
  const bool changed = next != active_;
  if (changed) {
    start(next, controller, t, root);
    if (inertialize_) {
      anima::RootDelta unused;
      if (!active_->advance(0.0f, t, root, previous_, unused)) return false;
    }
  } else if (next == latent_.get() && controller != latent_->active()) {
    // Walk <-> run, locomotion <-> strike: latent inversion plus blending (switcher.h).
    latent_->request(controller);
    ++switches_;
  }
  if (!active_->advance(dt, t, root, local_pose, delta)) return false;
  if (changed && inertialize_) inert_.transition(local_pose, previous_, dt);
  inert_.apply(dt, local_pose);
  if (strike_left_ > 0.0f) strike_left_ -= dt, strike_time_ += dt;
  return true;
}

}  // namespace game
