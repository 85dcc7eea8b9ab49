// Free roam ("play"): the hero, steered by the player (or wandering with --hero-ai), among the
// props and a wandering crowd; punches and kicks aim at the nearest strikeable prop (the
// StrikeTask's target) and rock it. The hero and the crowd each run one locomotion method
// (locomotion.h: latent controllers by default, motion matching, clip selection), switched with
// M and N or in the HUD; I toggles the inertialization of the switches. On the latent
// controllers a punch or kick at a prop plays the punch or kick strike controller (the crowd
// strikes props it passes too); a strike lands when the striking joint (the policy's hand or
// foot) reaches the prop, a clip's strike 40 % into the clip. The HUD and the latent view show
// the running controller (walk, run, punch, kick), its task (heading, or the strike's target),
// the chosen action, the latent state and the last switch; the latent view also its last step's
// candidates and a trail.
// Steering, the wander AI, strikes and collisions are the runtime API's callers here
// (anima::Steering in, Character position, yaw and status out); World::step_agents updates.
#include <imgui.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "hud.h"
#include "mode.h"
#include "world.h"

namespace game {
namespace {

class FreeRoamMode final : public GameMode {
 public:
  const char* name() const override { return "play"; }
  const char* keys() const override {
    return "WASD/arrows move  Shift run  J punch  K kick  Space jump  M/N hero/crowd method  "
           "I inertialize  Q/E orbit  wheel zoom";
  }

  void update(World& w, const InputState& in, float dt) override {
    std::span<Agent> agents = w.agents();
    if (in.pressed(Key::kM) || in.pressed(Button::kRight)) cycle_locomotion(w, 0);
    if (in.pressed(Key::kN) || in.pressed(Button::kLeft)) cycle_locomotion(w, 1);
    if (in.pressed(Key::kI)) w.set_inertialize(!w.inertialize());
    if (w.options().hero_ai) {
      wander(w, agents[0], dt);
    } else {
      steer_hero(w, in);
    }
    for (size_t i = 1; i < agents.size(); ++i) wander(w, agents[i], dt);
    w.step_agents(dt);
    for (Agent& a : agents) update_strikes(w, a);
    resolve_collisions(w);
    record_trail(w);
    update_caption(w);
  }

  CameraGoal camera(World& w) override {
    const Agent& h = w.hero();
    const float height = w.content().characters[size_t(h.asset)].height;
    CameraGoal g;
    g.focus = glm::vec3(h.character.position().x, 0.0f, h.character.position().y) +
              glm::vec3(0.0f, 0.55f * height, 0.0f);
    g.subject_height = height;
    return g;
  }

  void build_frame(World& w, FrameBuilder& fb) override {
    for (const Agent& ag : w.agents()) fb.agent(ag, show_skeletons_);
    if (show_steering_ && w.hud_visible()) {
      // Desired heading (yellow) and facing (white) on the ground around the hero.
      const Agent& h = w.hero();
      const glm::vec3 p(h.character.position().x, 0.03f, h.character.position().y);
      const float hs = h.steering.heading, y = h.character.yaw();
      const float len = 0.4f + 0.3f * h.steering.speed;
      fb.line(p, p + glm::vec3(std::sin(hs), 0.0f, std::cos(hs)) * len,
              {1.0f, 0.85f, 0.1f, 0.9f});
      fb.line(p, p + glm::vec3(std::sin(y), 0.0f, std::cos(y)) * 0.6f, {1.0f, 1.0f, 1.0f, 0.8f});
    }
  }

