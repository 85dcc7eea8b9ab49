// Clip-selection locomotion: the simplest method behind Character::update().
//
// Each step:
// Task parts read: HeadingTask (absent: stand) and StrikeTask (absent: no action).
//  1. An action request (punch, kick, jump) starts its clip when none is playing; a strike picks
//     the punch variant from where the target lies (left, right, high, low or ahead) and turns the
//     character towards a target ahead over the wind-up.
//  2. Otherwise the desired speed picks a gait (idle below idle_speed, run above the midpoint of
//     the walk and run clip speeds), and the heading error asks for a turn rate e / turn_time; the
//     gait's straight or turning clip whose measured turn rate is nearest wins, with a dwell time
//     and a margin so the choice does not flicker.
//  3. A change of clip starts a cross-fade. Loops of the same kind start at the phase the old one
//     had, so feet stay in step; a fade that starts during a fade fades from a frozen copy of the
//     current output pose, so nothing pops.
//  4. Root motion is the weighted blend of the playing clips' root deltas (idle is held in place),
//     plus a heading correction bounded by max_correction so the heading converges even when no
//     clip turns at exactly the rate asked for.
#include <algorithm>
#include <cmath>
#include <vector>

#include "anima/character/character.h"
#include "anima/character/frame.h"
#include "anima/character/method.h"
#include "anima/core/pose.h"

namespace anima {
namespace {

constexpr float kPi = 3.14159265358979f;

enum class Mode : uint8_t { kIdle, kWalk, kRun, kAction };

float finite_or_zero(float v) { return std::isfinite(v) ? v : 0.0f; }

class ClipSelection final : public MotionMethod {
 public:
  ClipSelection(const CharacterModel& model, const ClipSelectionParams& params)
      : model_(model), params_(params) {
    const size_t n = static_cast<size_t>(model.skeleton().joint_count());
    pose_a_.resize(n);
    pose_b_.resize(n);
    frozen_.resize(n);
    last_.resize(n);
    reset();
  }

  const char* name() const override { return "clip selection"; }

  void reset() override {
    mode_ = Mode::kIdle;
    cur_ = {idle_clip(), 0.0f};
    prev_ = {-1, 0.0f};
    from_frozen_ = false;
    fade_len_ = 0.0f;
    fade_ = 0.0f;
    dwell_ = 0.0f;
    aim_left_ = 0.0f;
    aim_time_ = 0.0f;
    action_ = Action::kNone;
    sample(cur_, pose_a_);
    std::copy(pose_a_.begin(), pose_a_.end(), last_.begin());
  }

  bool advance(float dt, const Task& task, const RootState& root, std::span<Transform> local_pose,
               RootDelta& delta) override {
    HeadingTask steering{root.yaw, 0.0f};
    if (const HeadingTask* h = task.get<HeadingTask>()) {
      steering.heading = finite_or_zero(h->heading);
      steering.speed = std::max(0.0f, finite_or_zero(h->speed));
    }
    const StrikeTask* strike = task.get<StrikeTask>();
    dt = std::clamp(finite_or_zero(dt), 0.0f, kMaxFrameStep);
    const float error = wrap_angle(steering.heading - root.yaw);

    if (mode_ == Mode::kAction) {
      const float duration = model_.stats(cur_.clip).duration;
      if (cur_.time + dt >= duration - params_.action_fade_time) {
        const Choice next = select_locomotion(steering.speed, error, /*force=*/true);
        switch_to(next, params_.action_fade_time, /*phase_match=*/false);
      }
    } else if (strike && strike->action != Action::kNone && start_action(*strike, root)) {
      // started
    } else {
      const Choice next = select_locomotion(steering.speed, error, /*force=*/false);
      if (next.clip != cur_.clip) switch_to(next, params_.fade_time, /*phase_match=*/true);
    }

    // Advance the layers and gather their root motion.
    const RootDelta d_cur = layer_delta(cur_, dt, mode_ == Mode::kIdle);
    cur_.time = advance_time(cur_.clip, cur_.time, dt);
    RootDelta d_prev{};
    if (fading()) {
      fade_ = std::min(fade_ + dt, fade_len_);
      if (!from_frozen_) {
        d_prev = layer_delta(prev_, dt, prev_mode_ == Mode::kIdle);
        prev_.time = advance_time(prev_.clip, prev_.time, dt);
      }
    }
    const float w = blend_weight();
    delta.translation = glm::mix(d_prev.translation, d_cur.translation, w);
    delta.yaw = d_prev.yaw + (d_cur.yaw - d_prev.yaw) * w;

    if (mode_ == Mode::kWalk || mode_ == Mode::kRun) {
      const float residual = wrap_angle(steering.heading - (root.yaw + delta.yaw));
      const float gain = 1.0f - std::exp(-dt / std::max(params_.correction_time, 1e-3f));
      const float cap = params_.max_correction * dt;
      delta.yaw += std::clamp(residual * gain, -cap, cap);
    } else if (mode_ == Mode::kAction && aim_time_ > 0.0f) {
      const float step = aim_left_ * std::min(1.0f, dt / aim_time_);
      delta.yaw += step;
      aim_left_ -= step;
      aim_time_ = std::max(0.0f, aim_time_ - dt);
    }
    dwell_ += dt;

    // Pose: the current layer, blended over the fading one. last_ (the source of a frozen fade)
    // is kept only while a blend shows: begin_fade() reads it only then.
    if (fading() && w < 1.0f) {
      sample(cur_, pose_a_);
      if (from_frozen_) {
        pose_blend(frozen_, pose_a_, w, last_);
      } else {
        sample(prev_, pose_b_);
        pose_blend(pose_b_, pose_a_, w, last_);
      }
      std::copy(last_.begin(), last_.end(), local_pose.begin());
    } else {
      sample(cur_, local_pose);
      prev_.clip = -1;
    }
    return true;
  }

