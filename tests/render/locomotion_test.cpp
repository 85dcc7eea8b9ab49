// The free-roam locomotion switcher (samples/game/locomotion.cpp) on the default content: the
// method the player picks runs, a latent controller takes over walking from the clip on show,
// and a change of method is inertialized (no pose jump) unless switched off; walk -> punch ->
// walk goes through the ControllerSwitcher (latent inversion plus blending) without a pop.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <vector>

#include "anima/bake/matching/database.h"
#include "anima/character/character.h"
#include "anima/control/policy.h"
#include "anima/core/pack.h"
#include "anima/latent/model.h"
#include "locomotion.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace {

// The largest distance a joint moved since `last` (model space, m), 0 on the first frame; `last`
// becomes this frame's joint positions.
float largest_joint_move(const anima::Character& ch, std::vector<glm::vec3>& last, bool first) {
  float jump = 0.0f;
  for (size_t j = 0; j < last.size(); ++j) {
    const glm::vec3 p(ch.model_matrices()[j][3]);
    if (!first) jump = std::max(jump, glm::length(p - last[j]));
    last[j] = p;
  }
  return jump;
}

struct Content {
  anima::PackBuffer humanoid_bytes, policy_bytes;
  anima::CharacterModel model;
  anima::latent::LatentModel latent;
  std::unique_ptr<anima::control::Policy> policy;
  anima::matching::MatchDatabase db;
  std::vector<std::byte> punch_bytes;
  std::optional<anima::control::PackPolicy> punch;  // punch_policy.anpk when baked
};

// The baked humanoid and walk policy; null (and why) when the content build has not run.
std::unique_ptr<Content> load(std::string& why) {
  const fs::path dir = ANIMA_PACKS_DIR;
  const fs::path h = dir / "humanoid.anpk", p = dir / "walk_policy.anpk";
  if (!fs::exists(h) || !fs::exists(p)) {
    why = "needs " + h.string() + " and " + p.string() + " (anima-bake build content)";
    return nullptr;
  }
  auto c = std::make_unique<Content>();
  auto hb = anima::PackBuffer::read_file(h.string());
  auto pb = anima::PackBuffer::read_file(p.string());
  REQUIRE(hb);
  REQUIRE(pb);
  c->humanoid_bytes = std::move(*hb);
  c->policy_bytes = std::move(*pb);
  auto hp = c->humanoid_bytes.open();
  auto pp = c->policy_bytes.open();
  REQUIRE(hp);
  REQUIRE(pp);
  auto m = anima::CharacterModel::from_pack(*hp);
  REQUIRE(m);
  c->model = std::move(*m);
  auto desc = anima::control::read_policy(*pp);
  REQUIRE(desc);
  auto lm = anima::latent::read_latent_model(*pp, desc->model);
  REQUIRE(lm);
  c->latent = std::move(*lm);
  auto pol = anima::control::Policy::create(c->latent, std::move(*desc));
  REQUIRE(pol);
  c->policy = std::make_unique<anima::control::Policy>(std::move(*pol));
  std::vector<anima::Clip> clips;
  for (const char* n : {"idle", "walk", "walk_turn_left_gentle", "walk_turn_right_gentle"}) {
    const int i = c->model.find_clip(n);
    REQUIRE(i >= 0);
    clips.push_back(c->model.clips()[size_t(i)]);
  }
  auto dd = anima::bake::matching::build_match_database(c->model.skeleton(), c->model.name(),
                                                        c->model.name(), clips);
  REQUIRE(dd);
  auto db = anima::matching::MatchDatabase::create(std::move(*dd));
  REQUIRE(db);
  c->db = std::move(*db);
  if (const fs::path pp = dir / "punch_policy.anpk"; fs::exists(pp)) {
    auto bytes = anima::read_file_bytes(pp.string());
    REQUIRE(bytes);
    c->punch_bytes = std::move(*bytes);
    auto pack = anima::Pack::open(c->punch_bytes);
    REQUIRE(pack);
    auto punch = anima::control::read_pack_policy(*pack);
    REQUIRE(punch);
    c->punch = std::move(*punch);
  }
  return c;
}