  void hud_status(World& w) override {
    const Agent& h = w.hero();
    const AgentStatus st = w.status(h);
    locomotion_lines(w);
    ImGui::Separator();
    ImGui::Text("state  %s", st.state);
    const std::string_view clip = st.clip >= 0 ? st.clip_name : std::string_view("-");
    ImGui::Text("clip  %.*s  %.2f s", int(clip.size()), clip.data(), st.clip_time);
    // Always one line, so the auto-sized window does not jump when a fade starts or ends.
    if (st.previous_clip >= 0) {
      ImGui::Text("fading from %.*s  %.0f%%", int(st.previous_clip_name.size()),
                  st.previous_clip_name.data(), 100.0f * st.blend);
    } else {
      ImGui::TextDisabled("no cross-fade");
    }
    ImGui::Separator();
    ImGui::Text("steering  heading %+.0f deg  speed %.2f m/s", glm::degrees(h.steering.heading),
                h.steering.speed);
    ImGui::Text("          action %s%s", anima::action_name(h.steering.action),
                h.steering.has_target ? " (at target)" : "");
    // The StrikeTask's target: the nearest strikeable prop within reach, as J and K would aim.
    const int p = nearest_strikeable(w, h.character.position(), kStrikeRange);
    if (p >= 0) {
      const Prop& prop = w.props()[size_t(p)];
      ImGui::Text("          strike target  %s, %.1f m, %.2f m up", prop.name.c_str(),
                  glm::length(ground(prop.strike_point) - h.character.position()),
                  prop.strike_point.y);
    } else {
      ImGui::TextDisabled("          strike target  none within %.0f m", kStrikeRange);
    }
    ImGui::Text("hero  yaw %+.0f deg  speed %.2f m/s", glm::degrees(st.yaw), st.speed);
    ImGui::Text("characters %zu", w.agents().size());
    if (w.dropped_characters() > 0)
      ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%d not drawn (joint buffer full)",
                         w.dropped_characters());
    ImGui::Checkbox("skeletons", &show_skeletons_);
    ImGui::SameLine();
    ImGui::Checkbox("steering", &show_steering_);
  }

  LatentSubject latent_subject(const World& w) const override {
    const AgentStatus st = w.status(w.hero());
    LatentSubject s;
    s.asset = w.hero().asset;
    if (st.clip >= 0) s.clip = st.clip_name, s.time = st.clip_time;
    s.place = LatentSubject::kBottomRight;
    // A running controller: its model, state, candidates and trail (record_trail).
    if (const auto* c = hero_controller(w); c && trail_count_ > 0) {
      s.latent_model = controller_view(w, *c);
      s.state = trail_[trail_count_ - 1];
      s.candidates = std::span<const glm::vec2>(candidates_.data(), size_t(candidate_count_));
      s.chosen = c->controller_status().choice.action;
      s.trail = std::span<const glm::vec2>(trail_.data(), size_t(trail_count_));
      s.caption = std::string_view(caption_.data());
    }
    return s;
  }

 private:
  static constexpr float kStrikeRange = 3.0f;  // m, strikes aim at props this close
  // A striking joint lands on a prop within its collision radius plus this (m, horizontal; for a
  // target disc also within kDiscReach of its centre's height).
  static constexpr float kJointReach = 0.12f;
  static constexpr float kDiscReach = 0.35f;
  static constexpr float kFollowThrough = 0.35f;  // s the strike controller plays after a hit
  // The crowd strikes a prop it passes within this (m) with this chance per frame.
  static constexpr float kCrowdStrikeRange = 1.1f;
  static constexpr float kCrowdStrikeChance = 0.02f;

  static const anima::control::LatentController* hero_controller(const World& w) {
    const Agent& h = w.hero();
    return h.locomotion ? h.locomotion->active_controller() : nullptr;
  }
  // The latent view (CharacterAsset::latents index) of a controller's model, -1: none.
  static int controller_view(const World& w, const anima::control::LatentController& c) {
    const CharacterAsset& a = w.content().characters[size_t(w.hero().asset)];
    for (const auto& ctrl : a.controllers) {
      if (ctrl.policy.get() == &c.policy()) return ctrl.view;
    }
    return -1;
  }
  static const char* controller_name(const World& w, const anima::control::LatentController& c) {
    const CharacterAsset& a = w.content().characters[size_t(w.hero().asset)];
    for (const auto& ctrl : a.controllers) {
      if (ctrl.policy.get() == &c.policy()) return ctrl.name.c_str();
    }
    return "?";
  }

  void cycle_locomotion(World& w, int group) {
    const int n = int(Locomotion::kCount);
    for (int step = 1; step < n; ++step) {
      const Locomotion next = Locomotion((int(w.locomotion(group)) + step) % n);
      if (w.set_locomotion(group, next)) return;
    }
  }

