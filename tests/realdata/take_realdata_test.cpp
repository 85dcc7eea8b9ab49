// Real takes from ../shared/motiondata: the T-pose frame CMU's conversions prepend is found in
// every CMU file, at most the first two frames of a salsa pair, nothing in the other captures; a
// take cut into named clips trains without editing the file.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "../test_util.h"
#include "anima/bake/import.h"
#include "anima/bake/latent/embed.h"
#include "anima/bake/take.h"

namespace fs = std::filesystem;
using namespace anima;

TEST_CASE("realdata: junk leading frames: CMU's T-pose frame 0, nothing in other captures") {
  ANIMA_REQUIRE_MOTIONDATA(dir);
  int cmu = 0, others = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || (ext != ".bvh" && ext != ".glb")) continue;
    auto asset = bake::import_file(e.path().string());
    REQUIRE_MESSAGE(asset.ok(), asset.error().message);
    const bool is_cmu = e.path().parent_path().filename() == "cmu";
    // Some salsa leaders (CMU subject 60) start with 30-38 degree steps at 120 Hz (3,600 deg/s
    // and more) out of a converter pose over 2-3 frames; the others start cleanly.
    const bool is_pair = e.path().parent_path().filename() == "pairs";
    for (const Clip& c : asset->clips) {
      CAPTURE(e.path().filename().string());
      CAPTURE(c.name());
      const bake::LeadingJunk junk = bake::detect_leading_junk(c);
      if (is_cmu) {
        CHECK(junk.frames == 1);
        CHECK(junk.jump_deg > 60.0f);  // 80-136 degrees in these files
        ++cmu;
      } else if (is_pair) {
        CHECK(junk.frames <= 2);
      } else {
        CHECK(junk.frames == 0);
        ++others;
      }
    }
  }
  CHECK(cmu == 14);
  CHECK(others > 0);
}

TEST_CASE("realdata: a CMU take cut into named clips trains without editing the file") {
  ANIMA_REQUIRE_MOTIONDATA(dir);
  bake::ImportOptions io;
  io.unit_scale = 0.056444f;
  const std::string file = dir + "/cmu/cmu_09_12_navigate_walk_fwd_back_sideways.bvh";
  auto asset = bake::import_file(file, io);
  REQUIRE(asset.ok());
  bake::TakeOptions take;
  take.cuts = {{"forward", "", 0, 480}, {"rest", "", 480, -1}};
  REQUIRE(bake::apply_take_options(*asset, take, file).ok());
  REQUIRE(asset->clips.size() == 2);
  CHECK(asset->clips[0].frame_count() == 479);  // frames 1..479: frame 0 was the T-pose
  CHECK(asset->clips[1].name() == "rest");
  CHECK(asset->clips[0].frame(0)[0].translation != asset->clips[1].frame(0)[0].translation);
  REQUIRE(asset->warnings.size() == 1);
  CHECK(asset->warnings[0].find("frame 0 ends in a pose discontinuity") != std::string::npos);
  // The cut trains as it is (briefly here; docs/importers.md shows a trained walk with the T-pose
  // frame kept and dropped).
  bake::latent::EmbedOptions o;
  REQUIRE(bake::latent::apply_embed_preset(o, "locomotion").ok());
  REQUIRE(bake::latent::set_embed_option(o, "mirror", "false").ok());
  o.train.max_iterations = 5;
  o.sparse_points = 0;
  auto e = bake::latent::embed(asset->skeleton, "nav", std::vector<Clip>{asset->clips[0]}, o);
  REQUIRE_MESSAGE(e.ok(), e.error().message);
  CHECK(e->dataset.frame_count == doctest::Approx(120).epsilon(0.01));  // 3.98 s at 30 Hz
}
