// The default section registry: every kind the runtime knows, Pack::open validating through it,
// and the golden LATM pack decoding to the values it was written with.
#include "anima/control/policy.h"
#include "anima/registry/registry.h"

#include <doctest/doctest.h>

#include "../core/pack_test_util.h"
#include "anima/core/sections.h"
#include "anima/latent/model.h"
#include "anima/segments/database.h"
#include "anima/matching/database.h"

namespace anima::test {

TEST_CASE("default registry: lists every runtime section kind once") {
  const SectionRegistry& r = default_section_registry();
  CHECK(&r == &default_section_registry());
  REQUIRE(r.kinds().size() == 10);  // PLCY three times: v1 and v2 (still read) and v3
  const std::pair<uint32_t, uint16_t> expected[] = {
      {kSectionSkeleton, kSkeletonSectionVersion},
      {kSectionClipSet, kClipSetSectionVersion},
      {kSectionMesh, kMeshSectionVersion},
      {kSectionClipRoles, kClipRolesSectionVersion},
      {latent::kSectionLatentModel, latent::kLatentModelSectionVersion},
      {segments::kSectionSegments, segments::kSegmentsSectionVersion},
      {matching::kSectionMatchDatabase, matching::kMatchDatabaseSectionVersion},
      {control::kSectionPolicy, control::kPolicySectionVersion}};
  for (const auto& [tag, version] : expected) {
    CAPTURE(fourcc_string(tag));
    const SectionKind* k = r.find(tag, version);
    REQUIRE(k != nullptr);
    CHECK(bool(k->validate));
    CHECK(bool(k->describe));
    CHECK(std::string(k->title).size() > 0);
    if (tag == control::kSectionPolicy) {
      CHECK(r.versions(tag) == std::vector<uint16_t>{1, 2, version});
    } else {
      CHECK(r.versions(tag) == std::vector<uint16_t>{version});
    }
  }
  CHECK(r.find(fourcc("XTST")) == nullptr);
  CHECK(r.find(kSectionSkeleton, 2) == nullptr);
}

TEST_CASE("default registry: golden packs open, unknown tags are allowed") {
  for (const char* name : {"pack_v1.anpk", "pack_v1_role_v1.anpk", "pack_v1_latm_v1.anpk"}) {
    CAPTURE(name);
    const auto bytes = golden_bytes(name);
    auto pack = Pack::open(bytes, &default_section_registry());
    CHECK_MESSAGE(pack.ok(), pack.error().message);
  }
  // pack_v1 holds an XTST section no registry knows: still fine.
  const auto v1 = golden_bytes("pack_v1.anpk");
  auto pack = Pack::open(v1, &default_section_registry());
  REQUIRE(pack.ok());
  CHECK(pack->find(fourcc("XTST")) != nullptr);
}

TEST_CASE("default registry: a known section of an unknown version is refused by name") {
  const auto bytes = golden_bytes("pack_v1_skel_v2.anpk");
  CHECK(Pack::open(bytes).ok());  // the container alone is fine
  auto pack = Pack::open(bytes, &default_section_registry());
  REQUIRE_FALSE(pack.ok());
  CHECK(pack.error().message ==
        "section SKEL 'mannequin': unknown section version 2 (this runtime reads version 1)");
}

TEST_CASE("default registry: a corrupt known section is refused with a message naming it") {
  // LATM 'tiny' is section 1 of the golden latent pack; its frame count is payload byte 8.
  auto bytes = golden_bytes("pack_v1_latm_v1.anpk");
  auto pack = Pack::open(bytes);
  REQUIRE(pack.ok());
  const PackSection* latm = pack->find(latent::kSectionLatentModel, "tiny");
  REQUIRE(latm != nullptr);
  const size_t at = size_t(latm->offset) + 8;
  put_u32(bytes, at, 0x7fffffff);
  reseal_pack(bytes);
  REQUIRE(Pack::open(bytes).ok());  // hashes resealed: only the payload is wrong
  auto checked = Pack::open(bytes, &default_section_registry());
  REQUIRE_FALSE(checked.ok());
  CHECK(checked.error().message ==
        "section LATM 'tiny': frame count 2147483647 at payload byte 8 is outside [2, 20000]");

  // A corrupt skeleton in the role pack: the first failing section in table order is reported.
  auto roles = golden_bytes("pack_v1_role_v1.anpk");
  const size_t skel = size_t(Pack::open(roles)->find(kSectionSkeleton)->offset);
  put_u16(roles, skel + 16 + 2 * 3, 99);  // parents start at payload byte 16: joint 3's
  reseal_pack(roles);
  auto bad = Pack::open(roles, &default_section_registry());
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message ==
        "section SKEL 'mannequin': joint 3 parent 99 is out of range for 7 joints");
}