  // The hero controller's state, appended to the trail at each of its steps, and its candidates.
  void record_trail(const World& w) {
    const anima::control::LatentController* c = hero_controller(w);
    if (!c) {
      trail_count_ = 0, last_steps_ = -1, candidate_count_ = 0, trail_policy_ = nullptr;
      return;
    }
    if (&c->policy() != trail_policy_) trail_count_ = 0, last_steps_ = -1, trail_policy_ = &c->policy();
    const anima::control::ControllerStatus& cs = c->controller_status();
    if (cs.steps == last_steps_ && trail_count_ > 0) return;
    last_steps_ = cs.steps;
    const bool two = c->policy().latent_dim() > 1;
    const glm::vec2 x(cs.x[0], two ? cs.x[1] : 0.0f);
    if (trail_count_ == int(trail_.size())) {
      std::copy(trail_.begin() + 1, trail_.end(), trail_.begin());
      --trail_count_;
    }
    trail_[size_t(trail_count_++)] = x;
    const anima::control::ActionSet& as = c->last_actions();
    candidate_count_ = cs.steps > 0 ? std::min(as.count, int(candidates_.size())) : 0;
    for (int i = 0; i < candidate_count_; ++i) {
      candidates_[size_t(i)] = glm::vec2(as.actions[i].x[0], two ? as.actions[i].x[1] : 0.0f);
    }
  }

  void locomotion_lines(World& w) {
    // One radio row per group: what the player picked (M / N cycle it).
    for (int group = 0; group < 2; ++group) {
      ImGui::PushID(group);
      ImGui::Text(group == 0 ? "hero  [M]" : "crowd [N]");
      for (int i = 0; i < int(Locomotion::kCount); ++i) {
        const Locomotion l = Locomotion(i);
        ImGui::SameLine();
        if (!w.locomotion_available(l)) {
          ImGui::TextDisabled("(%s: not loaded)", locomotion_flag_name(l));
          continue;
        }
        if (ImGui::RadioButton(locomotion_name(l), w.locomotion(group) == l)) {
          w.set_locomotion(group, l);
        }
      }
      ImGui::PopID();
    }
    bool inert = w.inertialize();
    if (ImGui::Checkbox("inertialize method switches [I]", &inert)) w.set_inertialize(inert);
    const Agent& h = w.hero();
    if (!h.locomotion) return;
    ImGui::SameLine();
    ImGui::TextDisabled("%d switches, blending %.1f cm", h.locomotion->switches(),
                        100.0f * h.locomotion->blending());
    // What runs now, and its numbers.
    if (const anima::control::LatentController* c = h.locomotion->active_controller()) {
      const anima::control::ControllerStatus& cs = c->controller_status();
      ImGui::Text("running  latent controller '%s', step %d", controller_name(w, *c), cs.steps);
      if (c->policy().desc().task == anima::control::TaskKind::kStrike) {
        const anima::Action act = h.locomotion->strike_action();
        ImGui::Text("task  %s at %s: %.2f m, %+.0f deg in the root frame  (%.2f s in)",
                    anima::action_name(act), strike_target_name(w, h), cs.theta[0],
                    glm::degrees(cs.theta[1]), h.locomotion->strike_time());
        ImGui::Text("striking joint %s  %.2f m from the target at closest", strike_joint_name(h, *c),
                    hero_reach_);
      } else {
        ImGui::Text("task  heading %+.0f deg (theta %+.0f deg in the root frame)  speed %.2f m/s",
                    glm::degrees(h.steering.heading), glm::degrees(cs.theta[0]), h.steering.speed);
      }
      ImGui::Text("action  %d of %d  score %.2f  (reward %.2f, value %.2f)", cs.choice.action,
                  cs.action_count, cs.choice.score, cs.choice.reward, cs.choice.value);
      ImGui::Text("latent  (%+.2f, %+.2f)  pose variance %.2g", cs.x[0], cs.x[1],
                  cs.pose_variance);
      const anima::control::ControllerSwitcher& sw = *h.locomotion->switcher();
      const anima::control::SwitchInfo& si = sw.last_switch();
      if (si.switches > 0) {
        ImGui::Text("switch  %s -> %s  (inversion from frame %d, %d iterations)  blend %.0f%%",
                    controller_name(w, sw.controller(si.from)), controller_name(w, sw.controller(si.to)),
                    si.start_frame, si.iterations, 100.0f * si.weight);
      } else {
        ImGui::TextDisabled("switch  none yet between controllers");
      }
    } else if (const anima::matching::MotionMatching* m = h.locomotion->matching();
               m && &h.locomotion->active() == m) {
      ImGui::Text("running  motion matching, entry %d", m->current_entry());
      ImGui::Text("task  heading %+.0f deg  speed %.2f m/s", glm::degrees(h.steering.heading),
                  h.steering.speed);
      ImGui::Text("search  cost %.2f  %d searches, %d transitions", m->last_search().cost,
                  m->searches(), m->transitions());
    } else {
      // Why clip selection runs when another method was chosen.
      const std::string_view state = h.locomotion->status().state;
      const char* why = w.locomotion(0) == Locomotion::kClips ? ""
                        : state == "jump" ? " (jumps are clips)"
                        : state == "punch" || state == "kick"
                            ? (w.locomotion(0) == Locomotion::kLatent
                                   ? " (a strike out of reach or without its strike policy: clips)"
                                   : " (strikes are clips)")
                        : state == "run" ? " (no run policy loaded: the run clips)"
                        : state == "idle" && w.locomotion(0) == Locomotion::kLatent
                            ? " (standing: the walk model has no idle)"
                            : "";
      ImGui::Text("running  clip selection%s", why);
      ImGui::Text("task  heading %+.0f deg  speed %.2f m/s", glm::degrees(h.steering.heading),
                  h.steering.speed);
    }
    ImGui::Text("crowd update %.2f ms (%zu characters, %d threads)", w.crowd_ms(), w.agents().size() - 1,
                w.crowd_threads());
  }

