// The PLCY golden files. tests/golden/pack_v1_plcy_v2.anpk.hex holds the golden LATM pack
// (pack_v1_latm_v1: SKEL 'mannequin', LATM 'tiny') plus PLCY v2 'tiny_strike', a strike policy
// bound to 'tiny'; this test rebuilds it from the values below and checks the checked-in bytes
// (with ANIMA_UPDATE_GOLDEN=1 it writes the file once, tests/golden/README.md). PLCY v1
// (pack_v1_plcy_v1.anpk.hex, heading only) is no longer written; the runtime still reads it
// (tests/runtime/control). Also: encode/decode round trips of both task kinds.
#include <doctest/doctest.h>

#include <cstdlib>

#include "../../test_util.h"
#include "anima/bake/pack_writer.h"
#include "anima/bake/policy/policy_bake.h"

using namespace anima;

namespace {

struct Golden {
  Pack pack;
  latent::LatentModel model;
  std::vector<std::byte> bytes;
};

Golden golden_model() {
  const auto dir = std::filesystem::path(test::source_dir()) / "tests" / "golden";
  Golden g;
  REQUIRE(test::read_hex_file(dir / "pack_v1_latm_v1.anpk.hex", g.bytes));
  g.pack = Pack::open(g.bytes).value();
  g.model = std::move(latent::read_latent_model(g.pack, "tiny").value());
  return g;
}

control::PolicyDesc strike_desc(const latent::LatentModel& model) {
  control::PolicyDesc d;
  d.model = "tiny";
  d.model_fingerprint = control::latent_model_fingerprint(model);
  d.latent_dim = model.latent_dim();
  d.task = control::TaskKind::kStrike;
  d.task_dims = 2;
  d.grid = {3, 2};
  d.grid_min = {0.25f, -1.5f};
  d.grid_max = {1.0f, 1.5f};
  d.periodic = {0, 0};
  d.params.kappa = 5.0f;
  d.params.c_y = 0.5f;
  d.params.velocity_scale = 2.0f;
  d.params.dynamics_floor = 0.25f;
  d.strike_speed = 1.5f;
  d.strike_chain = {0, 1, 2};  // mannequin: hips -> spine -> head
  const int q = d.latent_dim;
  for (int s = 0; s < 3; ++s) {
    for (int c = 0; c < 2 * q; ++c) d.samples.push_back(0.25f * float(s + 1) - 0.125f * float(c));
    for (int g = 0; g < 6; ++g) d.values.push_back(float(s) - 0.5f * float(g));
  }
  return d;
}

control::PolicyDesc round_trip(const control::PolicyDesc& d) {
  PackSection s;
  s.tag = control::kSectionPolicy;
  s.version = control::kPolicySectionVersion;
  s.name = "p";
  const std::vector<std::byte> bytes = bake::policy::encode_policy(d);
  s.data = bytes;
  auto back = control::decode_policy(s);
  REQUIRE_MESSAGE(back.ok(), back.error().message);
  return *back;
}

void check_same(const control::PolicyDesc& a, const control::PolicyDesc& b) {
  CHECK(a.model == b.model);
  CHECK(a.model_fingerprint == b.model_fingerprint);
  CHECK(a.task == b.task);
  CHECK(a.task_dims == b.task_dims);
  CHECK(a.latent_dim == b.latent_dim);
  CHECK(a.grid == b.grid);
  CHECK(a.grid_min == b.grid_min);
  CHECK(a.grid_max == b.grid_max);
  CHECK(a.periodic == b.periodic);
  CHECK(a.params.kappa == b.params.kappa);
  CHECK(a.params.c_y == b.params.c_y);
  CHECK(a.params.velocity_scale == b.params.velocity_scale);
  CHECK(a.params.dynamics_floor == b.params.dynamics_floor);
  CHECK(a.strike_speed == b.strike_speed);
  CHECK(a.strike_chain == b.strike_chain);
  CHECK(a.samples == b.samples);
  CHECK(a.values == b.values);
}

}  // namespace

