// Pack dump: the text for the golden pack, --full values, and the `anima-bake dump` command's
// output and exit codes.
#include "anima/bake/dump.h"

#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>

#include "../../test_util.h"
#include "anima/bake/pack_writer.h"
#include "sample_content.h"

namespace anima::test {
namespace {

bool has(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

}  // namespace

TEST_CASE("dump: summary of every section of the golden pack") {
  const auto bytes = sample_pack_bytes();
  std::string text;
  auto ok = bake::dump_pack(bytes, {}, text);
  REQUIRE_MESSAGE(ok.ok(), ok.error().message);
  CHECK(has(text, "ANPK format version 1, little-endian, 4 sections, 5296 bytes, file hash 0x"));
  // Section table rows: index, tag, version, name, offset, size, hash.
  CHECK(has(text, "    0  SKEL      1  mannequin         288         400  0x"));
  CHECK(has(text, "    3  XTST      1  notes            5248          43  0x"));
  // Joint tree: indentation by depth, parent, mirror partner, rest transform.
  CHECK(has(text, "section 0 SKEL 'mannequin' (version 1, 400 bytes): skeleton, 7 joints"));
  CHECK(has(text,
            "      LeftArm        1  RightArm          (0.2500, 0.3750, 0.0000)      "
            "(0.6000, 0.0000, 0.0000, 0.8000)"));
  CHECK(has(text, "    RightLeg         0  LeftLeg  "));
  CHECK(has(text, "  hips              -1  (self)  "));
  // Clips: rate, frames, duration, looping, root-motion travel.
  CHECK(has(text, "clip set for skeleton 'mannequin', 3 clips"));
  CHECK(has(text,
            "  walk          30.000        5        0.1333  no    travel 1.000 m (x 0.000, z "
            "1.000), turn 0.0 deg"));
  CHECK(has(text, "  idle          24.000        4        0.1250  yes   none"));
  CHECK(has(text, "turn 14.3 deg"));  // 2 * 0.125 rad
  // Mesh: counts and bounds.
  CHECK(has(text, "6 vertices, 12 indices (4 triangles), colours yes, 7 inverse binds"));
  CHECK(has(text, "bounds min (-0.2500, 0.0000, 0.0000) max (0.2500, 1.5000, 0.1250) (m)"));
  // Unknown section: raw bytes.
  CHECK(has(text, "section 3 XTST 'notes' (version 1, 43 bytes): unknown section type, shown raw"));
  CHECK(has(text, "  000000  75 6e 6b 6e 6f 77 6e 20 73 65 63 74 69 6f 6e 20  |unknown section |"));
  CHECK_FALSE(has(text, "frame 0 (t = "));
}

TEST_CASE("dump --full: every frame, vertex and matrix value") {
  const auto bytes = sample_pack_bytes();
  std::string text;
  REQUIRE(bake::dump_pack(bytes, {.full = true}, text).ok());
  CHECK(has(text, "    frame 4 (t = 0.133333 s)  root x 0.000000 z 1.000000 yaw 0.000000"));
  CHECK(has(text,
            "      LeftArm               t (0.187500, 1.062500, 0.250000)  r (0.000000, "
            "1.000000, 0.000000, 0.000000)  s (1.000000, 1.250000, 1.000000)"));
  CHECK(has(text,
            "    vertex 4  p (0.000000, 1.500000, 0.000000)  n (0.000000, 0.000000, "
            "1.000000)  c (1.000000, 1.000000, 1.000000)  joints (2, 1, 0, 0)"));
  CHECK(has(text, "    triangle 3  (0, 5, 1)"));
  CHECK(has(text, "    inverse bind 2 (columns)  (1.000000, 0.000000, 0.000000, 0.000000)"));
  CHECK(has(text, "(-0.000000, -1.750000, -0.000000, 1.000000)"));
}

TEST_CASE("dump: unknown section versions are shown raw; decode errors are reported") {
  bake::PackWriter w;
  REQUIRE(
      w.add_section(kSectionSkeleton, 3, "future", bake::encode_skeleton(sample_skeleton())).ok());
  std::vector<std::byte> bad = bake::encode_mesh(sample_mesh());
  bad[4] = std::byte{13};  // index count 13: not a triangle list
  REQUIRE(w.add_section(kSectionMesh, 1, "bad", bad).ok());
  const auto bytes = w.bytes();
  std::string text;
  auto r = bake::dump_pack(bytes, {}, text);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.rfind("section MESH 'bad': ", 0) == 0);
  CHECK(has(text,
            "section 0 SKEL 'future' (version 3, 400 bytes): version 3 is not readable by this "
            "build (it reads 1), shown raw"));
  CHECK(has(text, "  ... 336 more bytes (--full shows all)"));
  CHECK(has(text, "  error: section MESH 'bad': "));

