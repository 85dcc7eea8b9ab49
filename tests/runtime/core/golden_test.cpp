// Compatibility: the checked-in golden packs (tests/golden/README.md). pack_v1.anpk must open and
// decode to these exact values in every future build; packs of unknown format versions, and
// sections of unknown versions, are refused with a clear message.
#include <doctest/doctest.h>

#include <cstring>

#include "anima/core/section_registry.h"
#include "anima/core/sections.h"
#include "pack_test_util.h"

namespace anima::test {

TEST_CASE("golden v1 pack opens and decodes to the values it was written with") {
  const auto bytes = golden_bytes("pack_v1.anpk");
  CHECK(bytes.size() == 5296);
  auto pack = Pack::open(bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  CHECK(pack->format_version() == 1);
  CHECK(pack->file_size() == 5296);
  REQUIRE(pack->sections().size() == 4);
  const auto& s = pack->sections();
  CHECK(fourcc_string(s[0].tag) == "SKEL");
  CHECK(s[0].name == "mannequin");
  CHECK(s[0].offset == 288);
  CHECK(fourcc_string(s[1].tag) == "CLIP");
  CHECK(s[1].name == "moves");
  CHECK(fourcc_string(s[2].tag) == "MESH");
  CHECK(s[2].name == "body");
  // The unknown section is kept, untouched, for whoever understands it.
  CHECK(fourcc_string(s[3].tag) == "XTST");
  CHECK(s[3].version == 1);
  CHECK(std::string(reinterpret_cast<const char*>(s[3].data.data()), s[3].data.size()) ==
        "unknown section kept by the golden v1 pack\n");

  auto sk = read_skeleton(*pack, "mannequin");
  REQUIRE_MESSAGE(sk.ok(), sk.error().message);
  REQUIRE(sk->joint_count() == 7);
  const char* names[] = {"hips", "spine", "head", "LeftArm", "RightArm", "LeftLeg", "RightLeg"};
  const int16_t parents[] = {-1, 0, 1, 1, 1, 0, 0};
  const int16_t mirror[] = {0, 1, 2, 4, 3, 6, 5};
  for (int i = 0; i < 7; ++i) {
    CHECK(sk->names()[i] == names[i]);
    CHECK(sk->parents()[i] == parents[i]);
    CHECK(sk->mirror()[i] == mirror[i]);
  }
  const Transform& arm = sk->rest_pose()[3];
  CHECK(arm.translation == glm::vec3(0.25f, 0.375f, 0.0f));
  CHECK(arm.rotation == glm::quat(0.8f, 0.6f, 0.0f, 0.0f));
  CHECK(sk->rest_pose()[2].scale == glm::vec3(1.5f));

  auto set = read_clip_set(*pack);
  REQUIRE_MESSAGE(set.ok(), set.error().message);
  CHECK(set->name == "moves");
  CHECK(set->skeleton == "mannequin");
  REQUIRE(set->clips.size() == 3);
  const Clip& walk = set->clips[0];
  CHECK(walk.name() == "walk");
  CHECK(walk.sample_rate() == 30.0f);
  CHECK(walk.frame_count() == 5);
  CHECK(walk.joint_count() == 7);
  CHECK_FALSE(walk.looping());
  REQUIRE(walk.has_root_motion());
  const Transform& t = walk.frame(2)[3];
  CHECK(t.translation == glm::vec3(0.1875f, 1.0625f, 0.25f));
  CHECK(t.rotation == glm::quat(0.0f, 0.0f, 1.0f, 0.0f));
  CHECK(t.scale == glm::vec3(1.0f, 1.25f, 1.0f));
  CHECK(walk.root_track()[4].position == glm::vec2(0.0f, 1.0f));
  const Clip& idle = set->clips[1];
  CHECK(idle.name() == "idle");
  CHECK(idle.sample_rate() == 24.0f);
  CHECK(idle.frame_count() == 4);
  CHECK(idle.looping());
  CHECK_FALSE(idle.has_root_motion());
  const Clip& turn = set->clips[2];
  CHECK(turn.name() == "turn_loop");
  CHECK(turn.looping());
  REQUIRE(turn.has_root_motion());
  CHECK(turn.root_track()[2].position == glm::vec2(0.0f, 1.0f));
  CHECK(turn.root_track()[2].yaw == 0.25f);

  auto mesh = read_mesh(*pack, "body");
  REQUIRE_MESSAGE(mesh.ok(), mesh.error().message);
  const SkinnedMesh& m = mesh->mesh;
  CHECK(mesh->skeleton == "mannequin");
  CHECK(m.name == "body");
  CHECK(m.vertex_count() == 6);
  CHECK(m.indices.size() == 12);
  CHECK(m.positions[4] == glm::vec3(0.0f, 1.5f, 0.0f));
  CHECK(m.normals[1] == glm::vec3(0.0f, 0.0f, 1.0f));
  REQUIRE(m.colors.size() == 6);
  CHECK(m.colors[5] == glm::vec3(0.25f, 0.75f, 0.0f));
  CHECK(m.joints[4] == glm::u16vec4(2, 1, 0, 0));
  CHECK(m.weights[2] == glm::vec4(0.75f, 0.25f, 0.0f, 0.0f));
  CHECK(m.indices[11] == 1u);
  REQUIRE(m.inverse_bind.size() == 7);
  CHECK(m.inverse_bind[2][3] == glm::vec4(0.0f, -1.75f, 0.0f, 1.0f));
  CHECK(m.inverse_bind[2][0] == glm::vec4(1.0f, 0.0f, 0.0f, 0.0f));
}

TEST_CASE("golden packs of unknown format versions are refused with a clear message") {
  CHECK(open_error(golden_bytes("pack_format_v2.anpk")) ==
        "pack: header: unknown format version 2 (this runtime reads version 1)");
  CHECK(open_error(golden_bytes("pack_format_vffff.anpk")) ==
        "pack: header: unknown format version 65535 (this runtime reads version 1)");
  auto v0 = golden_bytes("pack_v1.anpk");
  put_u16(v0, 4, 0);
  CHECK(open_error(v0) == "pack: header: unknown format version 0 (this runtime reads version 1)");
}

TEST_CASE(
    "golden pack with a section of an unknown version: the reader refuses only that section") {
  const auto bytes = golden_bytes("pack_v1_skel_v2.anpk");
  auto pack = Pack::open(bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  REQUIRE(pack->find(kSectionSkeleton) != nullptr);
  CHECK(pack->find(kSectionSkeleton)->version == 2);
  auto sk = read_skeleton(*pack);
  REQUIRE_FALSE(sk.ok());
  CHECK(sk.error().message ==
        "section SKEL 'mannequin': unknown section version 2 (this runtime reads version 1)");
  auto set = read_clip_set(*pack, "moves");
  REQUIRE_MESSAGE(set.ok(), set.error().message);
  CHECK(set->clips.size() == 3);
}

TEST_CASE("typed decoders refuse a section of the wrong type") {
  const auto bytes = golden_bytes("pack_v1.anpk");
  auto pack = Pack::open(bytes);
  REQUIRE(pack.ok());
  auto wrong = decode_clip_set(pack->sections()[0]);
  REQUIRE_FALSE(wrong.ok());
  CHECK(wrong.error().message == "section SKEL 'mannequin': is not a CLIP section");
  CHECK_FALSE(decode_mesh(pack->sections()[3]).ok());
  CHECK_FALSE(decode_skeleton(pack->sections()[2]).ok());
}

}  // namespace anima::test

namespace anima::test {

TEST_CASE("golden ROLE pack decodes to the roles it was written with") {
  const auto bytes = golden_bytes("pack_v1_role_v1.anpk");
  SectionRegistry registry;
  REQUIRE(registry.add(core_section_kinds()).ok());
  auto pack = Pack::open(bytes, &registry);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  REQUIRE(pack->sections().size() == 3);
  const PackSection& s = pack->sections()[2];
  CHECK(fourcc_string(s.tag) == "ROLE");
  CHECK(s.version == 1);
  CHECK(s.name == "moves");
  auto roles = read_clip_roles(*pack, "moves");
  REQUIRE_MESSAGE(roles.ok(), roles.error().message);
  CHECK(roles->clip_set == "moves");
  const std::vector<ClipRoleEntry> expected = {
      {"idle", "idle"}, {"walk", "walk"}, {"walk_turn_left_gentle", "turn_loop"}, {"run", "walk"}};
  CHECK(roles->entries == expected);
  CHECK(read_clip_names(*pack->find(kSectionClipSet, "moves")).value() ==
        std::vector<std::string>{"walk", "idle", "turn_loop"});

  // The clip name 'turn_loop' patched to 'turn_lxop' (same length): the clip set does not hold it,
  // and the registry refuses the pack naming the ROLE section.
  auto patched = bytes;
  const std::string needle = "turn_loop";
  const size_t start = size_t(s.offset);
  size_t at = 0;
  for (size_t i = start; i + needle.size() <= start + s.data.size(); ++i) {
    if (std::memcmp(patched.data() + i, needle.data(), needle.size()) == 0) at = i;
  }
  REQUIRE(at != 0);
  patched[at + 6] = std::byte{'x'};
  reseal_pack(patched);
  auto refused = Pack::open(patched, &registry);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message ==
        "section ROLE 'moves': role 'walk_turn_left_gentle' names clip 'turn_lxop', which clip "
        "set 'moves' in this pack does not hold");
}

}  // namespace anima::test
