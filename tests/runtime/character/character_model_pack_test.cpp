// CharacterModel::from_pack on real packs: the checked-in golden v1 pack (tests/golden/README.md),
// packs assembled here from its section payloads (so a section can be left out, duplicated under
// another name or damaged, with valid hashes), and the default content build/packs/humanoid.anpk
// when it has been baked (skipped otherwise).
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "../core/pack_test_util.h"
#include "anima/character/character.h"
#include "anima/character/character_model.h"
#include "anima/core/sections.h"

namespace anima::test {
namespace {

struct RawSection {
  uint32_t tag = 0;
  uint16_t version = 1;
  std::string name;
  std::vector<std::byte> data;
};

RawSection copy_section(const PackSection& s) {
  return {s.tag, s.version, s.name, std::vector<std::byte>(s.data.begin(), s.data.end())};
}

size_t align16(size_t n) { return (n + 15) & ~size_t(15); }

// A valid format-1 pack of these sections, laid out as docs/pack-format.md describes.
std::vector<std::byte> assemble(const std::vector<RawSection>& sections) {
  size_t at = align16(pack_format::kHeaderSize + sections.size() * pack_format::kSectionEntrySize);
  std::vector<size_t> offsets;
  for (const RawSection& s : sections) {
    offsets.push_back(at);
    at = align16(at + s.data.size());
  }
  std::vector<std::byte> b(at, std::byte{0});
  std::memcpy(b.data(), pack_format::kMagic, 4);
  le_store(b.data() + 4, 2, pack_format::kVersion);
  le_store(b.data() + 6, 1, pack_format::kLittleEndian);
  le_store(b.data() + 8, 4, sections.size());
  for (size_t i = 0; i < sections.size(); ++i) {
    const RawSection& s = sections[i];
    std::byte* e = b.data() + entry_at(i);
    le_store(e, 4, s.tag);
    le_store(e + 4, 2, s.version);
    le_store(e + 8, 8, offsets[i]);
    le_store(e + 16, 8, s.data.size());
    REQUIRE(s.name.size() <= pack_format::kMaxSectionName);
    std::memcpy(e + 32, s.name.data(), s.name.size());
    if (!s.data.empty()) std::memcpy(b.data() + offsets[i], s.data.data(), s.data.size());
  }
  reseal_pack(b);  // total size, section hashes, file hash
  return b;
}

// The golden pack's SKEL 'mannequin' and CLIP 'moves' payloads.
struct GoldenParts {
  RawSection skel, clips;
};

GoldenParts golden_parts() {
  static const std::vector<std::byte> bytes = golden_bytes("pack_v1.anpk");
  auto pack = Pack::open(bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  const PackSection* skel = pack->find(kSectionSkeleton, "mannequin");
  const PackSection* clips = pack->find(kSectionClipSet, "moves");
  REQUIRE(skel != nullptr);
  REQUIRE(clips != nullptr);
  return {copy_section(*skel), copy_section(*clips)};
}

std::string from_pack_error(const std::vector<std::byte>& bytes, std::string_view skeleton = {}) {
  auto pack = Pack::open(bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto model = CharacterModel::from_pack(*pack, skeleton);
  return model.ok() ? std::string() : model.error().message;
}

}  // namespace

TEST_CASE("CharacterModel::from_pack reads the golden pack's skeleton, clips and clip lookups") {
  const auto bytes = golden_bytes("pack_v1.anpk");
  auto pack = Pack::open(bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto model = CharacterModel::from_pack(*pack);
  REQUIRE_MESSAGE(model.ok(), model.error().message);
  CHECK(model->name() == "mannequin");
  CHECK(model->skeleton().joint_count() == 7);
  CHECK(model->skeleton().names()[3] == "LeftArm");
  REQUIRE(model->clips().size() == 3);
  CHECK(model->clips()[0].name() == "walk");
  CHECK(model->clips()[1].name() == "idle");
  CHECK(model->clips()[2].name() == "turn_loop");

  // Lookups by name and by role; names are exact.
  CHECK(model->find_clip("walk") == 0);
  CHECK(model->find_clip("idle") == 1);
  CHECK(model->find_clip("turn_loop") == 2);
  CHECK(model->find_clip("Walk") == -1);
  CHECK(model->find_clip("") == -1);
  // This pack has no ROLE section: no clip has a role, whatever its name.
  for (size_t r = 0; r < kRoleNames.size(); ++r) CHECK(model->clip_for(static_cast<ClipRole>(r)) == -1);

  // Per-clip statistics come from each clip's own root track: walk ends 1 m ahead of where it
  // starts after 4 frames at 30 Hz; idle has no root motion; turn_loop turns.
  CHECK(model->stats(0).duration == doctest::Approx(4.0f / 30.0f));
  CHECK(model->stats(0).speed >= doctest::Approx(1.0f / (4.0f / 30.0f)));
  CHECK(model->stats(1).duration == doctest::Approx(3.0f / 24.0f));
  CHECK(model->stats(1).speed == 0.0f);
  CHECK(model->stats(1).turn_rate == 0.0f);
  CHECK(model->stats(2).turn_rate != 0.0f);
  auto set = read_clip_set(*pack, "moves");
  REQUIRE(set.ok());
  for (int i = 0; i < 3; ++i) {
    const ClipStats s = clip_stats(set->clips[size_t(i)]);
    CHECK(model->stats(i).speed == s.speed);
    CHECK(model->stats(i).turn_rate == s.turn_rate);
  }

  // The named skeleton gives the same model; a character built from it animates: idle first.
  auto named = CharacterModel::from_pack(*pack, "mannequin");
  REQUIRE_MESSAGE(named.ok(), named.error().message);
  CHECK(named->clips().size() == 3);
  Character c(*model);
  CHECK(c.update(1.0f / 60.0f, Steering{}).ok());
  CHECK(c.method().status().clip == 0);  // no idle role: clip selection stands in clip 0
  CHECK(c.model_matrices().size() == 7);
}

TEST_CASE("CharacterModel::from_pack binds the roles of the ROLE section naming its clip set") {
  const auto bytes = golden_bytes("pack_v1_role_v1.anpk");
  auto pack = Pack::open(bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto model = CharacterModel::from_pack(*pack);
  REQUIRE_MESSAGE(model.ok(), model.error().message);
  // ROLE 'moves': idle -> idle, walk -> walk, walk_turn_left_gentle -> turn_loop, run -> walk.
  CHECK(model->clip_for(ClipRole::kIdle) == 1);
  CHECK(model->clip_for(ClipRole::kWalk) == 0);
  CHECK(model->clip_for(ClipRole::kWalkTurnLeftGentle) == 2);
  CHECK(model->clip_for(ClipRole::kRun) == 0);
  CHECK(model->clip_for(ClipRole::kJump) == -1);
  Character c(*model);
  CHECK(c.update(1.0f / 60.0f, Steering{}).ok());
  CHECK(c.method().status().clip == 1);  // stands in the idle role's clip
}

TEST_CASE("CharacterModel::create refuses unknown, doubly bound and dangling roles") {
  const auto bytes = golden_bytes("pack_v1.anpk");
  auto pack = Pack::open(bytes);
  REQUIRE(pack.ok());
  auto skeleton = read_skeleton(*pack);
  auto clips = read_clip_set(*pack);
  REQUIRE(skeleton.ok());
  REQUIRE(clips.ok());
  const auto make = [&](std::vector<ClipRoleEntry> roles) {
    auto m = CharacterModel::create("m", *skeleton, clips->clips, roles);
    return m.ok() ? std::string() : m.error().message;
  };
  CHECK(make({{"walk", "walk"}, {"idle", "idle"}}) == "");
  CHECK(make({{"stroll", "walk"}}) == "character 'm': unknown clip role 'stroll'");
  CHECK(make({{"walk", "walk"}, {"walk", "idle"}}) == "character 'm': role 'walk' is bound twice");
  CHECK(make({{"run", "sprint"}}) ==
        "character 'm': role 'run' names clip 'sprint', which is not one of its clips");
  // The explicit opt-in for clips named after roles.
  const auto named = roles_named_like_clips(clips->clips);
  REQUIRE(named.size() == 2);
  CHECK(named[0].role == "idle");
  CHECK(named[1].role == "walk");
}

TEST_CASE("CharacterModel::from_pack refuses packs without the sections it needs") {
  const GoldenParts g = golden_parts();

  // Skeleton without clips.
  CHECK(from_pack_error(assemble({g.skel})) ==
        "pack has no CLIP section for skeleton 'mannequin'");
  // Clips without a skeleton, and a skeleton name the pack does not have.
  CHECK(from_pack_error(assemble({g.clips})) == "pack: no SKEL section");
  CHECK(from_pack_error(assemble({g.skel, g.clips}), "robot") ==
        "pack: no SKEL section named 'robot'");
  // The same two sections in one pack load (the assembler itself is sound).
  CHECK(from_pack_error(assemble({g.clips, g.skel})) == "");

  // A damaged clip set (valid hashes, bad payload) is refused naming the section.
  RawSection broken = g.clips;
  broken.data.resize(broken.data.size() / 2);
  const std::string e = from_pack_error(assemble({g.skel, broken}));
  CHECK(e.rfind("section CLIP 'moves': ", 0) == 0);
  MESSAGE("damaged CLIP: " << e);

  // A skeleton section of a version this runtime does not read (the golden file of that case).
  const auto v2 = golden_bytes("pack_v1_skel_v2.anpk");
  CHECK(from_pack_error(v2) ==
        "section SKEL 'mannequin': unknown section version 2 (this runtime reads version 1)");
}

TEST_CASE("CharacterModel::from_pack binds the clip set that names the skeleton") {
  const GoldenParts g = golden_parts();
  // A second skeleton section 'ghost' (same joints) listed first, and the clips bound to
  // 'mannequin': the named skeleton gets them, and so does 'ghost' as the documented fallback
  // (no clip set names it, so the first one is used).
  RawSection ghost = g.skel;
  ghost.name = "ghost";
  const auto bytes = assemble({ghost, g.skel, g.clips});
  auto pack = Pack::open(bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto first = CharacterModel::from_pack(*pack);
  REQUIRE_MESSAGE(first.ok(), first.error().message);
  CHECK(first->name() == "ghost");
  CHECK(first->clips().size() == 3);
  auto mannequin = CharacterModel::from_pack(*pack, "mannequin");
  REQUIRE_MESSAGE(mannequin.ok(), mannequin.error().message);
  CHECK(mannequin->name() == "mannequin");
  CHECK(mannequin->find_clip("turn_loop") == 2);
}

TEST_CASE("CharacterModel::from_pack on the baked humanoid finds every locomotion and strike role") {
  const std::filesystem::path path = std::filesystem::path(bin_dir()) / ".." / "packs" /
                                     "humanoid.anpk";
  if (!std::filesystem::exists(path)) {
    ANIMA_SKIP(path.string() << " is not baked (anima-bake build content)");
  }
  auto bytes = read_file_bytes(path.string());
  REQUIRE_MESSAGE(bytes.ok(), bytes.error().message);
  auto pack = Pack::open(*bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto model = CharacterModel::from_pack(*pack, "humanoid");
  REQUIRE_MESSAGE(model.ok(), model.error().message);
  for (size_t r = 0; r < kRoleNames.size(); ++r) {
    CAPTURE(kRoleNames[r]);
    const int clip = model->clip_for(static_cast<ClipRole>(r));
    REQUIRE(clip >= 0);
    CHECK(model->clips()[size_t(clip)].name() == kRoleNames[r]);
    CHECK(model->clips()[size_t(clip)].joint_count() == model->skeleton().joint_count());
  }
  // What clip selection relies on: measured gaits and turn directions (+ turns left).
  const auto stat = [&](ClipRole r) { return model->stats(model->clip_for(r)); };
  CHECK(stat(ClipRole::kIdle).speed < 0.2f);
  CHECK(stat(ClipRole::kWalk).speed > 0.8f);
  CHECK(stat(ClipRole::kWalk).speed < 2.0f);
  CHECK(stat(ClipRole::kRun).speed > 1.5f * stat(ClipRole::kWalk).speed);
  CHECK(stat(ClipRole::kWalkTurnLeftGentle).turn_rate > 0.1f);
  CHECK(stat(ClipRole::kWalkTurnRightGentle).turn_rate < -0.1f);
  CHECK(stat(ClipRole::kWalkTurnLeftSharp).turn_rate > stat(ClipRole::kWalkTurnLeftGentle).turn_rate);
  CHECK(stat(ClipRole::kWalkTurnRightSharp).turn_rate <
        stat(ClipRole::kWalkTurnRightGentle).turn_rate);
  CHECK(stat(ClipRole::kRunTurnLeft).turn_rate > 0.1f);
  CHECK(stat(ClipRole::kRunTurnRight).turn_rate < -0.1f);
}

}  // namespace anima::test
