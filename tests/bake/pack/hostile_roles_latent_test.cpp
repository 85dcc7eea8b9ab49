// ROLE and LATM payloads under attack, read through the shared PayloadReader: every count,
// string, padding byte and reserved field patched at the offsets docs/pack-format.md and
// docs/latent-model.md specify, and truncation at every length. Each gives one line naming the
// section and the payload byte offset; nothing huge is allocated (counts are checked against the
// bytes that remain before anything is sized).
#include <doctest/doctest.h>

#include "anima/bake/latent_section.h"
#include "anima/bake/pack_writer.h"
#include "anima/bake/payload_writer.h"
#include "anima/core/pack.h"
#include "anima/latent/model.h"
#include "anima/registry/registry.h"
#include "sample_content.h"

namespace anima::test {
namespace {

using Bytes = std::vector<std::byte>;

void put32(Bytes& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + size_t(i)] = std::byte(uint8_t(v >> (8 * i)));
}

PackSection section(uint32_t tag, const char* name, const Bytes& payload) {
  PackSection s;
  s.tag = tag;
  s.version = 1;
  s.name = name;
  s.data = payload;
  return s;
}

std::string roles_error(const Bytes& payload) {
  auto r = decode_clip_roles(section(kSectionClipRoles, "moves", payload));
  return r.ok() ? "" : r.error().message;
}

std::string latent_error(const Bytes& payload) {
  auto r = latent::decode_latent_model(section(latent::kSectionLatentModel, "tiny", payload));
  return r.ok() ? "" : r.error().message;
}

// A ROLE payload written field by field (to build what the encoder would never write).
Bytes roles_payload(uint32_t count, const std::string& set,
                    const std::vector<std::pair<std::string, std::string>>& entries) {
  bake::PayloadWriter w;
  w.u32(count);
  for (int k = 0; k < 3; ++k) w.u32(0);
  w.string(set);
  for (const auto& [role, clip] : entries) {
    w.string(role);
    w.string(clip);
  }
  w.align();
  return w.take();
}

// Sample ROLE layout: count at 0, reserved 4-15, "moves" at 16 (length) and 20-24, then the
// entries from byte 25: role 0 'idle' length at 25, bytes 29-32; clip 'idle' length at 33 ...
constexpr size_t kFirstRole = 25;

}  // namespace

TEST_CASE("hostile payloads: clip roles") {
  const Bytes good = bake::encode_clip_roles(sample_clip_roles());
  REQUIRE(roles_error(good).empty());
  REQUIRE(good.size() % 16 == 0);
  REQUIRE(good[kFirstRole] == std::byte{4});

  Bytes b = good;
  put32(b, 0, 0xffffffffu);
  CHECK(roles_error(b) ==
        "section ROLE 'moves': role count 4294967295 at payload byte 0 is outside [0, 1024]");
  b = good;
  put32(b, 0, 1000);  // within the limit but cannot fit: refused before anything is reserved
  CHECK(roles_error(b) == "section ROLE 'moves': role count 1000 cannot fit in the " +
                              std::to_string(good.size() - kFirstRole) +
                              " bytes after payload byte 25");
  b = good;
  put32(b, 8, 7);
  CHECK(roles_error(b) ==
        "section ROLE 'moves': reserved field at payload byte 8 is 7 (expected 0)");
  b = good;
  put32(b, kFirstRole, 0x10000);
  CHECK(roles_error(b) ==
        "section ROLE 'moves': role 0 name at payload byte 25 claims 65536 bytes (at most 255)");
  b = good;
  b[kFirstRole + 5] = std::byte{0};
  CHECK(roles_error(b) ==
        "section ROLE 'moves': role 0 name at payload byte 25 contains a NUL byte");
  b = good;
  put32(b, kFirstRole + 8, 200);  // clip name runs off the end
  CHECK(roles_error(b) ==
        "section ROLE 'moves': role 0 clip name needs 200 bytes at payload byte 37 "
        "but only " +
            std::to_string(good.size() - 37) + " remain (payload is " +
            std::to_string(good.size()) + " bytes)");
  b = good;
  b.back() = std::byte{1};
  CHECK(roles_error(b) == "section ROLE 'moves': padding byte at payload byte " +
                              std::to_string(good.size() - 1) + " is not zero");
  b = good;
  b.resize(good.size() + 16);
  CHECK(roles_error(b) ==
        "section ROLE 'moves': 16 unexpected bytes after the last field at "
        "payload byte " +
            std::to_string(good.size()));

  CHECK(roles_error(roles_payload(0, "", {})) ==
        "section ROLE 'moves': clip set name at payload byte 16 is empty");
  CHECK(roles_error(roles_payload(1, "moves", {{"", "walk"}})) ==
        "section ROLE 'moves': role 0 name at payload byte 25 is empty");
  CHECK(roles_error(roles_payload(1, "moves", {{"walk", ""}})) ==
        "section ROLE 'moves': role 0 'walk' clip name at payload byte 33 is empty");
  CHECK(roles_error(roles_payload(2, "moves", {{"walk", "a"}, {"walk", "b"}})) ==
        "section ROLE 'moves': role 1 'walk' at payload byte 38 repeats an earlier role");
  CHECK(roles_error(roles_payload(0, "moves", {})).empty());

  // Truncated at every length: always an error naming the section, never a crash.
  for (size_t cut = 0; cut < good.size(); ++cut) {
    CAPTURE(cut);
    const std::string e = roles_error(Bytes(good.begin(), good.begin() + long(cut)));
    CHECK(e.rfind("section ROLE 'moves': ", 0) == 0);
  }
  // Wrong tag and unknown version.
  PackSection s = section(kSectionClipRoles, "moves", good);
  s.version = 2;
  CHECK(decode_clip_roles(s).error().message ==
        "section ROLE 'moves': unknown section version 2 (this runtime reads version 1)");
  s = section(kSectionClipSet, "moves", good);
  CHECK(decode_clip_roles(s).error().message == "section CLIP 'moves': is not a ROLE section");
}