TEST_CASE("golden LATM pack decodes to the values it was written with") {
  const auto bytes = golden_bytes("pack_v1_latm_v1.anpk");
  auto pack = Pack::open(bytes, &default_section_registry());
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  REQUIRE(pack->sections().size() == 2);
  CHECK(fourcc_string(pack->sections()[1].tag) == "LATM");
  CHECK(pack->sections()[1].version == 1);
  auto m = latent::read_latent_model(*pack, "tiny");
  REQUIRE_MESSAGE(m.ok(), m.error().message);
  const latent::LatentModelDesc& d = m->desc();
  CHECK(d.skeleton == "mannequin");
  CHECK(d.joint_count == 7);
  CHECK(d.latent_dim == 2);
  CHECK(m->frame_count() == 4);
  CHECK(d.sample_rate == 30.0f);
  CHECK(d.x == std::vector<double>{0.0, 0.0, 0.5, 0.25, 1.0, 0.5, -0.5, 0.75});
  REQUIRE(d.clips.size() == 2);
  CHECK(d.clips[0].name == "walk");
  CHECK(d.clips[0].count == 3);
  CHECK_FALSE(d.clips[0].mirrored);
  CHECK(d.clips[1].name == "walk~mirror");
  CHECK(d.clips[1].start == 3);
  CHECK(d.clips[1].mirrored);
  CHECK(d.pose_channels == std::vector<int32_t>{0, 1, 5});
  CHECK(d.pose_scale == std::vector<double>{1.0, 2.0, 0.5});
  CHECK(d.alpha[0] == 1.5);
  CHECK(d.alpha[2] == 256.0);
  CHECK(d.mu_sigma == 0.03125);
  CHECK(d.velocity_frames == std::vector<int32_t>{1, 2});
  CHECK(d.velocity_channels == std::vector<int32_t>{0, 3});
  CHECK(d.beta[3] == 128.0);
  CHECK(d.dynamics_input == latent::DynamicsInput::kPreviousVelocity);
  CHECK(d.gamma[2] == 0.0001);
  CHECK(d.dynamics_frames == std::vector<int32_t>{2});
  CHECK(d.dynamics_kinv == std::vector<double>{3.0});
  CHECK(m->sparse_count() == 1);
  CHECK(d.sparse_vinv == std::vector<double>{0.75});
}

TEST_CASE("describe: every kind describes its golden section, and a corrupt one by its error") {
  const auto bytes = golden_bytes("pack_v1_latm_v1.anpk");
  auto pack = Pack::open(bytes);
  REQUIRE(pack.ok());
  const PackSection& latm = pack->sections()[1];
  const SectionKind* kind = default_section_registry().find(latm.tag, latm.version);
  REQUIRE(kind != nullptr);
  std::string out;
  kind->describe(*pack, latm, {}, out);
  CHECK(out.rfind("latent model for skeleton 'mannequin', latent dim 2, 4 frames at 30.000 Hz, "
                  "2 clips\n",
                  0) == 0);
  CHECK(out.find("beta = (1.25, 0.5, 0.25, 128), 2 rows") != std::string::npos);
  CHECK(out.find("walk~mirror") != std::string::npos);
  // The same kind on bytes that do not decode: an error line, no crash.
  PackSection broken = latm;
  broken.data = latm.data.subspan(0, 100);
  out.clear();
  kind->describe(*pack, broken, {}, out);
  CHECK(out.rfind("latent model\n  error: section LATM 'tiny': ", 0) == 0);
}

}  // namespace anima::test
