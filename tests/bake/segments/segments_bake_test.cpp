// Segment database builds: clustering, cuts, tempo, the SEGD codec (round trip, golden bytes,
// corruption) and the anima-bake segments / interpret commands with their errors.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "anima/bake/import.h"
#include "anima/bake/pack_writer.h"
#include "anima/bake/segments/build.h"
#include "anima/core/pack.h"
#include "anima/core/pose.h"
#include "anima/registry/registry.h"
#include "anima/segments/interpret.h"
#include "../../test_util.h"

using namespace anima;
using namespace anima::test;
namespace bs = anima::bake::segments;
namespace sg = anima::segments;

namespace {

Transform spine() {
  Transform t;
  t.translation = {0.0f, 0.5f, 0.0f};
  return t;
}

// Two hand-made segments with values exactly representable in binary (the golden file's content).
bs::BuiltDatabase sample_database() {
  bs::BuiltDatabase b;
  b.db.kind = sg::ControlKind::kWalkHips;
  b.db.clip_set = "tiny";
  b.db.sample_rate = 30.0f;
  b.db.control_points = 2;
  b.db.target_points = 4;
  b.db.hip_separation = 0.25f;
  b.db.cluster_threshold = 0.5f;
  b.db.raw_instances = 3;
  for (uint32_t s = 0; s < 2; ++s) {
    sg::Segment g;
    g.clip = 0;
    g.start = s * 2;
    g.frames = 3;
    g.members = s + 1;
    g.label = s + 1;
    for (int i = 0; i < 3 * 6; ++i) g.control.push_back(float(i) * 0.125f + float(s));
    for (int i = 0; i < 3 * 12; ++i) g.target.push_back(float(i) * 0.0625f - float(s));
    g.annotations = {sg::kLeftFootContact, uint8_t(sg::kLeftFootContact | sg::kRightFootContact),
                     sg::kRightFootContact};
    b.db.segments.push_back(g);
  }
  std::vector<Transform> keys;
  for (int f = 0; f < 5; ++f) {
    Transform t;
    t.translation = {0.0f, 1.0f, float(f) * 0.25f};
    keys.push_back(t);
    keys.push_back(spine());
  }
  b.clips.name = "tiny";
  b.clips.skeleton = "tiny";
  b.clips.clips.push_back(std::move(Clip::create("walk", 30.0f, 2, keys).value()));
  return b;
}

Skeleton sample_skeleton() {
  return std::move(Skeleton::create({"Hips", "Spine"}, {-1, 0}, {Transform{}, spine()}).value());
}

}  // namespace

TEST_CASE("segments bake: complete linkage keeps every pair in a cluster within the threshold") {
  // Points on a line: 0, 1, 2, 10, 11. Single linkage would chain 0-1-2 at threshold 1; complete
  // linkage needs 2 for that cluster.
  const float x[5] = {0, 1, 2, 10, 11};
  std::vector<float> d(25);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) d[size_t(i * 5 + j)] = std::abs(x[i] - x[j]);
  }
  auto c1 = bs::complete_linkage(d, 5, 1.0f);
  CHECK(c1 == std::vector<int>{0, 0, 1, 2, 2});  // {0,1} merged first; 2 cannot join (distance 2)
  auto c2 = bs::complete_linkage(d, 5, 2.0f);
  CHECK(c2 == std::vector<int>{0, 0, 0, 1, 1});
  auto c3 = bs::complete_linkage(d, 5, 0.0f, 2);  // exactly two clusters, whatever the threshold
  CHECK(c3 == std::vector<int>{0, 0, 0, 1, 1});
  CHECK(bs::complete_linkage(d, 5, 0.5f) == std::vector<int>{0, 1, 2, 3, 4});
}