  std::string untouched = "kept";
  auto refused = bake::dump_pack(std::span<const std::byte>(bytes).first(40), {}, untouched);
  REQUIRE_FALSE(refused.ok());
  CHECK(untouched == "kept");
}

TEST_CASE("anima-bake dump: output, --full, and one-line errors with exit 1") {
  const auto dir = scratch_dir("pack_dump_cli");
  const auto pack = dir / "sample.anpk";
  REQUIRE(bake::write_file_atomic(pack.string(), sample_pack_bytes()).ok());
  BakeRun r = run_bake("dump " + pack.string(), dir);
  CHECK(r.status == 0);
  CHECK(r.err == "");
  CHECK(has(r.out, "section 1 CLIP 'moves'"));
  CHECK_FALSE(has(r.out, "triangle 0"));
  r = run_bake("dump --full " + pack.string(), dir);
  CHECK(r.status == 0);
  CHECK(has(r.out, "triangle 0"));

  std::vector<std::byte> v2_bytes;
  REQUIRE(read_hex_file(source_dir() + "/tests/golden/pack_format_v2.anpk.hex", v2_bytes));
  const std::string v2 = (dir / "pack_format_v2.anpk").string();
  REQUIRE(bake::write_file_atomic(v2, v2_bytes).ok());
  r = run_bake("dump " + v2, dir);
  CHECK(r.status == 1);
  CHECK(r.out == "");
  CHECK(r.err == "anima-bake dump: " + v2 +
                     ": pack: header: unknown format version 2 (this runtime reads version 1)\n");
  const std::string missing = (dir / "missing.anpk").string();
  r = run_bake("dump " + missing, dir);
  CHECK(r.status == 1);
  CHECK(r.err == "anima-bake dump: " + missing + ": cannot open for reading\n");
  r = run_bake("dump", dir);
  CHECK(r.status != 0);
  CHECK(r.out == "");
}

}  // namespace anima::test

namespace anima::test {

TEST_CASE("dump: the latent model is shown decoded through the registry") {
  const auto bytes = sample_latent_pack_bytes();
  std::string text;
  auto ok = bake::dump_pack(bytes, {}, text);
  REQUIRE_MESSAGE(ok.ok(), ok.error().message);
  CHECK(has(text, "section 1 LATM 'tiny' (version 1, "));
  CHECK(has(text,
            "bytes): latent model for skeleton 'mannequin', latent dim 2, 4 frames at "
            "30.000 Hz, 2 clips\n"));
  CHECK(has(text, "  joints 7, pose vector "));
  CHECK(has(text, "channels (3 modelled), velocity vector "));
  CHECK(has(text, "channels (2 modelled)\n"));
  CHECK(has(text,
            "  pose GP      alpha = (1.5, 0.75, 256), noise variance 0.00390625, mean "
            "variance 0.03125\n"));
  CHECK(has(text, "  velocity GP  beta = (1.25, 0.5, 0.25, 128), 2 rows\n"));
  CHECK(
      has(text, "  dynamics GP  gamma = (0.005, 0.5, 0.0001), input previous_velocity, 1 rows\n"));
  CHECK(has(text, "  sparse predictor: 1 inducing points\n"));
  CHECK(has(text, "inverse kernels 4x4 (pose), 2x2 (velocity), 1x1 (dynamics)\n"));
  CHECK(has(text, "  walk~mirror       3       1  yes\n"));
  CHECK_FALSE(has(text, "shown raw"));
  std::string full;
  REQUIRE(bake::dump_pack(bytes, {.full = true}, full).ok());
  CHECK(has(full, "  latent points x (one frame per row) (8 values):\n    0 0\n    0.5 0.25\n"));
}

TEST_CASE("dump: clip roles, and unknown tags listed as unknown") {
  const auto bytes = sample_role_pack_bytes();
  std::string text;
  auto ok = bake::dump_pack(bytes, {}, text);
  REQUIRE_MESSAGE(ok.ok(), ok.error().message);
  CHECK(has(text, "section 2 ROLE 'moves' (version 1, "));
  CHECK(has(text,
            "bytes): clip roles for clip set 'moves', 4 roles\n"
            "  role                   clip\n"
            "  idle                   idle\n"
            "  walk                   walk\n"
            "  walk_turn_left_gentle  turn_loop\n"
            "  run                    walk\n"));
  // Roles whose clip set lives in another pack say so.
  ClipRoles elsewhere = sample_clip_roles();
  elsewhere.clip_set = "other";
  bake::PackWriter w;
  REQUIRE(w.add_clip_roles("other", elsewhere).ok());
  REQUIRE(w.add_section(fourcc("QQQQ"), 3, "future", text_bytes("abc")).ok());
  const auto b2 = w.bytes();
  std::string t2;
  REQUIRE(bake::dump_pack(b2, {}, t2).ok());
  CHECK(has(t2, "clip roles for clip set 'other' (not in this pack), 4 roles\n"));
  CHECK(has(t2, "section 1 QQQQ 'future' (version 3, 3 bytes): unknown section type, shown raw\n"));
  // A corrupt ROLE section: the dump goes on, marks it, and returns the error.
  ClipRoles bad = sample_clip_roles();
  bad.entries[0].clip = "nope";
  bake::PackWriter w3;
  REQUIRE(w3.add_clip_set(sample_clip_set()).ok());
  REQUIRE(w3.add_section(kSectionClipRoles, 1, "moves", bake::encode_clip_roles(bad)).ok());
  const auto b3 = w3.bytes();
  std::string t3;
  auto r3 = bake::dump_pack(b3, {}, t3);
  REQUIRE_FALSE(r3.ok());
  CHECK(has(t3, "section 1 ROLE 'moves' (version 1, "));
  CHECK(has(t3,
            "bytes): clip roles\n  error: section ROLE 'moves': role 'idle' names clip "
            "'nope', which clip set 'moves' in this pack does not hold\n"));
  CHECK(has(t3, "section 0 CLIP 'moves'"));
}

TEST_CASE("anima-bake dump: the golden latent pack from the command line") {
  const auto dir = scratch_dir("dump_latm");
  const auto path = (dir / "tiny.anpk").string();
  REQUIRE(bake::write_file_atomic(path, sample_latent_pack_bytes()).ok());
  const BakeRun r = run_bake("dump " + path, dir);
  CHECK(r.status == 0);
  CHECK(has(r.out, "latent model for skeleton 'mannequin', latent dim 2, 4 frames"));
  CHECK(r.err.empty());
}

}  // namespace anima::test