  MethodStatus status() const override {
    MethodStatus s;
    s.state = mode_ == Mode::kIdle   ? "idle"
              : mode_ == Mode::kWalk ? "walk"
              : mode_ == Mode::kRun  ? "run"
                                     : action_name(action_);
    s.clip = cur_.clip;
    s.clip_time = cur_.time;
    s.previous_clip = fading() && blend_weight() < 1.0f ? prev_.clip : -1;
    s.blend = s.previous_clip < 0 ? 1.0f : blend_weight();
    return s;
  }

 private:
  struct Layer {
    int clip = -1;
    float time = 0.0f;
  };
  struct Choice {
    int clip = -1;
    Mode mode = Mode::kIdle;
  };

  int idle_clip() const {
    const int idle = model_.clip_for(ClipRole::kIdle);
    return idle >= 0 ? idle : 0;
  }
  int role(ClipRole r) const { return model_.clip_for(r); }

  bool fading() const { return prev_.clip >= 0 || from_frozen_; }
  float blend_weight() const {
    if (!fading() || fade_len_ <= 0.0f) return 1.0f;
    const float x = std::clamp(fade_ / fade_len_, 0.0f, 1.0f);
    return x * x * (3.0f - 2.0f * x);
  }

  Choice select_locomotion(float speed, float error, bool force) const {
    const int walk = role(ClipRole::kWalk);
    const int run = role(ClipRole::kRun);
    if (speed < params_.idle_speed || (walk < 0 && run < 0)) return {idle_clip(), Mode::kIdle};
    bool running = walk < 0;
    if (run >= 0 && walk >= 0) {
      running = speed >= 0.5f * (model_.stats(walk).speed + model_.stats(run).speed);
    }
    const Mode mode = running ? Mode::kRun : Mode::kWalk;
    const ClipRole walk_family[] = {ClipRole::kWalk, ClipRole::kWalkTurnLeftGentle,
                                    ClipRole::kWalkTurnRightGentle, ClipRole::kWalkTurnLeftSharp,
                                    ClipRole::kWalkTurnRightSharp};
    const ClipRole run_family[] = {ClipRole::kRun, ClipRole::kRunTurnLeft, ClipRole::kRunTurnRight};
    const std::span<const ClipRole> family =
        running ? std::span<const ClipRole>(run_family) : std::span<const ClipRole>(walk_family);

    const float wanted =
        std::clamp(error / std::max(params_.turn_time, 1e-3f), -2.0f * kPi, 2.0f * kPi);
    int best = -1;
    float best_cost = 0.0f;
    float current_cost = -1.0f;
    for (ClipRole r : family) {
      const int c = role(r);
      if (c < 0) continue;
      const float cost = std::fabs(model_.stats(c).turn_rate - wanted);
      if (best < 0 || cost < best_cost) best = c, best_cost = cost;
      if (c == cur_.clip) current_cost = cost;
    }
    // Hysteresis inside one gait: keep the current clip for its dwell time, and afterwards unless
    // another one is clearly better.
    if (!force && mode == mode_ && current_cost >= 0.0f &&
        (dwell_ < params_.min_dwell || current_cost - best_cost < params_.switch_margin)) {
      return {cur_.clip, mode};
    }
    return {best, mode};
  }

  void switch_to(const Choice& next, float fade_time, bool phase_match) {
    float start = 0.0f;
    const bool loops = (mode_ == Mode::kWalk || mode_ == Mode::kRun) &&
                       (next.mode == Mode::kWalk || next.mode == Mode::kRun);
    if (phase_match && loops) {
      const float d_old = model_.stats(cur_.clip).duration;
      const float d_new = model_.stats(next.clip).duration;
      if (d_old > 0.0f && d_new > 0.0f) {
        const float phase = cur_.time / d_old;
        start = (phase - std::floor(phase)) * d_new;
      }
    }
    begin_fade(fade_time);
    prev_mode_ = mode_;
    cur_ = {next.clip, start};
    mode_ = next.mode;
    dwell_ = 0.0f;
  }

