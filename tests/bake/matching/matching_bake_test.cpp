// Bake side of motion matching: the MTCH encoder (golden file, round trip), the feature database
// built from the authored clips, and the match-db / match-rollout commands' errors.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "../../runtime/matching/match_sample.h"
#include "../../test_util.h"
#include "../pack/sample_content.h"
#include "anima/bake/matching/database.h"
#include "anima/bake/matching/rollout.h"
#include "anima/bake/pack_writer.h"
#include "anima/character/character_model.h"
#include "anima/registry/registry.h"

using namespace anima;
using namespace anima::matching;

namespace {

std::vector<std::byte> golden_pack() {
  bake::PackWriter w;
  REQUIRE(w.add_skeleton("mannequin", test::sample_skeleton()).ok());
  REQUIRE(w.add_clip_set(test::sample_clip_set()).ok());
  REQUIRE(bake::matching::add_match_database(w, "mannequin", test::sample_match_desc()).ok());
  return w.bytes();
}

CharacterModel humanoid(const std::filesystem::path& dir) {
  const auto r = test::run_bake("author humanoid -o " + (dir / "h.anpk").string(), dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  auto buf = PackBuffer::read_file((dir / "h.anpk").string());
  REQUIRE(buf.ok());
  auto pack = buf->open();
  REQUIRE(pack.ok());
  auto model = CharacterModel::from_pack(*pack);
  REQUIRE(model.ok());
  return std::move(*model);
}

}  // namespace

TEST_CASE("match bake: the writer reproduces the golden MTCH v1 pack byte for byte") {
  const auto path =
      std::filesystem::path(test::source_dir()) / "tests/golden/pack_v1_mtch_v1.anpk.hex";
  const auto bytes = golden_pack();
  if (std::getenv("ANIMA_UPDATE_GOLDEN")) {
    test::write_text(path, test::to_hex_lines(bytes));
    MESSAGE("wrote " << path.string());
    return;
  }
  std::vector<std::byte> stored;
  REQUIRE_MESSAGE(test::read_hex_file(path, stored), path.string() << ": missing or not hex");
  CHECK_MESSAGE(stored == bytes, "MTCH v1 bytes changed: a format change needs a new version");
  // And it round-trips through the runtime reader.
  auto pack = Pack::open(bytes, &default_section_registry());
  REQUIRE(pack.ok());
  auto db = read_match_database(*pack);
  REQUIRE(db.ok());
  CHECK(db->desc().features == test::sample_match_desc().features);
}

TEST_CASE("match bake: the writer refuses what the runtime would refuse; validation checks clips") {
  bake::PackWriter w;
  auto d = test::sample_match_desc();
  d.scale[0] = -1.0f;
  CHECK_FALSE(bake::matching::add_match_database(w, "x", d).ok());
  d = test::sample_match_desc();
  d.ranges[0].clip = std::string(300, 'a');
  CHECK_FALSE(bake::matching::add_match_database(w, "x", d).ok());
  // A database naming a clip the pack's clip set lacks fails the registry's validation.
  d = test::sample_match_desc();
  d.ranges[0].clip = "swim";
  bake::PackWriter v;
  REQUIRE(v.add_skeleton("mannequin", test::sample_skeleton()).ok());
  REQUIRE(v.add_clip_set(test::sample_clip_set()).ok());
  REQUIRE(bake::matching::add_match_database(v, "m", d).ok());
  const auto bytes = v.bytes();
  auto pack = Pack::open(bytes, &default_section_registry());
  REQUIRE_FALSE(pack.ok());
  CHECK_MESSAGE(
      pack.error().message.find("clip 'swim' is not in clip set 'moves'") != std::string::npos,
      pack.error().message);
}

TEST_CASE("match bake: features of the authored walk and turns") {
  const auto dir = test::scratch_dir("matching_bake");
  const CharacterModel model = humanoid(dir);
  std::vector<Clip> clips;
  for (const char* n : {"walk", "walk_turn_left_gentle", "idle"}) {
    clips.push_back(model.clips()[static_cast<size_t>(model.find_clip(n))]);
  }
  auto desc = bake::matching::build_match_database(model.skeleton(), "humanoid", "humanoid", clips);
  REQUIRE_MESSAGE(desc.ok(), desc.error().message);
  auto db = MatchDatabase::create(*desc);
  REQUIRE(db.ok());
  // Looping clips contribute every frame but the repeated last one.
  CHECK(db->entry_count() == 66 + 66 + 180);
  // Raw features back from the stored ones.
  auto raw = [&](int e, int k) {
    const size_t b = k < 6 ? 0 : k < 12 ? 1 : k < 15 ? 2 : k < 21 ? 3 : 4;
    return db->features(e)[static_cast<size_t>(k)] / desc->weights[b] *
               desc->scale[static_cast<size_t>(k)] +
           desc->mean[static_cast<size_t>(k)];
  };
  // Straight walk at 1.3 m/s: 1 s ahead lies 1.3 m forward, facing forward; the hip moves forward.
  for (int e : {0, 20, 50}) {
    CHECK(raw(e, 20) == doctest::Approx(2.86f / 2.2f).epsilon(0.03));  // z at 1 s
    CHECK(std::abs(raw(e, 19)) < 0.02f);                               // x at 1 s
    CHECK(raw(e, 26) == doctest::Approx(1.0f).epsilon(0.01));          // cos of facing at 1 s
    CHECK(raw(e, 14) > 0.8f);                                          // hip forward velocity
  }
  // The gentle left turn (88 degrees in 2.2 s) faces left (+x) 1 s ahead: about 40 degrees.
  const int turn = db->range_start(1) + 10;
  CHECK(std::asin(raw(turn, 25)) == doctest::Approx(88.0f / 2.2f * 3.14159f / 180.0f).epsilon(0.1));
  // Each foot is planted for part of the walk and swings for the rest; idle stands on both.
  int left = 0, right = 0;
  for (int e = 0; e < 66; ++e) {
    left += (db->contacts(e) & kContactLeft) != 0;
    right += (db->contacts(e) & kContactRight) != 0;
  }
  CHECK(left > 15);
  CHECK(left < 50);
  CHECK(right > 15);
  CHECK(right < 50);
  CHECK(db->contacts(db->range_start(2) + 30) == (kContactLeft | kContactRight));
  // Refusals.
  bake::matching::MatchBuildOptions o;
  o.left_foot = "Paw";
  auto bad =
      bake::matching::build_match_database(model.skeleton(), "humanoid", "humanoid", clips, o);
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message.find("no joint 'Paw'") != std::string::npos);
  std::vector<Clip> mixed = {clips[0], clip_resample(clips[1], 60.0f)};
  bad = bake::matching::build_match_database(model.skeleton(), "humanoid", "humanoid", mixed);
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message.find("resample them to one rate") != std::string::npos);
  CHECK_FALSE(bake::matching::build_match_database(model.skeleton(), "h", "h", {}).ok());
}

