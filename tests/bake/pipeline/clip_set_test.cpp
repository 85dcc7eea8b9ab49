// bake_clip_set(): selection, resampling and mirroring of a character pack's clips.
#include "anima/bake/clip_set.h"

#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "anima/bake/pack_writer.h"
#include "anima/core/clip.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "anima/core/skeleton.h"

using anima::Clip;
using anima::Skeleton;
using anima::Transform;
using anima::bake::ClipSetOptions;

namespace {

Skeleton make_skeleton() {
  std::vector<Transform> rest(3);
  rest[1].translation = {0.1f, -0.1f, 0.0f};
  rest[2].translation = {-0.1f, -0.1f, 0.0f};
  auto s = Skeleton::create({"Hips", "LeftLeg", "RightLeg"}, {-1, 0, 0}, rest);
  REQUIRE_MESSAGE(s.ok(), s.error().message);
  return *s;
}

// A 1 s clip at 30 Hz whose left leg swings forward (about +X) while the right one stays.
Clip make_swing(const Skeleton& skel, const std::string& name) {
  const int frames = 31;
  std::vector<Transform> f;
  for (int i = 0; i < frames; ++i) {
    for (int j = 0; j < 3; ++j) {
      Transform t = skel.rest_pose()[j];
      if (j == 1)
        t.rotation = glm::angleAxis(0.5f * i / (frames - 1.0f),
                                    glm::vec3(1, 0, 0.3f) / glm::length(glm::vec3(1, 0, 0.3f)));
      if (j == 0) t.translation = {0.02f * i, 0.9f, 0.0f};
      f.push_back(t);
    }
  }
  auto c = Clip::create(name, 30.0f, 3, f);
  REQUIRE_MESSAGE(c.ok(), c.error().message);
  return *c;
}

std::vector<std::byte> character_pack() {
  const Skeleton skel = make_skeleton();
  anima::bake::PackWriter w;
  REQUIRE(w.add_skeleton("hero", skel).ok());
  anima::ClipSet set;
  set.name = "hero";
  set.skeleton = "hero";
  set.clips = {anima::clip_from_rest_pose(skel, "idle", 10, 30.0f), make_swing(skel, "walk")};
  REQUIRE(w.add_clip_set(set).ok());
  return w.bytes();
}

anima::ClipSet baked(const ClipSetOptions& o, anima::Skeleton* skel_out = nullptr) {
  const auto in = character_pack();
  auto out = anima::bake::bake_clip_set(in, "hero.anpk", o);
  REQUIRE_MESSAGE(out.ok(), out.error().message);
  auto pack = anima::Pack::open(*out);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto skel = anima::read_skeleton(*pack, "hero");
  REQUIRE_MESSAGE(skel.ok(), skel.error().message);
  if (skel_out) *skel_out = *skel;
  CHECK(pack->find_all(anima::kSectionClipSet).size() == 1);
  auto set = anima::read_clip_set(*pack, o.name);
  REQUIRE_MESSAGE(set.ok(), set.error().message);
  CHECK(set->skeleton == "hero");
  return *set;
}

std::vector<std::string> names(const anima::ClipSet& s) {
  std::vector<std::string> n;
  for (const Clip& c : s.clips) n.push_back(c.name());
  return n;
}

}  // namespace

TEST_CASE("clip set: keeps every clip by default, in pack order") {
  ClipSetOptions o;
  o.name = "all";
  const auto set = baked(o);
  CHECK(set.name == "all");
  CHECK(names(set) == std::vector<std::string>{"idle", "walk"});
  CHECK(set.clips[1].frame_count() == 31);
}