  int nearest_strikeable(const World& w, const glm::vec2& from, float max_distance) const {
    const auto props = w.props();
    int best = -1;
    float best_d = max_distance;
    for (size_t i = 0; i < props.size(); ++i) {
      if (!props[i].strikeable) continue;
      const float d = glm::length(ground(props[i].strike_point) - from) - props[i].collision_radius;
      if (d < best_d) best_d = d, best = static_cast<int>(i);
    }
    return best;
  }

  void steer_hero(World& w, const InputState& in) {
    Agent& h = w.hero();
    const anima::CharacterModel& m = h.character.model();
    anima::Steering s;
    s.heading = h.character.yaw();
    glm::vec2 move(0.0f);  // x: right, y: forward
    if (in.down(Key::kW) || in.down(Key::kUp)) move.y += 1.0f;
    if (in.down(Key::kS) || in.down(Key::kDown)) move.y -= 1.0f;
    if (in.down(Key::kD) || in.down(Key::kRight)) move.x += 1.0f;
    if (in.down(Key::kA) || in.down(Key::kLeft)) move.x -= 1.0f;
    if (glm::length(in.left_stick) > glm::length(move)) move = in.left_stick;
    const float magnitude = std::min(1.0f, glm::length(move));
    const bool run = in.down(Key::kShift) || in.right_trigger > 0.5f || in.down(Button::kRB);
    if (magnitude > 0.15f) {
      const float cy = w.camera().yaw;
      const glm::vec2 forward(std::sin(cy), std::cos(cy));
      const glm::vec2 right(-std::cos(cy), std::sin(cy));
      const glm::vec2 world = forward * move.y + right * move.x;
      s.heading = std::atan2(world.x, world.y);
      const float walk = role_speed(m, anima::ClipRole::kWalk, 1.4f);
      const float run_speed = role_speed(m, anima::ClipRole::kRun, 3.5f);
      s.speed = run ? run_speed : walk * std::max(magnitude, 0.6f);
    }
    if (in.pressed(Key::kJ) || in.pressed(Button::kX)) s.action = anima::Action::kPunch;
    if (in.pressed(Key::kK) || in.pressed(Button::kY) || in.pressed(Button::kB)) {
      s.action = anima::Action::kKick;
    }
    if (in.pressed(Key::kSpace) || in.pressed(Button::kA)) s.action = anima::Action::kJump;
    if (s.action == anima::Action::kPunch || s.action == anima::Action::kKick) {
      const int p = nearest_strikeable(w, h.character.position(), kStrikeRange);
      if (p >= 0) {
        s.has_target = true;
        s.target = w.props()[size_t(p)].strike_point;
        h.strike_prop = p;
        h.strike_landed = false;
      } else {
        h.strike_prop = -1;
      }
    }
    h.steering = s;
  }

