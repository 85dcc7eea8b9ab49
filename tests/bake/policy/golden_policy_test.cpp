// The PLCY v1 golden file: tests/golden/pack_v1_plcy_v1.anpk.hex holds the golden LATM pack
// (pack_v1_latm_v1: SKEL 'mannequin', LATM 'tiny') plus PLCY v1 'tiny_policy' bound to 'tiny'.
// This test rebuilds it from the values below and checks the checked-in bytes; with
// ANIMA_UPDATE_GOLDEN=1 it writes the file once (tests/golden/README.md).
#include <doctest/doctest.h>

#include <cstdlib>

#include "../../test_util.h"
#include "anima/bake/pack_writer.h"
#include "anima/bake/policy/policy_bake.h"

using namespace anima;

TEST_CASE("golden PLCY v1: the encoder reproduces the checked-in pack byte for byte") {
  const auto dir = std::filesystem::path(test::source_dir()) / "tests" / "golden";
  std::vector<std::byte> latm;
  REQUIRE(test::read_hex_file(dir / "pack_v1_latm_v1.anpk.hex", latm));
  auto pack = Pack::open(latm);
  REQUIRE(pack.ok());
  auto model = latent::read_latent_model(*pack, "tiny");
  REQUIRE(model.ok());
  control::PolicyDesc d;
  d.model = "tiny";
  d.model_fingerprint = control::latent_model_fingerprint(*model);
  d.latent_dim = model->latent_dim();
  d.grid = {4, 1};
  d.params.c_y = 0.5f;
  d.params.velocity_scale = 2.0f;
  d.params.dynamics_floor = 0.25f;
  const int q = d.latent_dim;
  for (int s = 0; s < 3; ++s) {
    for (int c = 0; c < 2 * q; ++c) d.samples.push_back(0.25f * float(s + 1) - 0.125f * float(c));
    for (int g = 0; g < 4; ++g) d.values.push_back(float(s) - 0.5f * float(g));
  }
  bake::PackWriter w;
  for (const PackSection& s : pack->sections()) {
    REQUIRE(w.add_section(s.tag, s.version, s.name, std::vector<std::byte>(s.data.begin(), s.data.end())).ok());
  }
  REQUIRE(bake::policy::add_policy(w, "tiny_policy", d).ok());
  const std::vector<std::byte> bytes = w.bytes();
  const auto path = dir / "pack_v1_plcy_v1.anpk.hex";
  if (std::getenv("ANIMA_UPDATE_GOLDEN")) {
    const std::string text = test::to_hex_lines(bytes);
    const auto* p = reinterpret_cast<const std::byte*>(text.data());
    REQUIRE(bake::write_file_atomic(path.string(), std::vector<std::byte>(p, p + text.size())).ok());
    MESSAGE("wrote " << path.string());
    return;
  }
  std::vector<std::byte> stored;
  REQUIRE_MESSAGE(test::read_hex_file(path, stored), path.string() << ": missing or not hex");
  CHECK_MESSAGE(stored == bytes, "the PLCY v1 encoding must not change (docs/pack-format.md, versioning)");
}