TEST_CASE("clip set: selects in the order asked, resamples and mirrors") {
  ClipSetOptions o;
  o.name = "loco";
  o.clips = {"walk", "idle"};
  o.rate = 60.0f;
  o.mirror = true;
  Skeleton skel;
  const auto set = baked(o, &skel);
  REQUIRE(names(set) == std::vector<std::string>{"walk", "idle", "walk_mirror", "idle_mirror"});
  const Clip& walk = set.clips[0];
  CHECK(walk.frame_count() == 61);
  CHECK(walk.sample_rate() == doctest::Approx(60.0f));
  CHECK(walk.duration() == doctest::Approx(1.0f));
  // Frame 2 at 60 Hz is source frame 1 at 30 Hz: the swing angle there is 0.5 / 30.
  const glm::quat q = walk.frame(2)[1].rotation;
  CHECK(2.0f * std::acos(std::min(1.0f, std::abs(q.w))) ==
        doctest::Approx(0.5f / 30.0f).epsilon(1e-3));

  // The mirror image: the right leg does what the left leg did, reflected across x = 0.
  const Clip& mirror = set.clips[2];
  REQUIRE(mirror.frame_count() == 61);
  for (int f : {0, 30, 60}) {
    const Transform& left = walk.frame(f)[1];
    const Transform& right_m = mirror.frame(f)[2];
    CHECK(right_m.translation.x == doctest::Approx(-left.translation.x));
    CHECK(right_m.translation.y == doctest::Approx(left.translation.y));
    CHECK(right_m.rotation.x == doctest::Approx(left.rotation.x));
    CHECK(right_m.rotation.y == doctest::Approx(-left.rotation.y));
    CHECK(right_m.rotation.z == doctest::Approx(-left.rotation.z));
    CHECK(right_m.rotation.w == doctest::Approx(left.rotation.w));
    CHECK(mirror.frame(f)[0].translation.x == doctest::Approx(-walk.frame(f)[0].translation.x));
  }
}

TEST_CASE("clip set: bad requests name the input and what was wrong") {
  const auto in = character_pack();
  auto error = [&](const ClipSetOptions& o) {
    auto r = anima::bake::bake_clip_set(in, "hero.anpk", o);
    REQUIRE(!r.ok());
    return r.error().message;
  };
  ClipSetOptions o;
  o.name = "set";
  o.clips = {"walk", "ghost"};
  CHECK(error(o) == "hero.anpk: no clip 'ghost' for skeleton 'hero' (has idle, walk)");
  o.clips = {"walk", "walk"};
  CHECK(error(o) == "hero.anpk: clip 'walk' asked for twice");
  o.clips = {};
  o.name = "";
  CHECK(error(o) == "hero.anpk: clip set needs a name");

  std::vector<std::byte> garbage(100, std::byte{7});
  o.name = "set";
  auto r = anima::bake::bake_clip_set(garbage, "junk.anpk", o);
  REQUIRE(!r.ok());
  CHECK(r.error().message.rfind("junk.anpk: ", 0) == 0);

  anima::bake::PackWriter no_skel;
  REQUIRE(no_skel.add_section(anima::fourcc("TEST"), 1, "x", std::vector<std::byte>(16)).ok());
  r = anima::bake::bake_clip_set(no_skel.bytes(), "empty.anpk", o);
  REQUIRE(!r.ok());
  CHECK(r.error().message == "empty.anpk: no SKEL section (expected a character pack)");
}

TEST_CASE("clip set: a mirrored name that collides is refused") {
  const Skeleton skel = make_skeleton();
  anima::bake::PackWriter w;
  REQUIRE(w.add_skeleton("hero", skel).ok());
  anima::ClipSet set;
  set.name = "hero";
  set.skeleton = "hero";
  set.clips = {make_swing(skel, "walk"), make_swing(skel, "walk_mirror")};
  REQUIRE(w.add_clip_set(set).ok());
  ClipSetOptions o;
  o.name = "set";
  o.mirror = true;
  auto r = anima::bake::bake_clip_set(w.bytes(), "hero.anpk", o);
  REQUIRE(!r.ok());
  CHECK(r.error().message == "hero.anpk: mirrored clip name 'walk_mirror' is already taken");
}
