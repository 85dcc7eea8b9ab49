// anima-bake import / export as a user runs them: exit codes, one-line errors with file and line,
// nothing written on failure, --clips selection, --rate resampling.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "../../test_util.h"
#include "anima/bake/import.h"
#include "anima/core/pack.h"

namespace fs = std::filesystem;
using namespace anima;

namespace {

using test::BakeRun;
using test::run_bake;
using test::write_text;

const char* kBvh =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
    "Xrotation Yrotation\n JOINT LeftLeg\n {\n  OFFSET 10 -40 0\n  CHANNELS 3 Zrotation Xrotation "
    "Yrotation\n  End Site\n  {\n   OFFSET 0 -40 0\n  }\n }\n}\nMOTION\nFrames: 3\nFrame Time: "
    "0.5\n"
    "0 90 0 0 0 0 10 0 0\n1 90 0 0 10 0 20 0 0\n2 90 0 0 20 0 30 0 0\n";

}  // namespace

TEST_CASE("cli: import a BVH, export it, import the glTF back") {
  const auto dir = test::scratch_dir("cli_import");
  write_text(dir / "walk.bvh", kBvh);
  BakeRun r = run_bake("import " + (dir / "walk.bvh").string() + " -o " + (dir / "walk.anpk").string() +
                  " --scale 0.01",
              dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find("skeleton 'walk' (2 joints), 1 clip(s), 3 frames") != std::string::npos);
  auto bytes = read_file_bytes((dir / "walk.anpk").string());
  REQUIRE(bytes.ok());
  auto asset = bake::unpack_asset(*bytes, "walk.anpk");
  REQUIRE_MESSAGE(asset.ok(), asset.error().message);
  CHECK(asset->skeleton.rest_pose()[1].translation.x == doctest::Approx(0.1f));
  CHECK(asset->clips[0].sample_rate() == 2.0f);

  r = run_bake("export " + (dir / "walk.anpk").string() + " -o " + (dir / "walk.glb").string(), dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(fs::file_size(dir / "walk.glb") > 100);
  r = run_bake("import " + (dir / "walk.glb").string() + " -o " + (dir / "again.anpk").string() +
              " --name again",
          dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  auto again_bytes = read_file_bytes((dir / "again.anpk").string());
  REQUIRE(again_bytes.ok());
  auto again = bake::unpack_asset(*again_bytes, "again.anpk");
  REQUIRE(again.ok());
  CHECK(again->clips[0].frame_count() == 3);  // the uniform 2 Hz key grid is kept
  CHECK(again->clips[0].sample_rate() == 2.0f);

  // --rate resamples.
  r = run_bake(
      "import " + (dir / "walk.bvh").string() + " -o " + (dir / "r.anpk").string() + " --rate 4",
      dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  auto rb = read_file_bytes((dir / "r.anpk").string());
  auto ra = bake::unpack_asset(*rb, "r.anpk");
  REQUIRE(ra.ok());
  CHECK(ra->clips[0].frame_count() == 5);
}

TEST_CASE("cli: import errors name file and line, exit 1 and write nothing") {
  const auto dir = test::scratch_dir("cli_import_errors");
  std::string bad = kBvh;
  bad.replace(bad.find("1 90 0 0 10 0 20 0 0"), 20, "1 90 0 0 10 0 20 0");
  write_text(dir / "bad.bvh", bad);
  const fs::path out = dir / "bad.anpk";
  BakeRun r = run_bake("import " + (dir / "bad.bvh").string() + " -o " + out.string(), dir);
  CHECK(r.status == 1);
  CHECK(r.err == "anima-bake import: " + (dir / "bad.bvh").string() +
                     ":20: motion frame 2 has 8 values, expected 9 (one per channel)\n");
  CHECK_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(dir)) {
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  }

  r = run_bake("import " + (dir / "missing.bvh").string() + " -o " + out.string(), dir);
  CHECK(r.status == 1);
  CHECK(r.err.rfind("anima-bake import: " + (dir / "missing.bvh").string() + ": cannot open", 0) ==
        0);
  r = run_bake("import " + (dir / "bad.bvh").string() + " -o " + out.string() + " --scale -1", dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("--scale must be a positive number") != std::string::npos);
  r = run_bake("import " + (dir / "bad.bvh").string() + " -o " + out.string() +
              " --name a_name_that_is_much_longer_than_31_bytes",
          dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("is longer than 31 bytes") != std::string::npos);
  r = run_bake("import " + (dir / "bad.bvh").string(), dir);  // -o missing
  CHECK(r.status != 0);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("cli: export selects clips and rejects unknown ones") {
  const auto dir = test::scratch_dir("cli_export");
  write_text(dir / "walk.bvh", kBvh);
  BakeRun r = run_bake("import " + (dir / "walk.bvh").string() + " -o " + (dir / "walk.anpk").string(), dir);
  REQUIRE(r.status == 0);
  r = run_bake("export " + (dir / "walk.anpk").string() + " -o " + (dir / "x.glb").string() +
              " --clips walk,run",
          dir);
  CHECK(r.status == 1);
  CHECK(r.err == "anima-bake export: " + (dir / "walk.anpk").string() +
                     ": no clip 'run' (the pack has: walk)\n");
  CHECK_FALSE(fs::exists(dir / "x.glb"));
  r = run_bake("export " + (dir / "walk.anpk").string() + " -o " + (dir / "x.gltf").string() +
              " --clips walk",
          dir);
  CHECK(r.status == 0);
  CHECK(fs::exists(dir / "x.gltf"));
  // A corrupted pack is refused with the pack reader's message.
  write_text(dir / "junk.anpk", "not a pack at all, just some text of a reasonable length....");
  r = run_bake("export " + (dir / "junk.anpk").string() + " -o " + (dir / "y.glb").string(), dir);
  CHECK(r.status == 1);
  CHECK(r.err.rfind("anima-bake export: " + (dir / "junk.anpk").string() + ": ", 0) == 0);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK_FALSE(fs::exists(dir / "y.glb"));
}