// Walks 1 s with `from`, switches to `to` and walks 1 s more at 60 Hz. Returns the largest
// frame-to-frame move of any joint (model space, m) in the 5 frames after the switch, and in
// the 30 frames before it.
std::pair<float, float> switch_jump(const Content& c, game::Locomotion from, game::Locomotion to,
                                    bool inertialize, std::string* running = nullptr) {
  game::LocomotionAssets assets;
  assets.walk = c.policy.get();
  assets.matching = &c.db;
  auto method = game::SwitchedLocomotion::create(c.model, assets, from);
  REQUIRE(method);
  game::SwitchedLocomotion* loco = method->get();
  loco->set_inertialize(inertialize);
  anima::Character ch(c.model, std::move(*method));
  anima::Steering s;
  s.speed = 1.3f;
  std::vector<glm::vec3> last(size_t(c.model.skeleton().joint_count()));
  float before = 0.0f, after = 0.0f;
  for (int f = 0; f < 120; ++f) {
    if (f == 60) REQUIRE(loco->select(to));
    REQUIRE(ch.update(1.0f / 60.0f, s));
    const float jump = largest_joint_move(ch, last, f == 0);
    if (f >= 30 && f < 60) before = std::max(before, jump);
    if (f >= 60 && f < 65) after = std::max(after, jump);
  }
  if (running) *running = loco->active().name();
  return {before, after};
}

}  // namespace

TEST_CASE("free-roam locomotion: the chosen method runs, and method switches are inertialized") {
  std::string why;
  const auto c = load(why);
  if (!c) ANIMA_SKIP(why);
  std::string running;
  // Clip selection -> motion matching mid-stride: motion matching starts from its own search,
  // so the pose jumps when cut; inertialized, the worst frame stays near a walking frame's.
  const auto [walk_cut, cut] =
      switch_jump(*c, game::Locomotion::kClips, game::Locomotion::kMatching, false, &running);
  CHECK(running == std::string("motion matching"));
  const auto [walk_inert, inert] =
      switch_jump(*c, game::Locomotion::kClips, game::Locomotion::kMatching, true);
  MESSAGE("largest joint move per frame: walking " << walk_cut << " m, at the switch cut " << cut
                                                   << " m, inertialized " << inert << " m");
  CHECK(walk_cut == doctest::Approx(walk_inert));  // the same walk before the switch
  CHECK(cut > 2.0f * walk_cut);
  CHECK(inert < 0.5f * cut);
  CHECK(inert < 1.5f * walk_inert);
  // Clip selection -> the latent walk controller: it starts on the walk clip's training frame.
  const auto [walk_l, latent] =
      switch_jump(*c, game::Locomotion::kClips, game::Locomotion::kLatent, true, &running);
  CHECK(running == std::string("latent controller"));
  MESSAGE("to the latent controller: walking " << walk_l << " m, at the switch " << latent << " m");
  CHECK(latent < 1.5f * walk_l);
  // An unavailable method is refused; standing on the latent controller is the idle clip.
  game::LocomotionAssets none;
  auto m = game::SwitchedLocomotion::create(c->model, none, game::Locomotion::kLatent);
  REQUIRE(m);
  CHECK((*m)->selected() == game::Locomotion::kClips);
  CHECK_FALSE((*m)->select(game::Locomotion::kMatching));
}

