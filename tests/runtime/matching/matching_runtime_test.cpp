// Runtime matching module: inertialization, spring trajectories, the feature database's decoding
// and its two search modes.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "../../alloc_counter.h"
#include "../../test_util.h"
#include "anima/character/frame.h"
#include "anima/character/inertialize.h"
#include "anima/core/payload.h"
#include "anima/matching/database.h"
#include "anima/matching/trajectory.h"
#include "anima/registry/registry.h"
#include "match_sample.h"

using namespace anima;
using namespace anima::matching;

namespace {

std::vector<Transform> pose_of(float x, float angle, int joints) {
  std::vector<Transform> p(static_cast<size_t>(joints));
  for (int j = 0; j < joints; ++j) {
    p[static_cast<size_t>(j)].translation = glm::vec3(x + 0.1f * j, 1.0f, -x);
    p[static_cast<size_t>(j)].rotation =
        glm::angleAxis(angle + 0.05f * j, glm::normalize(glm::vec3(0.2f, 1.0f, 0.1f)));
  }
  return p;
}

// A random database with clustered features (so boxes prune) over `ranges` ranges.
MatchDatabaseDesc random_desc(int entries, uint32_t seed) {
  MatchDatabaseDesc d;
  d.skeleton = "s";
  d.clip_set = "c";
  d.left_foot = "l";
  d.right_foot = "r";
  d.hip = "h";
  d.mean.assign(kFeatureCount, 0.0f);
  d.scale.assign(kFeatureCount, 1.0f);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  Features walk{};
  for (int e = 0; e < entries; ++e) {
    for (float& x : walk) x += 0.2f * n(rng);  // a random walk: neighbours are close, like clips
    d.features.insert(d.features.end(), walk.begin(), walk.end());
  }
  d.contacts.assign(static_cast<size_t>(entries), 0);
  if (entries < 2) {
    d.ranges = {{"a", 0, entries, true}};
  } else {
    d.ranges = {{"a", 0, entries / 2, true}, {"b", 0, entries - entries / 2, false}};
  }
  return d;
}

}  // namespace

TEST_CASE("inertialize: a transition keeps the output continuous and the offset decays away") {
  const int joints = 4;
  Inertializer inert(joints);
  inert.half_life = 0.1f;
  const float dt = 1.0f / 60.0f;
  // The source animation moves at constant speed; the target jumps 0.5 m and 0.8 rad away.
  std::vector<Transform> pose;
  for (int f = 0; f < 10; ++f) {
    pose = pose_of(0.01f * f, 0.0f, joints);
    inert.apply(dt, pose);
  }
  const std::vector<Transform> shown = pose;
  const auto target = pose_of(0.5f, 0.8f, joints), target_prev = pose_of(0.49f, 0.8f, joints);
  inert.transition(target, target_prev, dt);
  std::vector<Transform> out = target;
  inert.apply(0.0f, out);  // no time passed: exactly what the character showed
  for (int j = 0; j < joints; ++j) {
    CHECK(glm::length(out[j].translation - shown[j].translation) < 1e-5f);
    CHECK(quat_angle_between(out[j].rotation, shown[j].rotation) < 1e-4f);
  }
  CHECK(inert.max_translation_offset() == doctest::Approx(0.41f * std::sqrt(2.0f)).epsilon(0.01));
  CHECK(inert.max_rotation_offset() == doctest::Approx(0.8f).epsilon(0.01));
  // One frame later the step is of the source's velocity order, not the 0.5 m jump.
  std::vector<Transform> next = target;
  inert.apply(dt, next);
  CHECK(glm::length(next[0].translation - out[0].translation) < 0.03f);
  // After 5 half-lives under 1 % is left, after 20 nothing visible.
  for (int f = 0; f < 30; ++f) {
    std::vector<Transform> p = target;
    inert.apply(dt, p);
  }
  CHECK(inert.max_translation_offset() < 0.01f * 0.58f);
  for (int f = 0; f < 90; ++f) {
    std::vector<Transform> p = target;
    inert.apply(dt, p);
  }
  CHECK(inert.max_translation_offset() < 1e-4f);
  CHECK(inert.max_rotation_offset() < 1e-4f);
}