TEST_CASE("golden PLCY v2: the encoder reproduces the checked-in strike policy byte for byte") {
  const auto dir = std::filesystem::path(test::source_dir()) / "tests" / "golden";
  Golden g = golden_model();
  const control::PolicyDesc d = strike_desc(g.model);
  bake::PackWriter w;
  for (const PackSection& s : g.pack.sections()) {
    REQUIRE(w.add_section(s.tag, s.version, s.name, std::vector<std::byte>(s.data.begin(), s.data.end())).ok());
  }
  REQUIRE(bake::policy::add_policy(w, "tiny_strike", d).ok());
  const std::vector<std::byte> bytes = w.bytes();
  const auto path = dir / "pack_v1_plcy_v2.anpk.hex";
  if (std::getenv("ANIMA_UPDATE_GOLDEN")) {
    const std::string text = test::to_hex_lines(bytes);
    const auto* p = reinterpret_cast<const std::byte*>(text.data());
    REQUIRE(bake::write_file_atomic(path.string(), std::vector<std::byte>(p, p + text.size())).ok());
    MESSAGE("wrote " << path.string());
    return;
  }
  std::vector<std::byte> stored;
  REQUIRE_MESSAGE(test::read_hex_file(path, stored), path.string() << ": missing or not hex");
  CHECK_MESSAGE(stored == bytes, "the PLCY v2 encoding must not change (docs/pack-format.md, versioning)");
  // It opens with the default registry (validated against its LATM), decodes value by value
  // and binds to its model.
  auto pack = Pack::open(stored);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto back = control::read_policy(*pack, "tiny_strike");
  REQUIRE(back.ok());
  check_same(*back, d);
  CHECK(control::Policy::create(g.model, *back).ok());
}

TEST_CASE("PLCY v2 round trip: heading and strike policies; bad strike fields are refused") {
  Golden g = golden_model();
  const control::PolicyDesc strike = strike_desc(g.model);
  check_same(round_trip(strike), strike);
  control::PolicyDesc heading = strike;
  heading.task = control::TaskKind::kHeading;
  heading.task_dims = 1;
  heading.grid = {4, 1};
  heading.grid_min = {-3.0f, 0.0f};
  heading.grid_max = {3.0f, 0.0f};
  heading.periodic = {1, 0};
  heading.strike_speed = 0.0f;
  heading.strike_chain.clear();
  heading.values.resize(3 * 4);
  check_same(round_trip(heading), heading);
  CHECK(control::Policy::create(g.model, heading).ok());

  // Policy::create: a heading policy has no chain; a strike chain starts at the root, increases
  // and stays inside the model's joints; a strike has two task dims.
  control::PolicyDesc bad = heading;
  bad.strike_chain = {0, 1};
  CHECK_FALSE(control::Policy::create(g.model, bad).ok());
  for (const std::vector<int32_t>& chain : {std::vector<int32_t>{}, std::vector<int32_t>{1, 2},
                                            std::vector<int32_t>{0, 2, 1}, std::vector<int32_t>{0, 99}}) {
    bad = strike;
    bad.strike_chain = chain;
    auto r = control::Policy::create(g.model, bad);
    CHECK_FALSE(r.ok());
    if (!r.ok()) CHECK(r.error().message.find("policy '") == 0);
  }
  bad = strike;
  bad.strike_speed = -1.0f;
  CHECK_FALSE(control::Policy::create(g.model, bad).ok());
  // The encoder refuses what the decoder would: a chain longer than 16 joints.
  bad = strike;
  bad.strike_chain.assign(17, 0);
  bake::PackWriter w;
  CHECK_FALSE(bake::policy::add_policy(w, "bad", bad).ok());
  // A v1 payload cannot hold a strike policy: task kind 1 is refused under version 1.
  PackSection v1;
  v1.tag = control::kSectionPolicy;
  v1.version = 1;
  v1.name = "p";
  const std::vector<std::byte> bytes = bake::policy::encode_policy(strike);
  v1.data = bytes;
  auto r = control::decode_policy(v1);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("task kind") != std::string::npos);
}