  // The outgoing layer becomes the fade source: live when nothing was fading, else a frozen copy
  // of the pose the character showed last.
  void begin_fade(float fade_time) {
    if (fading() && blend_weight() < 1.0f) {
      std::copy(last_.begin(), last_.end(), frozen_.begin());
      from_frozen_ = true;
      prev_.clip = -1;
    } else {
      from_frozen_ = false;
      prev_ = cur_;
    }
    fade_ = 0.0f;
    fade_len_ = fade_time;
  }

  bool start_action(const StrikeTask& s, const RootState& root) {
    int clip = -1;
    float aim = 0.0f;
    if (s.action == Action::kJump) {
      clip = role(ClipRole::kJump);
    } else {
      float angle = 0.0f;
      float height = 1.2f;
      if (s.has_target && std::isfinite(s.target.x) && std::isfinite(s.target.y) &&
          std::isfinite(s.target.z)) {
        const glm::vec2 to = glm::vec2(s.target.x, s.target.z) - root.position;
        if (glm::dot(to, to) > 1e-6f) angle = wrap_angle(std::atan2(to.x, to.y) - root.yaw);
        height = s.target.y;
      }
      if (s.action == Action::kKick) {
        clip = role(ClipRole::kKick);
        aim = angle;
      } else {
        ClipRole r = ClipRole::kPunchForward;
        if (angle > params_.aim_cone && role(ClipRole::kPunchLeft) >= 0) {
          r = ClipRole::kPunchLeft;
        } else if (angle < -params_.aim_cone && role(ClipRole::kPunchRight) >= 0) {
          r = ClipRole::kPunchRight;
        } else if (height > params_.high_target && role(ClipRole::kPunchHigh) >= 0) {
          r = ClipRole::kPunchHigh;
        } else if (height < params_.low_target && role(ClipRole::kPunchLow) >= 0) {
          r = ClipRole::kPunchLow;
        }
        if (r == ClipRole::kPunchForward || r == ClipRole::kPunchHigh || r == ClipRole::kPunchLow) {
          aim = angle;
        }
        clip = role(r);
        if (clip < 0) clip = role(ClipRole::kPunchForward);
      }
      // Turning further than the side strikes reach would look like a spin; cap it.
      aim = std::clamp(aim, -kPi * 0.5f, kPi * 0.5f);
    }
    if (clip < 0) return false;
    begin_fade(params_.action_fade_time);
    prev_mode_ = mode_;
    cur_ = {clip, 0.0f};
    mode_ = Mode::kAction;
    action_ = s.action;
    dwell_ = 0.0f;
    aim_left_ = aim;
    aim_time_ = std::min(0.25f, 0.4f * model_.stats(clip).duration);
    return true;
  }

  float advance_time(int clip, float t, float dt) const {
    const Clip& c = model_.clips()[static_cast<size_t>(clip)];
    const float d = c.duration();
    t += dt;
    if (c.looping() && d > 0.0f && t >= d) t = std::fmod(t, d);
    if (!c.looping()) t = std::min(t, d);
    return t;
  }

  RootDelta layer_delta(const Layer& layer, float dt, bool in_place) const {
    if (in_place || layer.clip < 0) return {};
    const Clip& c = model_.clips()[static_cast<size_t>(layer.clip)];
    const float t1 = c.looping() ? layer.time + dt : std::min(layer.time + dt, c.duration());
    return clip_root_delta(c, layer.time, t1);
  }

  void sample(const Layer& layer, std::span<Transform> out) const {
    clip_sample(model_.clips()[static_cast<size_t>(layer.clip)], layer.time, out);
  }

  const CharacterModel& model_;
  ClipSelectionParams params_;
  Mode mode_ = Mode::kIdle;
  Mode prev_mode_ = Mode::kIdle;
  Action action_ = Action::kNone;
  Layer cur_;
  Layer prev_;
  bool from_frozen_ = false;
  float fade_ = 0.0f;
  float fade_len_ = 0.0f;
  float dwell_ = 0.0f;
  float aim_left_ = 0.0f;
  float aim_time_ = 0.0f;
  std::vector<Transform> pose_a_, pose_b_, frozen_, last_;
};

}  // namespace

std::unique_ptr<MotionMethod> make_clip_selection(const CharacterModel& model,
                                                  const ClipSelectionParams& params) {
  return std::make_unique<ClipSelection>(model, params);
}

}  // namespace anima