TEST_CASE("match bake: heading scripts parse, and bad ones are refused with the line") {
  auto s = bake::matching::parse_heading_script("t,heading\n0,0\n2.5,1.5\n\n4,-3\n", "s.csv");
  REQUIRE(s.ok());
  REQUIRE(s->size() == 3);
  CHECK((*s)[1].t == 2.5f);
  CHECK((*s)[2].heading == -3.0f);
  auto e = bake::matching::parse_heading_script("t,heading\n0,0\n1,abc\n", "s.csv");
  REQUIRE_FALSE(e.ok());
  CHECK(e.error().message == "s.csv:3: expected 't,heading' (seconds, radians)");
  e = bake::matching::parse_heading_script("t,heading\n2,0\n1,0\n", "s.csv");
  REQUIRE_FALSE(e.ok());
  CHECK(e.error().message.find("s.csv:3: times") == 0);
  CHECK_FALSE(bake::matching::parse_heading_script("t,heading\n", "s.csv").ok());
  CHECK_FALSE(bake::matching::parse_heading_script("t,heading\nnan,0\n", "s.csv").ok());
  const auto r = bake::matching::random_heading_script(5, 30.0f);
  CHECK(r.size() >= 8);
  CHECK(r == bake::matching::random_heading_script(5, 30.0f));
  auto back = bake::matching::parse_heading_script(bake::matching::heading_script_csv(r), "x");
  REQUIRE(back.ok());
  CHECK(back->size() == r.size());
}

