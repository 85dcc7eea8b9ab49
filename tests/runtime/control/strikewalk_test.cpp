// A strike started by a ControllerSwitcher switch from walking lands about as fast as one started
// from the strike model's own standing state (switcher.h). On the default content's walk_policy,
// punch_policy and kick_policy (anima-bake build content): walk N frames at 60 Hz, switch to the
// strike controller with a target in reach, and measure the time until the striking joint is near
// the target, the pose variance and the latent state's distance from the strike model's data
// over the first steps.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "../../alloc_counter.h"
#include "../../test_util.h"
#include "anima/character/character.h"
#include "anima/control/switcher.h"
#include "anima/core/pack.h"

namespace fs = std::filesystem;
using namespace anima;

namespace {

struct Content {
  std::vector<std::vector<std::byte>> bytes;
  std::vector<control::PackPolicy> policies;  // walk, punch, kick
  CharacterModel model;
};

const Content* content(std::string& why) {
  static Content* c = nullptr;
  if (c) return c;
  const fs::path packs = fs::path(test::bin_dir()).parent_path() / "packs";
  for (const char* name : {"humanoid.anpk", "walk_policy.anpk", "punch_policy.anpk", "kick_policy.anpk"}) {
    if (!fs::exists(packs / name)) {
      why = "needs " + (packs / name).string() + " (anima-bake build content)";
      return nullptr;
    }
  }
  auto* n = new Content;
  for (const char* name : {"humanoid.anpk", "walk_policy.anpk", "punch_policy.anpk", "kick_policy.anpk"}) {
    n->bytes.push_back(read_file_bytes((packs / name).string()).value());
  }
  auto hp = Pack::open(n->bytes[0]);
  REQUIRE(hp);
  n->model = std::move(CharacterModel::from_pack(*hp).value());
  for (size_t i = 1; i < n->bytes.size(); ++i) {
    auto pack = Pack::open(n->bytes[i]);
    REQUIRE(pack);
    n->policies.push_back(std::move(control::read_pack_policy(*pack).value()));
  }
  c = n;
  return c;
}

// Distance (latent units) from x to the nearest training point of `m`.
float data_distance(const latent::LatentModel& m, std::span<const float> x) {
  const int q = m.latent_dim();
  double best = 1e30;
  for (int f = 0; f < m.frame_count(); ++f) {
    double d = 0;
    for (int c = 0; c < q; ++c) {
      const double e = double(x[size_t(c)]) - m.desc().x[size_t(f * q + c)];
      d += e * e;
    }
    best = std::min(best, d);
  }
  return float(std::sqrt(best));
}

struct StrikeRun {
  float reach_time = -1.0f;   // s after the switch until the joint is within `reach` (-1: never)
  float closest = 1e9f;       // m, 3-D, over the whole run
  float variance = 0.0f;      // mean pose variance s²(x) over the first 10 latent steps
  float distance = 0.0f;      // mean latent distance from the strike model's data, same steps
  float root_speed = 0.0f;    // m/s, mean over the first 0.5 s after the switch
  float start_distance = 0.0f;  // latent distance right after the switch
  float horizontal = 1e9f;      // m, closest horizontal distance (the game's hit rule)
  control::SwitchInfo info;     // the switch (after walking)
  long switch_allocations = -1;  // heap allocations of the switch frame
};

// walk_frames of walking at 1.3 m/s at 60 Hz (0: none, the strike controller starts from its
// own start state by activate), then `strike` (1 punch, 2 kick) at `local` (x, z in the root
// frame at the switch; y height) for `seconds`.
StrikeRun strike_after(const Content& c, int walk_frames, int strike, glm::vec3 local, float reach,
                       float seconds = 2.5f, bool entry = true) {
  const control::Policy* list[] = {c.policies[0].policy.get(), c.policies[1].policy.get(),
                                   c.policies[2].policy.get()};
  control::SwitcherParams sp;
  if (!entry) sp.strike_entry = false;  // else the default
  auto made = control::make_controller_switcher(c.model.skeleton(), list, sp);
  REQUIRE(made);
  control::ControllerSwitcher* sw = made->get();
  Character ch(c.model, std::move(*made));
  const float dt = 1.0f / 60.0f;
  const HeadingTask walk{0.0f, 1.3f};  // a Task holds its parts by address
  for (int f = 0; f < walk_frames; ++f) REQUIRE(ch.update(dt, Task(walk)));
  if (walk_frames == 0) REQUIRE(sw->activate(strike));
  else REQUIRE(sw->request(strike));
  const float s = std::sin(ch.yaw()), co = std::cos(ch.yaw());
  const glm::vec3 target(ch.position().x + local.x * co + local.z * s, local.y,
                         ch.position().y - local.x * s + local.z * co);
  const HeadingTask stand{ch.yaw(), 0.0f};
  const StrikeTask aim{strike == 1 ? Action::kPunch : Action::kKick, target, true};
  const Task task(stand, aim);
  const int joint = list[strike]->desc().strike_chain.back();
  const latent::LatentModel& m = list[strike]->model();
  StrikeRun r;
  const glm::vec2 p0 = ch.position();
  int steps_seen = 0, last_steps = -1;
  for (int f = 0; f < int(seconds / dt); ++f) {
    const long before = test::allocation_count();
    REQUIRE(ch.update(dt, task));
    if (f == 0) r.switch_allocations = test::allocation_count() - before, r.info = sw->last_switch();
    const glm::vec3 pm(ch.model_matrices()[size_t(joint)][3]);
    const glm::vec3 w(ch.position().x + pm.x * std::cos(ch.yaw()) + pm.z * std::sin(ch.yaw()), pm.y,
                      ch.position().y - pm.x * std::sin(ch.yaw()) + pm.z * std::cos(ch.yaw()));
    const float d = glm::length(w - target);
    r.closest = std::min(r.closest, d);
    r.horizontal = std::min(r.horizontal, glm::length(glm::vec2(w.x - target.x, w.z - target.z)));
    if (r.reach_time < 0.0f && d <= reach) r.reach_time = float(f + 1) * dt;
    if (f == 29) r.root_speed = glm::length(ch.position() - p0) / 0.5f;
    const control::ControllerStatus& st = sw->controller(strike).controller_status();
    if (f == 0) r.start_distance = data_distance(m, std::span<const float>(st.x, size_t(m.latent_dim())));
    if (st.steps != last_steps && steps_seen < 10) {
      last_steps = st.steps;
      ++steps_seen;
      r.variance += st.pose_variance / 10.0f;
      r.distance += data_distance(m, std::span<const float>(st.x, size_t(m.latent_dim()))) / 10.0f;
    }
  }
  return r;
}

}  // namespace