TEST_CASE("inertialize: apply and transition allocate nothing; mismatched spans do nothing") {
  Inertializer inert(5);
  auto a = pose_of(0.0f, 0.0f, 5), b = pose_of(1.0f, 1.0f, 5), wrong = pose_of(0.0f, 0.0f, 4);
  inert.apply(0.01f, a);
  const long before = test::allocation_count();
  for (int i = 0; i < 100; ++i) {
    inert.transition(b, b, 0.01f);
    inert.apply(0.01f, a);
  }
  const long after = test::allocation_count();
  CHECK(test::allocation_counter_works());
  CHECK(after == before);
  const auto kept = wrong;
  inert.apply(0.01f, wrong);
  CHECK(wrong[0].translation == kept[0].translation);
}

TEST_CASE("springs: the trajectory reaches the goal velocity and facing, the short way round") {
  TrajectoryState s;
  s.yaw = 3.0f;
  TrajectoryGoal g{{1.0f, 0.0f}, -3.0f};  // 0.28 rad away across +-pi
  const TrajectoryState late = predict_state(s, g, 0.27f, 0.27f, 5.0f);
  CHECK(glm::length(late.velocity - g.velocity) < 1e-4f);
  CHECK(std::abs(wrap_angle(late.yaw - g.yaw)) < 1e-4f);
  const TrajectoryState mid = predict_state(s, g, 0.27f, 0.27f, 0.1f);
  CHECK(std::abs(wrap_angle(mid.yaw - 3.0f)) < 0.29f);  // moved towards +pi, not through 0
  CHECK(std::abs(mid.yaw) > 2.8f);
  // Displacement is the integral of the velocity: its finite difference matches.
  for (float t : {0.1f, 0.4f, 1.0f}) {
    const float h = 1e-3f;
    const glm::vec2 d =
        (predict_displacement(s, g, 0.27f, t + h) - predict_displacement(s, g, 0.27f, t - h)) /
        (2 * h);
    CHECK(glm::length(d - predict_state(s, g, 0.27f, 0.27f, t).velocity) < 2e-3f);
  }
  // From rest, after a long time the character has covered goal * t minus the spring's lag.
  const glm::vec2 far = predict_displacement(s, g, 0.27f, 10.0f);
  CHECK(far.x == doctest::Approx(10.0f - 2.0f / half_life_to_y(0.27f)).epsilon(1e-3));
}

TEST_CASE("match database: the bounding-box search returns exactly the brute-force answer") {
  for (int entries : {1, 17, 64, 65, 1000, 5000}) {
    auto db = MatchDatabase::create(random_desc(entries, 7u + static_cast<uint32_t>(entries)));
    REQUIRE(db.ok());
    std::mt19937 rng(11);
    std::normal_distribution<float> n(0.0f, 2.0f);
    std::uniform_int_distribution<int> pick(0, entries - 1);
    for (int q = 0; q < 200; ++q) {
      Features query{};
      if (q % 2) {
        const auto f = db->features(pick(rng));
        std::copy(f.begin(), f.end(), query.begin());
        for (float& x : query) x += 0.05f * n(rng);
      } else {
        for (float& x : query) x = n(rng);
      }
      const SearchResult a = db->search(query, SearchMode::kAccelerated);
      const SearchResult b = db->search(query, SearchMode::kBruteForce);
      REQUIRE(a.entry == b.entry);
      REQUIRE(a.cost == b.cost);
      REQUIRE(a.entry >= 0);
    }
  }
  // An exact entry is found with cost 0.
  auto db = MatchDatabase::create(random_desc(3000, 3));
  REQUIRE(db.ok());
  Features query{};
  const auto f = db->features(1234);
  std::copy(f.begin(), f.end(), query.begin());
  CHECK(db->search(query).entry == 1234);
  CHECK(db->search(query).cost == 0.0f);
  CHECK(db->range_of(0) == 0);
  CHECK(db->range_of(1499) == 0);
  CHECK(db->range_of(1500) == 1);
  CHECK(db->range_start(1) == 1500);
}