TEST_CASE("match bake: match-db and match-rollout end to end, errors leave nothing behind") {
  const auto dir = test::scratch_dir("matching_cli");
  const std::string in = (dir / "h.anpk").string(), out = (dir / "hm.anpk").string();
  REQUIRE(test::run_bake("author humanoid -o " + in +
                             " --role idle=idle --role walk=walk --role "
                             "walk_turn_left_gentle=walk_turn_left_gentle"
                             " --role walk_turn_right_gentle=walk_turn_right_gentle --role run=run "
                             "--role kick=kick",
                         dir)
              .status == 0);
  // Default clips: the idle, walk* and run* roles (not kick).
  auto r = test::run_bake("match-db " + in + " -o " + out, dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find("from 5 clips") != std::string::npos);
  r = test::run_bake("dump " + out, dir);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("motion-matching database for skeleton 'humanoid'") != std::string::npos);
  CHECK(r.out.find("range kick") == std::string::npos);
  // A rollout against a script, exported.
  test::write_text(dir / "t.csv", "t,heading\n0,0\n3,1.5708\n6,-1.5708\n");
  r = test::run_bake("match-rollout " + out + " --tasks " + (dir / "t.csv").string() +
                         " --steps 270 --export " + (dir / "r.glb").string(),
                     dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find("reached within 10 deg 2 of 2 changes") != std::string::npos);
  CHECK(std::filesystem::file_size(dir / "r.glb") > 1000);
  // The task reward (the latent evaluation's): near its maximum when the travel follows the
  // heading, near zero when the character stands (idle: the root does not move, error pi).
  auto reward = [](const std::string& out) {
    const size_t at = out.find("task reward ");
    return at == std::string::npos ? -1.0 : std::atof(out.c_str() + at + 12);
  };
  CHECK(r.out.find("over 269 steps") != std::string::npos);
  CHECK(reward(r.out) > 0.6 * 269);  // 197.7: about 1 s of error after each 90 degree turn
  CHECK(reward(r.out) <= 269.0);
  r = test::run_bake("match-rollout " + out + " --tasks " + (dir / "t.csv").string() +
                         " --steps 270 --speed 0",
                     dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(reward(r.out) >= 0.0);
  CHECK(reward(r.out) < 0.1 * 269);
  // --all-clips indexes every clip (kick too); --quiet prints nothing.
  const std::string all = (dir / "all.anpk").string();
  r = test::run_bake("match-db " + in + " -o " + all + " --all-clips --quiet", dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.empty());
  r = test::run_bake("dump " + all, dir);
  CHECK(r.out.find("range kick") != std::string::npos);
  r = test::run_bake("match-db " + in + " -o " + (dir / "none.anpk").string() + " --all-clips --clips walk", dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("either --clips or --all-clips") != std::string::npos);
  // The latent controller through the same harness (the golden tiny policy pack).
  {
    std::vector<std::byte> bytes;
    REQUIRE(test::read_hex_file(std::filesystem::path(test::source_dir()) / "tests" / "golden" /
                                    "pack_v1_plcy_v1.anpk.hex",
                                bytes));
    const auto policy = dir / "tiny_policy.anpk";
    test::write_text(policy, std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    r = test::run_bake("match-rollout " + policy.string() + " --method latent --steps 60 --tasks " +
                           (dir / "t.csv").string() + " --export " + (dir / "l.glb").string(),
                       dir);
    REQUIRE_MESSAGE(r.status == 0, r.err);
    CHECK(r.out.find("latent, 60 frames") != std::string::npos);
    CHECK(reward(r.out) >= 0.0);
    CHECK(reward(r.out) <= 59.0);
    CHECK(std::filesystem::file_size(dir / "l.glb") > 500);
    r = test::run_bake("match-rollout " + policy.string() + " --method latent --start-sample 100000",
                       dir);
    CHECK(r.status == 1);
    CHECK(r.err.find("--start-sample") != std::string::npos);
    r = test::run_bake("match-rollout " + out + " --method latent", dir);  // no PLCY section
    CHECK(r.status == 1);
    CHECK(r.err.find("anima-bake match-rollout: ") == 0);
  }
  // Errors: one line, non-zero, no output written.
  const std::string none = (dir / "none.anpk").string();
  r = test::run_bake("match-db " + in + " -o " + none + " --clips walk,swim", dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("anima-bake match-db: ") == 0);
  CHECK(r.err.find("no clip 'swim'") != std::string::npos);
  r = test::run_bake("match-db " + in + " -o " + none + " --weights 1,2", dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("--weights") != std::string::npos);
  r = test::run_bake("match-db " + in + " -o " + none + " --left-foot Paw", dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("no joint 'Paw'") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(none));
  r = test::run_bake("match-rollout " + in, dir);  // no MTCH section
  CHECK(r.status == 1);
  CHECK(r.err.find("no MTCH section") != std::string::npos);
  test::write_text(dir / "bad.csv", "t,heading\n0,zero\n");
  r = test::run_bake("match-rollout " + out + " --tasks " + (dir / "bad.csv").string() +
                         " --export " + (dir / "x.glb").string(),
                     dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("bad.csv:2:") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "x.glb"));
  // A truncated pack.
  test::write_text(dir / "cut.anpk", test::read_text(out).substr(0, 2000));
  r = test::run_bake("match-rollout " + (dir / "cut.anpk").string(), dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("anima-bake match-rollout: ") == 0);
}