TEST_CASE("free-roam latent controllers: walk -> punch -> walk switch without a pop") {
  std::string why;
  const auto c = load(why);
  if (!c) ANIMA_SKIP(why);
  if (!c->punch) ANIMA_SKIP("needs punch_policy.anpk (anima-bake build content)");
  game::LocomotionAssets assets;
  assets.walk = c->policy.get();
  assets.punch = c->punch->policy.get();
  auto method = game::SwitchedLocomotion::create(c->model, assets, game::Locomotion::kLatent);
  REQUIRE(method);
  game::SwitchedLocomotion* loco = method->get();
  anima::Character ch(c->model, std::move(*method));
  // Walk 2 s at 60 Hz; punch at a target 0.6 m ahead at 1.25 m (frame 120); after 1 s of the
  // strike controller report the hit (finish_strike), so the walk resumes at frame 181.
  std::vector<glm::vec3> last(size_t(c->model.skeleton().joint_count()));
  float walking = 0.0f, striking = 0.0f, to_punch = 0.0f, to_walk = 0.0f, reach_time = -1.0f;
  const int hand = c->punch->policy->desc().strike_chain.back();
  glm::vec3 target(0.0f);
  std::string during, after;
  for (int f = 0; f < 300; ++f) {
    anima::Steering s;
    s.speed = 1.3f;
    s.heading = ch.yaw();
    if (f == 120) {
      const glm::vec2 ahead = ch.position() + 0.6f * glm::vec2(std::sin(ch.yaw()), std::cos(ch.yaw()));
      s.action = anima::Action::kPunch;
      s.has_target = true;
      s.target = target = glm::vec3(ahead.x, 1.25f, ahead.y);
    }
    if (f == 180) loco->finish_strike(0.0f);
    REQUIRE(ch.update(1.0f / 60.0f, s));
    const float jump = largest_joint_move(ch, last, f == 0);
    if (f == 150) during = loco->active().name(), during += std::string(" ") + loco->status().state;
    if (f == 250) after = loco->active().name(), after += std::string(" ") + loco->status().state;
    if (f >= 60 && f < 120) walking = std::max(walking, jump);
    // The switch frames: the whole blend (0.4 s) after walk -> punch.
    if (f >= 145 && f < 180) striking = std::max(striking, jump);
    if (f >= 120 && f < 145) to_punch = std::max(to_punch, jump);
    // The hand's distance to the target from the press on (the strike entry, switcher.h).
    if (f >= 120 && f < 180) {
      const glm::vec3 h(ch.model_matrices()[size_t(hand)][3]);
      const float c = std::cos(ch.yaw()), sn = std::sin(ch.yaw());
      const glm::vec3 w(ch.position().x + c * h.x + sn * h.z, h.y, ch.position().y - sn * h.x + c * h.z);
      const float d = glm::length(w - target);
      if (reach_time < 0.0f && d <= 0.25f) reach_time = float(f - 119) / 60.0f;
    }
    if (f >= 181 && f < 184) to_walk = std::max(to_walk, jump);
  }
  // Both switches went through the switcher (latent inversion), not a method change.
  const anima::control::ControllerSwitcher& sw = *loco->switcher();
  CHECK(sw.last_switch().switches == 2);
  CHECK(sw.last_switch().from == 1);  // punch (walk is controller 0)
  CHECK(sw.last_switch().to == 0);
  CHECK(during == "latent controller punch");
  CHECK(after == "latent controller latent");
  MESSAGE("largest joint move per frame (m): walking " << walking << ", striking " << striking
                                                       << ", walk->punch switch frames " << to_punch
                                                       << ", punch->walk switch frames " << to_walk);
  // A punch pressed while walking lands as fast as from standing (0.23 s; the inversion of the
  // walking pose took 0.75-1.25 s, tests/runtime/control/strikewalk_test.cpp).
  MESSAGE("the hand within 0.25 m of the target " << reach_time << " s after the press");
  CHECK(reach_time > 0.0f);
  CHECK(reach_time <= 0.4f);
  const float ordinary = std::max(walking, striking);
  CHECK(to_punch <= 1.25f * ordinary);
  CHECK(to_walk <= 1.25f * ordinary);
}