// The game's strike render test's target: 0.62 m away, 11 degrees to the right, 1.25 m up.
const glm::vec3 kTarget(0.62f * std::sin(-0.19f), 1.25f, 0.62f * std::cos(-0.19f));

TEST_CASE("controller switcher: a punch switched to from walking lands as fast as from standing") {
  std::string why;
  const Content* c = content(why);
  if (!c) ANIMA_SKIP(why);
  REQUIRE(test::allocation_counter_works());
  const StrikeRun standing = strike_after(*c, 0, 1, kTarget, 0.25f);
  MESSAGE("punch from standing: reach " << standing.reach_time << " s, closest " << standing.closest
                                        << " m, pose variance " << standing.variance << ", data distance "
                                        << standing.distance << ", root " << standing.root_speed << " m/s");
  REQUIRE(standing.reach_time > 0.0f);
  // Walking for 1, 1.5 and 2 s ends at different phases of the stride.
  for (int walk : {60, 90, 120}) {
    const StrikeRun inverted = strike_after(*c, walk, 1, kTarget, 0.25f, 2.5f, false);
    const StrikeRun r = strike_after(*c, walk, 1, kTarget, 0.25f);
    for (const auto& [name, run] : {std::pair{std::string("latent inversion"), &inverted}, std::pair{std::string("strike entry"), &r}}) {
      MESSAGE("punch after " << walk << " walk frames, " << name << " (frame " << run->info.start_frame
                             << "): reach " << run->reach_time << " s, closest " << run->closest
                             << " m, pose variance " << run->variance << ", data distance " << run->distance
                             << " (first step " << run->start_distance << "), root " << run->root_speed << " m/s");
    }
    CHECK(r.info.switches == 1);
    CHECK(r.info.strike_entry);
    CHECK_FALSE(inverted.info.strike_entry);
    CHECK(r.switch_allocations == 0);
    // The inversion of the walking pose took 0.75-1.25 s; from standing it takes 0.23 s.
    CHECK(r.reach_time > 0.0f);
    CHECK(r.reach_time <= std::max(0.4f, standing.reach_time + 0.1f));
    CHECK(r.closest <= standing.closest + 0.05f);
    // The switch does not carry the walk's speed into the strike.
    CHECK(r.root_speed < 0.2f);
  }
}

TEST_CASE("controller switcher: a kick switched to from walking") {
  std::string why;
  const Content* c = content(why);
  if (!c) ANIMA_SKIP(why);
  // 1.25 m up (the game's disc) and 0.6 m up.
  for (const float height : {1.25f, 0.6f}) {
    const glm::vec3 target(kTarget.x, height, kTarget.z);
    const StrikeRun standing = strike_after(*c, 0, 2, target, 0.25f);
    MESSAGE("kick at " << height << " m from standing: reach " << standing.reach_time << " s, closest "
                       << standing.closest << " m (horizontal " << standing.horizontal << " m)");
    for (int walk : {60, 90, 120}) {
      const StrikeRun r = strike_after(*c, walk, 2, target, 0.25f);
      MESSAGE("kick at " << height << " m after " << walk << " walk frames (frame " << r.info.start_frame
                         << "): reach " << r.reach_time << " s, closest " << r.closest << " m (horizontal "
                         << r.horizontal << " m), pose variance " << r.variance << ", data distance "
                         << r.distance);
      CHECK(r.info.strike_entry);
      // No worse than from standing: the entry is the kick model's best frame for the target.
      CHECK(r.closest <= standing.closest + 0.05f);
    }
  }
}