TEST_CASE("segments bake: footplant and beat cuts") {
  using sg::kLeftFootContact;
  using sg::kRightFootContact;
  const std::vector<uint8_t> c = {kLeftFootContact, kLeftFootContact, 0, kRightFootContact,
                                  kRightFootContact | kLeftFootContact, kLeftFootContact, 0,
                                  kRightFootContact};
  CHECK(bs::footplant_cuts(c) == std::vector<int>{3, 4, 7});
  // 120 bpm: two beats = 1 s = 30 frames; offset 0.5 s.
  CHECK(bs::beat_cuts(120.0f, 0.5f, 100, 30.0f) == std::vector<int>{15, 45, 75});
  CHECK(bs::beat_cuts(0.0f, 0.0f, 100, 30.0f).empty());
  // Tempo detection: two feet stepping alternately every 0.4 s (four beats = 1.6 s -> 150 bpm).
  const float rate = 30.0f;
  std::vector<float> feet;
  for (int f = 0; f < 600; ++f) {
    const float t = float(f) / rate;
    for (int k = 0; k < 2; ++k) {
      const float phase = std::fmod(t + 0.8f * float(k), 1.6f);
      const float lift = phase < 0.4f ? std::sin(float(M_PI) * phase / 0.4f) : 0.0f;
      feet.insert(feet.end(), {0.2f * float(k), 0.1f * lift, 0.3f * lift});
    }
  }
  const bs::Tempo tempo = bs::detect_tempo(feet, 2, rate);
  CHECK(tempo.bpm == doctest::Approx(150.0f).epsilon(0.03));
}

TEST_CASE("segments bake: SEGD round trip, golden bytes, registry dump and corruption") {
  const bs::BuiltDatabase b = sample_database();
  auto bytes = bs::database_pack(sample_skeleton(), b);
  REQUIRE(bytes.ok());
  const auto golden = std::filesystem::path(source_dir()) / "tests/golden/pack_v1_segd_v1.anpk.hex";
  if (std::getenv("ANIMA_UPDATE_GOLDEN")) {
    const std::string text = to_hex_lines(*bytes);
    const auto* p = reinterpret_cast<const std::byte*>(text.data());
    REQUIRE(bake::write_file_atomic(golden.string(), std::vector<std::byte>(p, p + text.size())).ok());
  }
  std::vector<std::byte> stored;
  REQUIRE(read_hex_file(golden, stored));
  CHECK_MESSAGE(stored == *bytes, "the SEGD v1 writer must keep producing the golden bytes");
  auto pack = Pack::open(stored, &default_section_registry());
  REQUIRE(pack.ok());
  auto db = sg::read_segment_database(*pack);
  REQUIRE(db.ok());
  CHECK(db->clip_set == "tiny");
  CHECK(db->hip_separation == 0.25f);
  CHECK(db->raw_instances == 3);
  REQUIRE(db->segments.size() == 2);
  CHECK(db->segments[1].control == b.db.segments[1].control);
  CHECK(db->segments[1].target == b.db.segments[1].target);
  CHECK(db->segments[1].annotations == b.db.segments[1].annotations);
  CHECK(db->segments[1].members == 2);
  const auto dir = scratch_dir("segments_bake");
  write_text(dir / "tiny.anpk", std::string(reinterpret_cast<const char*>(stored.data()), stored.size()));
  const BakeRun dump = run_bake("dump " + (dir / "tiny.anpk").string(), dir);
  CHECK(dump.status == 0);
  CHECK(dump.out.find("segment database, walk hips control, 2 segments (clusters of 3 instances") != std::string::npos);
  // Every truncation and single-byte damage of the SEGD payload is refused or decodes to a valid
  // database: never a crash.
  const PackSection* s = pack->find(sg::kSectionSegments);
  REQUIRE(s);
  std::vector<std::byte> payload(s->data.begin(), s->data.end());
  for (size_t cut = 0; cut < payload.size(); ++cut) {
    PackSection copy = *s;
    copy.data = std::span<const std::byte>(payload.data(), cut);
    CHECK_FALSE(sg::decode_segment_database(copy).ok());
  }
  int refused = 0;
  for (size_t at = 0; at < payload.size(); ++at) {
    std::vector<std::byte> damaged = payload;
    damaged[at] = std::byte(uint8_t(damaged[at]) ^ 0xA5);
    PackSection copy = *s;
    copy.data = damaged;
    auto r = sg::decode_segment_database(copy);
    refused += !r.ok();
    if (r.ok()) CHECK(sg::check_segment_database(*r).ok());
  }
  CHECK(refused > 0);
  PackSection truncated = *s;
  truncated.data = s->data.first(s->data.size() - 5);
  auto t = sg::decode_segment_database(truncated);
  REQUIRE_FALSE(t.ok());
  CHECK(t.error().message.find("section SEGD 'tiny'") == 0);
}

