// ControllerSwitcher::activate (switcher.h): the game starts the switcher on any of its
// controllers when it takes over from another method (clip selection standing, then a punch),
// without an inversion from the previously active controller's pose. On the default content's
// walk and punch policies (anima-bake build content).
#include <doctest/doctest.h>

#include <filesystem>
#include <vector>

#include "../../test_util.h"
#include "anima/control/switcher.h"
#include "anima/core/pack.h"

namespace fs = std::filesystem;
using namespace anima;

TEST_CASE("controller switcher: activate starts a controller with no switch, inversion or blend") {
  const fs::path packs = fs::path(test::bin_dir()).parent_path() / "packs";
  std::vector<std::vector<std::byte>> bytes;
  std::vector<control::PackPolicy> policies;
  for (const char* name : {"walk_policy.anpk", "punch_policy.anpk"}) {
    const fs::path p = packs / name;
    if (!fs::exists(p)) ANIMA_SKIP("needs " << p.string() << " (anima-bake build content)");
    bytes.push_back(read_file_bytes(p.string()).value());
  }
  for (const auto& b : bytes) {
    auto pack = Pack::open(b);
    REQUIRE(pack);
    auto pp = control::read_pack_policy(*pack);
    REQUIRE(pp);
    policies.push_back(std::move(*pp));
  }
  const control::Policy* list[] = {policies[0].policy.get(), policies[1].policy.get()};
  auto made = control::make_controller_switcher(policies[0].skeleton, list);
  REQUIRE(made);
  control::ControllerSwitcher& sw = **made;
  const size_t joints = size_t(policies[0].skeleton.joint_count());
  std::vector<Transform> pose(joints);
  RootDelta delta;
  StrikeTask strike{Action::kPunch, glm::vec3(0.1f, 1.25f, 0.55f), true};
  const HeadingTask heading{0.0f, 1.3f};
  const Task task(heading, strike);

  CHECK_FALSE(sw.activate(-1));
  CHECK_FALSE(sw.activate(2));
  // A pending request is dropped by activate: the punch controller runs, nothing switched.
  REQUIRE(sw.request(1));
  REQUIRE(sw.activate(1));
  CHECK(sw.active() == 1);
  for (int f = 0; f < 10; ++f) REQUIRE(sw.advance(1.0f / 30.0f, task, RootState{}, pose, delta));
  CHECK(sw.last_switch().switches == 0);
  CHECK(sw.last_switch().weight == 0.0f);
  CHECK(sw.controller(1).controller_status().steps == 10);
  CHECK(sw.controller(0).controller_status().steps == 0);
  // The shown pose is the punch controller's own, unblended: the same as a lone controller's.
  control::LatentController lone(policies[0].skeleton, *list[1], {});
  std::vector<Transform> lone_pose(joints);
  for (int f = 0; f < 10; ++f) REQUIRE(lone.advance(1.0f / 30.0f, task, RootState{}, lone_pose, delta));
  for (size_t j = 0; j < joints; ++j) {
    CHECK(pose[j].rotation == lone_pose[j].rotation);
    CHECK(pose[j].translation == lone_pose[j].translation);
  }
  // A switch back to the walk from here is the ordinary one (inversion, blend).
  REQUIRE(sw.request(0));
  REQUIRE(sw.advance(1.0f / 30.0f, task, RootState{}, pose, delta));
  CHECK(sw.active() == 0);
  CHECK(sw.last_switch().switches == 1);
  CHECK(sw.last_switch().from == 1);
  CHECK(sw.last_switch().weight > 0.0f);
}
