// Example-based control on real capture: a CMU walk database interprets a held-out walk of
// another subject, and a salsa database synthesizes a held-out take's follower.
#include <doctest/doctest.h>

#include "anima/bake/import.h"
#include "anima/bake/segments/build.h"
#include "anima/bake/segments/evaluate.h"
#include "anima/segments/interpret.h"
#include "../test_util.h"

using namespace anima;
namespace bs = anima::bake::segments;
namespace sg = anima::segments;

namespace {

struct Take {
  Skeleton skeleton;
  Clip clip;
};

Take load(const std::string& path, float scale, int trim) {
  auto a = bake::import_file(path, scale);
  REQUIRE_MESSAGE(a.ok(), path);
  return {a->skeleton, bs::prepare_clip(a->clips.at(0), 30.0f, trim)};
}

}  // namespace

TEST_CASE("realdata: segments interpret a held-out CMU walk close to the real one") {
  ANIMA_REQUIRE_MOTIONDATA(dir);
  std::vector<bs::WalkExample> ex;
  Skeleton skel;
  for (const char* f : {"cmu_07_01_walk", "cmu_09_12_navigate_walk_fwd_back_sideways", "cmu_06_10_dribble_90deg_left_turns"}) {
    Take t = load(dir + "/cmu/" + f + ".bvh", 0.056444f, 1);
    skel = t.skeleton;
    ex.push_back({t.clip, {}});
  }
  bs::BuildOptions o;
  o.mirror = true;
  o.max_segments = 70;
  auto db = bs::build_walk_database(skel, ex, "walk", o);
  REQUIRE(db.ok());
  CHECK(db->db.raw_instances > 70);
  CHECK(db->db.segments.size() == 70);
  const Take held = load(dir + "/cmu/cmu_02_01_walk.bvh", 0.056444f, 1);
  const auto control = bs::walk_control(held.skeleton, held.clip, o.hip_separation);
  auto coarse = sg::Interpreter::create(db->db, 10.0f, 0.2f);
  auto full = sg::Interpreter::create(db->db, 30.0f, 0.2f);
  REQUIRE(coarse.ok());
  REQUIRE(full.ok());
  auto r = sg::interpret_multirate(*coarse, *full, control, held.clip.frame_count());
  REQUIRE(r.ok());
  auto e = bs::evaluate(db->db, skel, db->clips.clips, *r, held.skeleton, held.clip);
  REQUIRE(e.ok());
  // Measured 8.4 cm (docs/segments.md); a wrong placement or stretch gives tens of centimetres.
  CHECK(e->effector_error < 0.15);
  CHECK(r->segments.size() >= 4);  // a step each 0.5-0.6 s over 2.9 s
}

TEST_CASE("realdata: segments synthesize a held-out salsa follower from its leader") {
  ANIMA_REQUIRE_MOTIONDATA(dir);
  std::vector<bs::DanceExample> ex;
  Skeleton lead, follow;
  for (const char* n : {"01", "02", "03"}) {
    Take l = load(dir + "/pairs/salsa_" + n + "_leader_cmu60.bvh", 1.4f, 0);
    Take f = load(dir + "/pairs/salsa_" + n + "_follower_cmu61.bvh", 1.4f, 0);
    lead = l.skeleton, follow = f.skeleton;
    ex.push_back({l.clip, f.clip, {}});
  }
  bs::BuildOptions o;
  o.mirror = true;
  auto db = bs::build_dance_database(lead, follow, ex, "salsa", o);
  REQUIRE(db.ok());
  const Take l = load(dir + "/pairs/salsa_04_leader_cmu60.bvh", 1.4f, 0);
  const Take f = load(dir + "/pairs/salsa_04_follower_cmu61.bvh", 1.4f, 0);
  auto coarse = sg::Interpreter::create(db->db, 7.5f, 0.15f);
  auto full = sg::Interpreter::create(db->db, 30.0f, 0.15f);
  REQUIRE(coarse.ok());
  REQUIRE(full.ok());
  auto r = sg::interpret_multirate(*coarse, *full, bs::leader_control(l.skeleton, l.clip), l.clip.frame_count());
  REQUIRE(r.ok());
  auto e = bs::evaluate(db->db, follow, db->clips.clips, *r, f.skeleton, f.clip, &l.skeleton, &l.clip);
  REQUIRE(e.ok());
  // Measured: 32 cm, 16 of 22 step kinds (docs/segments.md). The follower dances a metre from
  // the leader; an unplaced or unsynchronized follower is off by a metre or more.
  CHECK(e->effector_error < 0.45);
  CHECK(e->kinds_matched * 2 > e->kinds_total);
}
