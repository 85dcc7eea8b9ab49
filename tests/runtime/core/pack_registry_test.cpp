// SectionRegistry with the core kinds only (the core suite links nothing else): adding kinds,
// lookups, and Pack::open validating known sections while it lets unknown tags through.
#include <doctest/doctest.h>

#include "anima/core/section_registry.h"
#include "anima/core/sections.h"
#include "pack_test_util.h"

namespace anima::test {
namespace {

int g_validated = 0;
Result<void> count_validate(const Pack&, const PackSection&) {
  ++g_validated;
  return {};
}
Result<void> refuse_validate(const Pack&, const PackSection& s) {
  return make_error("section " + fourcc_string(s.tag) + " '" + s.name + "': refused by test");
}
void no_describe(const Pack&, const PackSection&, const DescribeOptions&, std::string& out) {
  out += "test\n";
}

}  // namespace

TEST_CASE("section registry: add refuses duplicates, null callbacks and bad tags") {
  SectionRegistry r;
  REQUIRE(r.add(core_section_kinds()).ok());
  CHECK(r.kinds().size() == 4);
  CHECK(r.add(core_section_kinds()).error().message ==
        "section registry: SKEL version 1: registered twice");
  static const SectionKind no_validate{fourcc("XTST"), 1, "test", nullptr, no_describe};
  CHECK(r.add(no_validate).error().message ==
        "section registry: XTST version 1: validate, describe and title are required");
  static const SectionKind bad_tag{0x01020304u, 1, "test", count_validate, no_describe};
  CHECK_FALSE(r.add(bad_tag).ok());
  // A second version of a known tag is a separate kind.
  static const SectionKind skel_v9{kSectionSkeleton, 9, "skeleton v9", count_validate, no_describe};
  REQUIRE(r.add(skel_v9).ok());
  CHECK(r.versions(kSectionSkeleton) == std::vector<uint16_t>{1, 9});
  CHECK(r.find(kSectionSkeleton, 9) == &skel_v9);
  CHECK(r.find(kSectionSkeleton)->version == 1);
  CHECK(r.find(kSectionClipRoles, kClipRolesSectionVersion) != nullptr);
  CHECK(r.find(fourcc("LATM")) == nullptr);  // latent's kinds are not core's
}

TEST_CASE("Pack::open with a registry validates every known section and skips unknown tags") {
  const auto bytes = golden_bytes("pack_v1.anpk");
  static const SectionKind xtst{fourcc("XTST"), 1, "test", count_validate, no_describe};
  SectionRegistry r;
  REQUIRE(r.add(core_section_kinds()).ok());
  // The XTST section is unknown to the core kinds: allowed.
  auto pack = Pack::open(bytes, &r);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  // Once known, its validate runs exactly once per open.
  REQUIRE(r.add(xtst).ok());
  g_validated = 0;
  CHECK(Pack::open(bytes, &r).ok());
  CHECK(g_validated == 1);
  static const SectionKind refuse{fourcc("XTST"), 1, "test", refuse_validate, no_describe};
  SectionRegistry strict;
  REQUIRE(strict.add(refuse).ok());
  auto refused = Pack::open(bytes, &strict);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message == "section XTST 'notes': refused by test");
  // The same pack with a v2 skeleton: the core kinds name the section and both versions' story.
  const auto v2 = golden_bytes("pack_v1_skel_v2.anpk");
  auto bad = Pack::open(v2, &r);
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message ==
        "section SKEL 'mannequin': unknown section version 2 (this runtime reads version 1)");
  // Container errors still come first and are unchanged by a registry.
  auto truncated = std::vector<std::byte>(bytes.begin(), bytes.begin() + 16);
  CHECK(Pack::open(truncated, &r).error().message == open_error(truncated));
}

TEST_CASE("Pack::open with the core registry refuses a corrupt known section by name") {
  auto bytes = golden_bytes("pack_v1.anpk");
  // MESH 'body' payload at 4320 (see golden_test): flags at payload byte 12.
  put_u32(bytes, 4320 + 12, 6);
  reseal_pack(bytes);
  REQUIRE(Pack::open(bytes).ok());
  SectionRegistry r;
  REQUIRE(r.add(core_section_kinds()).ok());
  auto pack = Pack::open(bytes, &r);
  REQUIRE_FALSE(pack.ok());
  CHECK(pack.error().message == "section MESH 'body': unknown flags 6 at payload byte 12");
}

}  // namespace anima::test