  void wander(World& w, Agent& a, float dt) {
    const anima::CharacterModel& m = a.character.model();
    anima::Steering s;
    s.heading = a.character.yaw();
    const glm::vec2 pos = a.character.position();
    if (a.wait > 0.0f) {
      a.wait -= dt;
    } else {
      glm::vec2 to = a.goal - pos;
      if (glm::length(to) < 0.8f) {
        a.wait = 0.5f + 3.0f * random01(a.rng);
        a.goal = w.random_goal(a.rng);
        a.running = random01(a.rng) < 0.3f;
      } else {
        // Steer towards the goal, bending away from characters and props close ahead.
        glm::vec2 dir = glm::normalize(to);
        const glm::vec2 facing(std::sin(a.character.yaw()), std::cos(a.character.yaw()));
        glm::vec2 push(0.0f);
        auto avoid = [&](const glm::vec2& other, float radius) {
          const glm::vec2 d = pos - other;
          const float dist = glm::length(d);
          const float reach = radius + 1.6f;
          if (dist < 1e-4f || dist > reach || glm::dot(-d, facing) < 0.0f) return;
          push += d / dist * (reach - dist) / reach;
        };
        for (const Agent& o : w.agents()) {
          if (&o != &a) avoid(o.character.position(), kAgentRadius);
        }
        for (const Prop& p : w.props()) avoid(ground(p.position), p.collision_radius);
        dir = dir + 1.5f * push;
        if (glm::length(dir) > 1e-4f) s.heading = std::atan2(dir.x, dir.y);
        s.speed = a.running ? role_speed(m, anima::ClipRole::kRun, 3.5f)
                            : role_speed(m, anima::ClipRole::kWalk, 1.4f);
        // Now and then a punch or kick at a prop within reach (the wandering hero too).
        const int p = nearest_strikeable(w, pos, kCrowdStrikeRange);
        if (p >= 0 && random01(a.rng) < kCrowdStrikeChance) {
          s.action = random01(a.rng) < 0.5f ? anima::Action::kPunch : anima::Action::kKick;
          s.has_target = true;
          s.target = w.props()[size_t(p)].strike_point;
          a.strike_prop = p;
          a.strike_landed = false;
        }
      }
    }
    a.steering = s;
  }

  void update_strikes(World& w, Agent& a) {
    const AgentStatus st = w.status(a);
    const std::string_view state(st.state);
    const bool striking = state == "punch" || state == "kick";
    if (&a == &w.hero() && !striking) hero_reach_ = 1e9f;
    if (!striking || a.strike_prop < 0 || a.strike_landed) return;
    Prop& p = w.props()[size_t(a.strike_prop)];
    const anima::control::LatentController* c =
        a.locomotion ? a.locomotion->active_controller() : nullptr;
    if (c && c->policy().desc().task == anima::control::TaskKind::kStrike) {
      // A strike controller: lands when its striking joint reaches the prop.
      const int j = c->policy().desc().strike_chain.back();
      const glm::vec3 at(a.character.world_matrix() * a.character.model_matrices()[size_t(j)][3]);
      const float d = glm::length(ground(at) - ground(p.strike_point));
      const float dy = at.y - p.strike_point.y;
      if (&a == &w.hero()) hero_reach_ = std::min(hero_reach_, d);
      const bool height_ok = p.kind == Prop::kTarget ? std::abs(dy) <= kDiscReach : dy <= 0.6f;
      if (d > p.collision_radius + kJointReach || !height_ok) return;
      a.locomotion->finish_strike(kFollowThrough);
    } else {
      // A clip: lands 40 % into it, when the prop is within reach.
      if (st.clip < 0) return;
      const float duration = a.character.model().stats(st.clip).duration;
      if (st.clip_time < 0.4f * duration) return;
      a.strike_landed = true;
      const float reach = 1.25f + p.collision_radius;
      if (glm::length(ground(p.strike_point) - st.position) > reach) return;  // swung at the air
    }
    a.strike_landed = true;
    const glm::vec2 to = ground(p.strike_point) - st.position;
    const glm::vec2 dir = glm::length(to) > 1e-4f ? glm::normalize(to) : glm::vec2(0.0f, 1.0f);
    p.tilt_velocity += dir * (state == "kick" ? 1.6f : 1.0f);
    p.flash = 1.0f;
    p.hits++;
  }

