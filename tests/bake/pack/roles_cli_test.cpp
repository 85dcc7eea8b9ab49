// Clip roles from the command line and the manifest: `anima-bake import --role`, `anima-bake
// author --role`, and a manifest character's "roles" object baked by `anima-bake build` into the
// character pack's ROLE section (with up-to-date detection), plus the one-line errors for unknown
// roles and clips the character does not have.
#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>

#include "../../test_util.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "anima/registry/registry.h"

namespace anima::test {
namespace {

bool has(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

// The ROLE section of a pack file, read through the default registry.
ClipRoles roles_of(const std::string& path) {
  auto buffer = PackBuffer::read_file(path);
  REQUIRE_MESSAGE(buffer.ok(), buffer.error().message);
  auto pack = buffer->open(&default_section_registry());
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto roles = read_clip_roles(*pack);
  REQUIRE_MESSAGE(roles.ok(), roles.error().message);
  return *roles;
}

const char* kBvh =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
    "Xrotation Yrotation\n JOINT LeftLeg\n {\n  OFFSET 10 -40 0\n  CHANNELS 3 Zrotation Xrotation "
    "Yrotation\n  End Site\n  {\n   OFFSET 0 -40 0\n  }\n }\n}\nMOTION\nFrames: 3\nFrame Time: "
    "0.5\n"
    "0 90 0 0 0 0 10 0 0\n1 90 0 0 10 0 20 0 0\n2 90 0 0 20 0 30 0 0\n";

}  // namespace

TEST_CASE("anima-bake import --role writes a ROLE section for the imported clips") {
  const auto dir = scratch_dir("roles_import");
  write_text(dir / "stroll.bvh", kBvh);
  const std::string in = (dir / "stroll.bvh").string();
  const std::string out = (dir / "stroll.anpk").string();
  BakeRun r = run_bake("import " + in + " -o " + out + " --role walk=stroll --role idle=stroll", dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(has(r.out, ", 2 role(s)"));
  const ClipRoles roles = roles_of(out);
  CHECK(roles.clip_set == "stroll");
  CHECK(roles.entries == std::vector<ClipRoleEntry>{{"walk", "stroll"}, {"idle", "stroll"}});

  std::filesystem::remove(out);
  r = run_bake("import " + in + " -o " + out + " --role walk=jog", dir);
  CHECK(r.status == 1);
  CHECK(r.err == "anima-bake import: " + in +
                     ": --role walk=jog: clip 'jog' is not a clip of 'stroll' (its clips: "
                     "stroll)\n");
  CHECK_FALSE(std::filesystem::exists(out));  // nothing written
  r = run_bake("import " + in + " -o " + out + " --role saunter=stroll", dir);
  CHECK(r.status == 1);
  CHECK(has(r.err, "--role saunter=stroll: unknown role 'saunter' (expected one of idle, walk, "));
  r = run_bake("import " + in + " -o " + out + " --role walk", dir);
  CHECK(r.status == 1);
  CHECK(has(r.err, "--role walk: expected ROLE=CLIP"));
  r = run_bake("import " + in + " -o " + out + " --role walk=stroll --role walk=stroll", dir);
  CHECK(r.status == 1);
  CHECK(has(r.err, "role 'walk' is given twice"));
  CHECK_FALSE(std::filesystem::exists(out));
  // Without --role there is no ROLE section.
  r = run_bake("import " + in + " -o " + out, dir);
  REQUIRE(r.status == 0);
  auto buffer = PackBuffer::read_file(out);
  REQUIRE(buffer.ok());
  auto pack = buffer->open(&default_section_registry());
  REQUIRE(pack.ok());
  CHECK(pack->find(kSectionClipRoles) == nullptr);
}

TEST_CASE("manifest roles: anima-bake build writes the character's ROLE section") {
  const auto dir = scratch_dir("roles_manifest");
  const auto packs = dir / "packs";
  const std::string manifest = (dir / "anima.json").string();
  const auto write_manifest = [&](const std::string& roles) {
    write_text(manifest, R"({"anima_manifest": 1, "characters": [
      {"name": "humanoid", "source": "author", "roles": )" +
                             roles + "}]}");
  };
  write_manifest(R"({"walk": "walk", "idle": "idle", "run_turn_left": "run_turn_left"})");
  BakeRun r = run_bake("build " + manifest + " -o " + packs.string(), dir);
  REQUIRE_MESSAGE(r.status == 0, r.out << r.err);
  const std::string pack = (packs / "humanoid.anpk").string();
  ClipRoles roles = roles_of(pack);
  CHECK(roles.clip_set == "humanoid");
  // JSON objects are unordered: entries come in role-name order.
  CHECK(roles.entries == std::vector<ClipRoleEntry>{{"idle", "idle"},
                                                    {"run_turn_left", "run_turn_left"},
                                                    {"walk", "walk"}});
  // Unchanged manifest: up to date. Changed roles: the step reruns.
  r = run_bake("build " + manifest + " -o " + packs.string(), dir);
  REQUIRE(r.status == 0);
  CHECK(has(r.out + r.err, "1 up to date"));
  write_manifest(R"({"walk": "run"})");
  r = run_bake("build " + manifest + " -o " + packs.string(), dir);
  REQUIRE_MESSAGE(r.status == 0, r.out << r.err);
  CHECK(has(r.out + r.err, "1 baked"));
  roles = roles_of(pack);
  CHECK(roles.entries == std::vector<ClipRoleEntry>{{"walk", "run"}});

  // Unknown role: a plan-time error naming the manifest and the JSON path; nothing runs.
  write_manifest(R"({"walk": "walk", "moonwalk": "walk"})");
  r = run_bake("build " + manifest + " -o " + packs.string(), dir);
  CHECK(r.status == 1);
  CHECK(has(r.err, manifest + ": characters[0].roles.moonwalk: unknown role 'moonwalk' (expected "
                              "one of idle, walk, "));
  write_manifest(R"({"walk": 3})");
  r = run_bake("build " + manifest + " -o " + packs.string(), dir);
  CHECK(r.status == 1);
  CHECK(has(r.err, manifest + ": characters[0].roles.walk: expected a clip name, got number"));
  write_manifest(R"(["walk"])");
  r = run_bake("build " + manifest + " -o " + packs.string(), dir);
  CHECK(r.status == 1);
  CHECK(has(r.err, manifest + ": characters[0].roles: expected an object mapping role names to "
                              "clip names, got array"));
  // A clip the character does not have: the step fails naming the role and clip, and the old pack
  // stays as it was (atomic writes).
  write_manifest(R"({"walk": "wlak"})");
  r = run_bake("build " + manifest + " -o " + packs.string(), dir);
  CHECK(r.status == 1);
  CHECK(has(r.out + r.err, "--role walk=wlak: clip 'wlak' is not a clip of 'humanoid'"));
  CHECK(roles_of(pack).entries == std::vector<ClipRoleEntry>{{"walk", "run"}});
}

TEST_CASE("content/anima.json: the humanoid declares all 16 roles, each its own clip") {
  const auto dir = scratch_dir("roles_content");
  const BakeRun r =
      run_bake("build " + source_dir() + "/content --list -o " + (dir / "p").string(), dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  for (const char* role :
       {"idle", "walk", "walk_turn_left_gentle", "walk_turn_right_gentle", "walk_turn_left_sharp",
        "walk_turn_right_sharp", "run", "run_turn_left", "run_turn_right", "punch_forward",
        "punch_left", "punch_right", "punch_high", "punch_low", "kick", "jump"}) {
    CAPTURE(role);
    CHECK(has(r.out, std::string(" --role ") + role + "=" + role));
  }
}

}  // namespace anima::test
