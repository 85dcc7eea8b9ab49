// The generator of the checked-in golden packs (tests/golden/README.md), kept as a test: it
// rebuilds every golden file in memory and checks that the writer still produces exactly the
// checked-in bytes. Run with ANIMA_UPDATE_GOLDEN=1 to (re)write the files, which is only right
// when a golden file is added: a v1 file that changes means the v1 format changed, which it must
// not (add a new version instead and keep the old file).
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>

#include "../../test_util.h"
#include "anima/bake/pack_writer.h"
#include "anima/core/pack.h"
#include "sample_content.h"

namespace anima::test {
namespace {

std::filesystem::path golden_dir() { return std::filesystem::path(source_dir()) / "tests/golden"; }

std::vector<std::byte> with_format_version(std::vector<std::byte> bytes, uint16_t version) {
  bytes[4] = std::byte(uint8_t(version));
  bytes[5] = std::byte(uint8_t(version >> 8));
  return bytes;
}

// A v1 pack whose SKEL section claims section version 2 (a hypothetical future layout) next to a
// readable v1 CLIP section.
std::vector<std::byte> skeleton_v2_pack() {
  bake::PackWriter w;
  REQUIRE(w.add_section(kSectionSkeleton, 2, "mannequin", bake::encode_skeleton(sample_skeleton()))
              .ok());
  REQUIRE(w.add_clip_set(sample_clip_set()).ok());
  return w.bytes();
}

void check_or_update(const std::string& name, const std::vector<std::byte>& bytes) {
  const auto path = golden_dir() / (name + ".hex");
  if (std::getenv("ANIMA_UPDATE_GOLDEN")) {
    const std::string text = to_hex_lines(bytes);
    const auto* p = reinterpret_cast<const std::byte*>(text.data());
    REQUIRE(
        bake::write_file_atomic(path.string(), std::vector<std::byte>(p, p + text.size())).ok());
    MESSAGE("wrote " << path.string());
    return;
  }
  std::vector<std::byte> stored;
  REQUIRE_MESSAGE(read_hex_file(path, stored), path.string() << ": missing or not hex");
  CHECK_MESSAGE(stored == bytes,
                name << ": the writer no longer produces the checked-in bytes; the v1 format must "
                        "not change (see docs/pack-format.md, versioning)");
}

}  // namespace

TEST_CASE("golden packs: the writer reproduces every checked-in golden file byte for byte") {
  const auto v1 = sample_pack_bytes();
  check_or_update("pack_v1.anpk", v1);
  check_or_update("pack_format_v2.anpk", with_format_version(v1, 2));
  check_or_update("pack_format_vffff.anpk", with_format_version(v1, 0xFFFF));
  check_or_update("pack_v1_skel_v2.anpk", skeleton_v2_pack());
  check_or_update("pack_v1_role_v1.anpk", sample_role_pack_bytes());
  check_or_update("pack_v1_latm_v1.anpk", sample_latent_pack_bytes());
}

}  // namespace anima::test