TEST_CASE("match database: normalisation is (raw - mean) / scale * block weight") {
  auto desc = test::sample_match_desc();
  auto db = MatchDatabase::create(desc);
  REQUIRE(db.ok());
  Features raw{};
  for (int k = 0; k < kFeatureCount; ++k) raw[k] = 1.0f;
  db->normalize(raw, kTrajectoryFirst, kFeatureCount);
  CHECK(raw[0] == 1.0f);  // outside the range: untouched
  CHECK(raw[15] == doctest::Approx((1.0f - desc.mean[15]) / desc.scale[15] * 1.0f));
  CHECK(raw[21] == doctest::Approx((1.0f - desc.mean[21]) / desc.scale[21] * 1.5f));
}

TEST_CASE("match database: create refuses inconsistent descriptions") {
  auto check = [](auto edit, const char* what) {
    auto d = test::sample_match_desc();
    edit(d);
    auto db = MatchDatabase::create(d);
    REQUIRE_FALSE(db.ok());
    CHECK_MESSAGE(db.error().message.find(what) != std::string::npos, db.error().message);
  };
  check([](MatchDatabaseDesc& d) { d.features.pop_back(); }, "feature array size");
  check([](MatchDatabaseDesc& d) { d.features[3] = NAN; }, "finite");
  check([](MatchDatabaseDesc& d) { d.scale[2] = 0.0f; }, "scales");
  check([](MatchDatabaseDesc& d) { d.ranges[0].count = 2; }, "ranges cover 2");
  check([](MatchDatabaseDesc& d) { d.horizons = {1.0f, 0.5f, 2.0f}; }, "increase");
  check([](MatchDatabaseDesc& d) { d.weights[1] = -1.0f; }, "weights");
  check([](MatchDatabaseDesc& d) { d.contacts[0] = 9; }, "contact");
  check([](MatchDatabaseDesc& d) { d.sample_rate = 0.0f; }, "sample rate");
  check([](MatchDatabaseDesc& d) { d.hip.clear(); }, "joint names");
}

TEST_CASE("match database: the golden MTCH v1 pack opens through the registry and decodes") {
  std::vector<std::byte> bytes;
  REQUIRE(test::read_hex_file(
      std::filesystem::path(test::source_dir()) / "tests/golden/pack_v1_mtch_v1.anpk.hex", bytes));
  auto pack = Pack::open(bytes, &default_section_registry());
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto db = read_match_database(*pack);
  REQUIRE(db.ok());
  const auto want = test::sample_match_desc();
  const MatchDatabaseDesc& d = db->desc();
  CHECK(d.skeleton == want.skeleton);
  CHECK(d.clip_set == want.clip_set);
  CHECK(d.left_foot == want.left_foot);
  CHECK(d.right_foot == want.right_foot);
  CHECK(d.hip == want.hip);
  CHECK(d.sample_rate == want.sample_rate);
  CHECK(d.horizons == want.horizons);
  CHECK(d.weights == want.weights);
  REQUIRE(d.ranges.size() == 1);
  CHECK(d.ranges[0].clip == "walk");
  CHECK(d.ranges[0].count == 3);
  CHECK_FALSE(d.ranges[0].looping);
  CHECK(d.mean == want.mean);
  CHECK(d.scale == want.scale);
  CHECK(d.features == want.features);
  CHECK(d.contacts == want.contacts);

  // Every truncation of the payload is refused with a message, none crashes.
  const PackSection* s = pack->find(kSectionMatchDatabase);
  REQUIRE(s);
  for (size_t cut = 0; cut < s->data.size(); cut += 3) {
    PackSection t = *s;
    t.data = s->data.first(cut);
    auto r = read_match_database(t);
    CHECK_FALSE(r.ok());
  }
  // A damaged count is refused before anything is allocated.
  std::vector<std::byte> payload(s->data.begin(), s->data.end());
  PackSection t = *s;
  const size_t entries_at = 4 + 9 + 4 + 5 + 4 + 7 + 4 + 8 + 4 + 4 + 4 * 4 + 4 * 5 + 4 + 4;
  payload[entries_at + 3] = std::byte{0x7f};
  t.data = payload;
  auto r = read_match_database(t);
  REQUIRE_FALSE(r.ok());
  CHECK_MESSAGE(
      r.error().message.find("section MTCH 'mannequin': entry count") != std::string::npos,
      r.error().message);
}