TEST_CASE("anima-bake segments and interpret: default content end to end, and one-line errors") {
  const auto dir = scratch_dir("segments_cmd");
  // A walk performed along an S curve at 1.3 m/s.
  std::string csv = "t,x,z\n";
  for (int i = 0; i <= 240; ++i) {
    const double t = i / 30.0;
    csv += std::to_string(t) + "," + std::to_string(0.8 * std::sin(t * 0.6)) + "," + std::to_string(1.3 * t) + "\n";
  }
  write_text(dir / "path.csv", csv);
  const auto out = dir / "walk.glb";
  BakeRun r = run_bake("interpret --path " + (dir / "path.csv").string() + " -o " + out.string(), dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find("anima-bake interpret: wrote") != std::string::npos);
  auto asset = bake::import_file(out.string());
  REQUIRE(asset.ok());
  REQUIRE(asset->clips.size() == 1);
  CHECK(asset->clips[0].duration() == doctest::Approx(8.0f).epsilon(0.01));
  // The character ends where the path ends (the root joint's ground position).
  const Transform last = asset->clips[0].frame(asset->clips[0].frame_count() - 1)[0];
  CHECK(std::hypot(last.translation.x - 0.8 * std::sin(8 * 0.6), last.translation.z - 1.3 * 8) < 0.3);

  struct Bad {
    std::string text, message;
  };
  const Bad bad[] = {
      {"", "empty file"},
      {"time,x,y\n0,0,0\n", "expected the header 't,x,z'"},
      {"t,x,z\n0,0,0\n0.1,0,zz\n", ":3: expected three numbers"},
      {"t,x,z\n0,0,0\n0,0,1\n", ":3: t must increase"},
      {"t,x,z\n0,0,0\n", "needs at least two rows"},
      {"t,x,z\n0,0,0\n0.1,nan,0\n", "expected three numbers"},
      {"t,x,z\n0,0,0\n0.1,0,0,4\n", "expected three numbers"},
  };
  for (const Bad& b : bad) {
    write_text(dir / "bad.csv", b.text);
    std::filesystem::remove(dir / "bad.glb");
    r = run_bake("interpret --path " + (dir / "bad.csv").string() + " -o " + (dir / "bad.glb").string(), dir);
    CHECK(r.status == 1);
    CHECK_MESSAGE(r.err.find(b.message) != std::string::npos, r.err);
    CHECK(r.err.rfind("anima-bake interpret: ", 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_FALSE(std::filesystem::exists(dir / "bad.glb"));
  }
  r = run_bake("interpret --leader x.bvh -o " + (dir / "bad.glb").string(), dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("needs a dance database") != std::string::npos);
  r = run_bake("segments --walk " + (dir / "path.csv").string() + " -o " + (dir / "db.anpk").string(), dir);
  CHECK(r.status == 1);
  CHECK(r.err.rfind("anima-bake segments: ", 0) == 0);
  CHECK_FALSE(std::filesystem::exists(dir / "db.anpk"));
  r = run_bake("segments --dance a.bvh -o " + (dir / "db.anpk").string(), dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("in pairs") != std::string::npos);
}

TEST_CASE("anima-bake interpret: the constraints module's foot cleanup keeps planted feet planted") {
  const auto dir = scratch_dir("segments_cleanup");
  // 4 s straight, then a 3 m-radius left curve, 1.2 m/s (the path of docs/segments.md).
  std::string csv = "t,x,z\n";
  for (int i = 0; i <= 300; ++i) {
    const double t = i / 30.0, s = 1.2 * t;
    const double x = s < 4.8 ? 0.0 : 3.0 - 3.0 * std::cos((s - 4.8) / 3.0);
    const double z = s < 4.8 ? s : 4.8 + 3.0 * std::sin((s - 4.8) / 3.0);
    csv += std::to_string(t) + "," + std::to_string(x) + "," + std::to_string(z) + "\n";
  }
  write_text(dir / "path.csv", csv);
  const std::string path = (dir / "path.csv").string();
  BakeRun r = run_bake("interpret --path " + path + " --quiet --no-foot-cleanup -o " + (dir / "raw.glb").string(), dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  r = run_bake("interpret --path " + path + " -o " + (dir / "clean.glb").string(), dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find("foot cleanup: floor") != std::string::npos);
  auto raw = bake::import_file((dir / "raw.glb").string());
  auto clean = bake::import_file((dir / "clean.glb").string());
  REQUIRE(raw.ok());
  REQUIRE(clean.ok());
  const Skeleton& s = raw->skeleton;
  const Clip& a = raw->clips.at(0);
  const Clip& b = clean->clips.at(0);
  REQUIRE(a.frame_count() == b.frame_count());
  // Toes: joints named like toe whose parent is not.
  std::vector<int> toes;
  const auto is_toe = [&](int j) {
    std::string n = s.names()[size_t(j)];
    std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return n.find("toe") != std::string::npos;
  };
  for (int j = 0; j < s.joint_count(); ++j) {
    if (is_toe(j) && !(s.parents()[size_t(j)] >= 0 && is_toe(s.parents()[size_t(j)]))) toes.push_back(j);
  }
  REQUIRE(toes.size() == 2);
  // Contact frames as motion_stats.py finds them, in the uncleaned motion: the toe within 3.4 cm
  // of its lowest height and slower than 0.25 m/s. Slide = horizontal toe travel per such frame.
  std::vector<Transform> m0(size_t(s.joint_count())), m1(size_t(s.joint_count()));
  std::vector<glm::vec3> ra, rb;
  float lowest = 1e9f;
  for (int f = 0; f < a.frame_count(); ++f) {
    fk_transforms(s, a.frame(f), m0);
    fk_transforms(s, b.frame(f), m1);
    for (int t : toes) {
      ra.push_back(m0[size_t(t)].translation), rb.push_back(m1[size_t(t)].translation);
      lowest = std::min(lowest, ra.back().y);
    }
  }
  double before = 0, after = 0;
  int n = 0;
  for (size_t i = toes.size(); i < ra.size(); ++i) {
    const glm::vec3 p = ra[i - toes.size()], q = ra[i];
    const float slide0 = glm::length(glm::vec2(q.x - p.x, q.z - p.z));
    if (q.y - lowest < 0.034f && slide0 * a.sample_rate() < 0.25f) {
      before += slide0;
      after += glm::length(glm::vec2(rb[i].x - rb[i - toes.size()].x, rb[i].z - rb[i - toes.size()].z));
      ++n;
    }
  }
  REQUIRE(n > 100);
  MESSAGE("toe slide " << 100.0 * before / n << " -> " << 100.0 * after / n << " cm per contact frame over " << n);
  CHECK(100.0 * before / n > 0.1);   // the assembly skates (stretched, blended segments): 0.21
  CHECK(100.0 * after / n < 0.1);    // 0.047 cm with the cleanup
  CHECK(after < 0.4 * before);
}
