// The PLCY golden files. tests/golden/pack_v1_plcy_v3.anpk.hex holds the golden LATM pack
// (pack_v1_latm_v1: SKEL 'mannequin', LATM 'tiny') plus PLCY v3 'tiny_strike', a strike policy
// with a small pose-variance expansion bound to 'tiny'; this test rebuilds it from the values
// below and checks the checked-in bytes (with ANIMA_UPDATE_GOLDEN=1 it writes the file once,
// tests/golden/README.md). PLCY v2 (pack_v1_plcy_v2.anpk.hex, the same policy without the
// expansion) and v1 (pack_v1_plcy_v1.anpk.hex, heading only) are no longer written; the runtime
// still reads them (v1: tests/runtime/control). Also: encode/decode round trips of both task
// kinds, and hostile expansion blocks.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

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

// strike_desc with a degree-2 expansion around frames 0 and 2 (PLCY v3's block).
control::PolicyDesc expanded_desc(const latent::LatentModel& model) {
  control::PolicyDesc d = strike_desc(model);
  control::PoseExpansion& pe = d.pose_expansion;
  pe.degree = 2;
  pe.radius = 0.5f;
  pe.anchors = {0, 2};
  const int terms = control::pose_expansion_terms(d.latent_dim, 2);
  for (int j = 0; j < 2 * terms; ++j) pe.coefficients.push_back(1e-3 * double(j + 1) - 0.25 * double(j % 3));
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
  CHECK(a.pose_expansion.degree == b.pose_expansion.degree);
  CHECK(a.pose_expansion.radius == b.pose_expansion.radius);
  CHECK(a.pose_expansion.anchors == b.pose_expansion.anchors);
  CHECK(a.pose_expansion.coefficients == b.pose_expansion.coefficients);
}

}  // namespace

TEST_CASE("golden PLCY v3: the encoder reproduces the checked-in strike policy byte for byte") {
  const auto dir = std::filesystem::path(test::source_dir()) / "tests" / "golden";
  Golden g = golden_model();
  const control::PolicyDesc d = expanded_desc(g.model);
  bake::PackWriter w;
  for (const PackSection& s : g.pack.sections()) {
    REQUIRE(w.add_section(s.tag, s.version, s.name, std::vector<std::byte>(s.data.begin(), s.data.end())).ok());
  }
  REQUIRE(bake::policy::add_policy(w, "tiny_strike", d).ok());
  const std::vector<std::byte> bytes = w.bytes();
  const auto path = dir / "pack_v1_plcy_v3.anpk.hex";
  if (std::getenv("ANIMA_UPDATE_GOLDEN")) {
    const std::string text = test::to_hex_lines(bytes);
    const auto* p = reinterpret_cast<const std::byte*>(text.data());
    REQUIRE(bake::write_file_atomic(path.string(), std::vector<std::byte>(p, p + text.size())).ok());
    MESSAGE("wrote " << path.string());
    return;
  }
  std::vector<std::byte> stored;
  REQUIRE_MESSAGE(test::read_hex_file(path, stored), path.string() << ": missing or not hex");
  CHECK_MESSAGE(stored == bytes, "the PLCY v3 encoding must not change (docs/pack-format.md, versioning)");
  // It opens with the default registry (validated against its LATM), decodes value by value
  // and binds to its model.
  auto pack = Pack::open(stored);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto back = control::read_policy(*pack, "tiny_strike");
  REQUIRE(back.ok());
  check_same(*back, d);
  auto bound = control::Policy::create(g.model, *back);
  REQUIRE_MESSAGE(bound.ok(), bound.error().message);
  CHECK(bound->pose_expansion_active());
  CHECK(bound->expansion_points().size() == size_t(2 * g.model.latent_dim()));
}

TEST_CASE("golden PLCY v2 still decodes: the same strike policy, no expansion") {
  const auto dir = std::filesystem::path(test::source_dir()) / "tests" / "golden";
  Golden g = golden_model();
  std::vector<std::byte> stored;
  REQUIRE(test::read_hex_file(dir / "pack_v1_plcy_v2.anpk.hex", stored));
  auto pack = Pack::open(stored);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  CHECK(pack->find(control::kSectionPolicy, "tiny_strike")->version == 2);
  auto back = control::read_policy(*pack, "tiny_strike");
  REQUIRE(back.ok());
  check_same(*back, strike_desc(g.model));
  auto bound = control::Policy::create(g.model, *back);
  REQUIRE(bound.ok());
  CHECK_FALSE(bound->pose_expansion_active());
}

TEST_CASE("PLCY v3 expansion block: truncated and hostile blocks are refused with a message") {
  Golden g = golden_model();
  const control::PolicyDesc d = expanded_desc(g.model);
  check_same(round_trip(d), d);
  control::PolicyDesc none = d;
  none.pose_expansion = {};
  // The block starts where a degree-0 encoding's 16-byte block (degree, count, radius, pad) does.
  const size_t block = bake::policy::encode_policy(none).size() - 16;
  const std::vector<std::byte> good = bake::policy::encode_policy(d);
  auto decode = [](const std::vector<std::byte>& bytes) {
    PackSection s;
    s.tag = control::kSectionPolicy;
    s.version = control::kPolicySectionVersion;
    s.name = "p";
    s.data = bytes;
    return control::decode_policy(s);
  };
  REQUIRE(decode(good).ok());
  for (size_t cut = block; cut < good.size(); cut += 7) {
    auto r = decode(std::vector<std::byte>(good.begin(), good.begin() + std::ptrdiff_t(cut)));
    CHECK_FALSE(r.ok());
    if (!r.ok()) CHECK(r.error().message.find("PLCY") != std::string::npos);
  }
  auto patched = [&](size_t at, const void* v, size_t n) {
    std::vector<std::byte> b = good;
    std::memcpy(b.data() + at, v, n);
    return decode(b);
  };
  const uint32_t degree17 = 17, huge = 0x7fffffffu, zero = 0;
  const float nan = std::nanf(""), negative = -1.0f;
  const int32_t back = 0;  // anchors 0, 0: not increasing
  const double inf = INFINITY;
  const size_t coefficients = block + 32;  // header (12 bytes), anchors at +12 and +16, pad
  for (auto r : {patched(block, &degree17, 4), patched(block + 4, &huge, 4), patched(block + 4, &zero, 4),
                 patched(block + 8, &nan, 4), patched(block + 8, &negative, 4),
                 patched(block + 16, &back, 4), patched(coefficients + 8, &inf, 8)}) {
    CHECK_FALSE(r.ok());
    if (!r.ok()) CHECK(r.error().message.find("expansion") != std::string::npos);
  }
  // Degree 0 with anchors, trailing bytes: refused.
  CHECK_FALSE(patched(block, &zero, 4).ok());
  std::vector<std::byte> longer = good;
  longer.resize(longer.size() + 16);
  CHECK_FALSE(decode(longer).ok());
  // Policy::create: anchors beyond the model's frames.
  control::PolicyDesc bad = d;
  bad.pose_expansion.anchors = {0, g.model.frame_count()};
  CHECK_FALSE(control::Policy::create(g.model, bad).ok());
}

TEST_CASE("PLCY v3 round trip: heading and strike policies; bad strike fields are refused") {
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