  // The latent view's line: the running controller, and when striking its action and target.
  void update_caption(const World& w) {
    caption_[0] = '\0';
    const anima::control::LatentController* c = hero_controller(w);
    if (!c) return;
    const Agent& h = w.hero();
    if (c->policy().desc().task == anima::control::TaskKind::kStrike) {
      const anima::control::ControllerStatus& cs = c->controller_status();
      std::snprintf(caption_.data(), caption_.size(), "%s: %s at %s, %.2f m %+.0f deg, action %d",
                    controller_name(w, *c), anima::action_name(h.locomotion->strike_action()),
                    strike_target_name(w, h), cs.theta[0], glm::degrees(cs.theta[1]),
                    cs.choice.action);
    } else {
      std::snprintf(caption_.data(), caption_.size(), "%s: heading, action %d", controller_name(w, *c),
                    c->controller_status().choice.action);
    }
  }

  static const char* strike_target_name(const World& w, const Agent& a) {
    return a.strike_prop >= 0 ? w.props()[size_t(a.strike_prop)].name.c_str() : "no target";
  }
  static const char* strike_joint_name(const Agent& a, const anima::control::LatentController& c) {
    const int j = c.policy().desc().strike_chain.back();
    return a.character.model().skeleton().names()[size_t(j)].c_str();
  }

  void resolve_collisions(World& w) {
    std::span<Agent> agents = w.agents();
    for (size_t i = 0; i < agents.size(); ++i) {
      glm::vec2 p = agents[i].character.position();
      for (size_t j = i + 1; j < agents.size(); ++j) {
        const glm::vec2 q = agents[j].character.position();
        const glm::vec2 d = p - q;
        const float dist = glm::length(d);
        if (dist >= 2.0f * kAgentRadius || dist < 1e-5f) continue;
        const glm::vec2 n = d / dist * (0.5f * (2.0f * kAgentRadius - dist));
        p += n;
        agents[j].character.set_root(q - n, agents[j].character.yaw());
      }
      for (const Prop& prop : w.props()) {
        if (prop.collision_radius <= 0.0f) continue;
        const glm::vec2 d = p - ground(prop.position);
        const float dist = glm::length(d);
        const float min_d = prop.collision_radius + kAgentRadius;
        if (dist < min_d && dist > 1e-5f) p = ground(prop.position) + d / dist * min_d;
      }
      agents[i].character.set_root(p, agents[i].character.yaw());
    }
  }

  bool show_skeletons_ = false;
  bool show_steering_ = true;
  // The hero controller's recent latent states (oldest first) and its last step's candidates.
  std::array<glm::vec2, 48> trail_{};
  int trail_count_ = 0, last_steps_ = -1;
  std::array<glm::vec2, anima::control::kMaxActions> candidates_{};
  int candidate_count_ = 0;
  const anima::control::Policy* trail_policy_ = nullptr;  // the controller the trail is of
  float hero_reach_ = 1e9f;  // closest the hero's striking joint came to its target (m)
  std::array<char, 128> caption_{};
};

}  // namespace

std::unique_ptr<GameMode> make_free_roam_mode() { return std::make_unique<FreeRoamMode>(); }

}  // namespace game