TEST_CASE("hostile payloads: clip roles naming a clip the pack's clip set does not hold") {
  ClipRoles roles = sample_clip_roles();
  roles.entries[1].clip = "wxyz";
  bake::PackWriter w;
  REQUIRE(w.add_clip_set(sample_clip_set()).ok());
  // Raw, past the writer's own check, as a hostile or stale bake would.
  REQUIRE(w.add_section(kSectionClipRoles, 1, "moves", bake::encode_clip_roles(roles)).ok());
  const Bytes bytes = w.bytes();
  const std::string expected =
      "section ROLE 'moves': role 'walk' names clip 'wxyz', which clip set 'moves' in this pack "
      "does not hold";
  auto plain = Pack::open(bytes);
  REQUIRE(plain.ok());  // the container is fine; without a registry nothing decodes at open
  CHECK(read_clip_roles(*plain).error().message == expected);
  auto checked = Pack::open(bytes, &default_section_registry());
  REQUIRE_FALSE(checked.ok());
  CHECK(checked.error().message == expected);
  // decode alone does not look at the pack.
  CHECK(decode_clip_roles(*plain->find(kSectionClipRoles)).ok());
}

TEST_CASE("hostile payloads: latent model") {
  const Bytes good = bake::encode_latent_model(sample_latent_desc());
  REQUIRE(latent_error(good).empty());
  // Header: 12 u32 counts (0-47), sample rate (48), 3 reserved u32 (52-63), 11 f64
  // hyperparameters (64-151), a reserved f64 (152), then the skeleton name at 160.
  Bytes b = good;
  put32(b, 8, 0xffff);
  CHECK(latent_error(b) ==
        "section LATM 'tiny': frame count 65535 at payload byte 8 is outside [2, 20000]");
  b = good;
  put32(b, 40, 0xffffffffu);
  CHECK(latent_error(b) ==
        "section LATM 'tiny': clip count 4294967295 at payload byte 40 is outside [1, 4]");
  b = good;
  put32(b, 56, 1);
  CHECK(latent_error(b) ==
        "section LATM 'tiny': reserved field at payload byte 56 is 1 (expected 0)");
  b = good;
  b[155] = std::byte{1};
  CHECK(latent_error(b) == "section LATM 'tiny': reserved field at payload byte 152 is not 0");
  b = good;
  put32(b, 160, 300);
  CHECK(latent_error(b) ==
        "section LATM 'tiny': skeleton name at payload byte 160 claims 300 bytes (at most 255)");
  b = good;
  b[166] = std::byte{0};  // inside "mannequin": the strings rule is the same for every section
  CHECK(latent_error(b) ==
        "section LATM 'tiny': skeleton name at payload byte 160 contains a NUL byte");
  b = good;
  b[173] = std::byte{9};  // padding after the skeleton name (160 + 4 + 9 = 173)
  CHECK(latent_error(b) == "section LATM 'tiny': padding byte at payload byte 173 is not zero");
  b = good;
  b.resize(good.size() + 16);
  CHECK(latent_error(b) ==
        "section LATM 'tiny': 16 unexpected bytes after the last field at "
        "payload byte " +
            std::to_string(good.size()));
  // Model rules after the bytes: the message still names the section.
  b = good;
  put32(b, 48, 0);  // sample rate 0
  CHECK(latent_error(b) == "section LATM 'tiny': latent model: bad sample_rate");

  for (size_t cut = 0; cut < good.size(); ++cut) {
    CAPTURE(cut);
    const std::string e = latent_error(Bytes(good.begin(), good.begin() + long(cut)));
    CHECK(e.rfind("section LATM 'tiny': ", 0) == 0);
    CHECK(e.find("payload byte") != std::string::npos);
  }
  PackSection s = section(latent::kSectionLatentModel, "tiny", good);
  s.version = 2;
  CHECK(latent::decode_latent_model(s).error().message ==
        "section LATM 'tiny': unknown section version 2 (this runtime reads version 1)");
}

}  // namespace anima::test
