// Real takes: junk leading frames (detect_leading_junk, dropped with a warning or kept with
// --keep-leading-frames) and named frame ranges (--cut, manifest "cuts"), on synthetic takes.
// The CMU files are in tests/realdata/take_realdata_test.cpp.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>

#include "../../test_util.h"
#include "anima/bake/import.h"
#include "anima/bake/take.h"
#include "anima/core/pack.h"

using namespace anima;

namespace {

// A 3-joint take at `rate` Hz: every joint swings sinusoidally (amplitude 25 degrees, 1 Hz), with
// `junk` T-pose (identity) frames in front.
Clip take(int frames, float rate, int junk, float amplitude_deg = 25.0f) {
  std::vector<Transform> data;
  for (int f = 0; f < junk + frames; ++f) {
    for (int j = 0; j < 3; ++j) {
      Transform t;
      t.translation = glm::vec3(0.0f, j == 0 ? 1.0f : 0.3f, 0.0f);
      if (f >= junk) {
        const float a = glm::radians(amplitude_deg) *
                        std::sin(6.2831853f * (f - junk) / rate + static_cast<float>(j)) +
                        glm::radians(40.0f);
        t.rotation = glm::angleAxis(a, glm::vec3(1.0f, 0.0f, 0.0f));
      }
      data.push_back(t);
    }
  }
  return std::move(Clip::create("take", rate, 3, std::move(data)).value());
}

std::string bvh_text(int junk, int frames) {
  std::string s =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Xrotation Yrotation\n JOINT Leg\n {\n  OFFSET 0 -40 0\n  CHANNELS 3 Zrotation Xrotation "
      "Yrotation\n  End Site\n  {\n   OFFSET 0 -40 0\n  }\n }\n}\nMOTION\nFrames: " +
      std::to_string(junk + frames) + "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < junk; ++f) s += "0 90 0 0 0 0 0 0 0\n";
  for (int f = 0; f < frames; ++f) {
    const double a = 20.0 * std::sin(6.2831853 * f / 30.0) + 45.0;
    s += std::to_string(f * 0.01) + " 90 0 0 " + std::to_string(a) + " 0 0 " +
         std::to_string(a) + " 0\n";
  }
  return s;
}

}  // namespace

TEST_CASE("take: leading T-pose frames are found, smooth starts are not") {
  for (const float rate : {30.0f, 120.0f}) {
    CAPTURE(rate);
    CHECK(bake::detect_leading_junk(take(200, rate, 0)).frames == 0);
    for (int junk = 1; junk <= 3; ++junk) {
      CAPTURE(junk);
      const bake::LeadingJunk j = bake::detect_leading_junk(take(200, rate, junk));
      CHECK(j.frames == junk);
      CHECK(j.jump_deg > 30.0f);
      CHECK(j.typical_deg < 10.0f);
      CHECK(j.joint >= 0);
    }
  }
  // A fast start is not junk: the first step is as large as the take's usual steps (60-degree
  // swings at 30 Hz turn a joint up to 13 degrees a frame).
  CHECK(bake::detect_leading_junk(take(200, 30.0f, 0, 60.0f)).frames == 0);
  // A pop later in the take is not a leading frame.
  Clip c = take(200, 30.0f, 0);
  std::vector<Transform> f(c.frames().begin(), c.frames().end());
  for (int j = 0; j < 3; ++j) f[static_cast<size_t>(20 * 3 + j)].rotation = glm::quat(1, 0, 0, 0);
  CHECK(bake::detect_leading_junk(Clip::create("p", 30.0f, 3, f).value()).frames == 0);
  // Too short to judge.
  CHECK(bake::detect_leading_junk(take(10, 30.0f, 1)).frames == 0);
}

TEST_CASE("take: cuts parse, and bad ones say what is expected") {
  auto c = bake::parse_clip_cut("walk=10:250");
  REQUIRE(c.ok());
  CHECK(c->name == "walk");
  CHECK(c->source.empty());
  CHECK(c->start == 10);
  CHECK(c->end == 250);
  c = bake::parse_clip_cut("turn=Take 001@300:");
  REQUIRE(c.ok());
  CHECK(c->source == "Take 001");
  CHECK(c->start == 300);
  CHECK(c->end == -1);
  for (const char* bad : {"walk", "=1:2", "walk=1", "walk=a:2", "walk=5:5", "walk=5:1", "walk=-1:4",
                          "walk=@1:2", "walk=1:2x"}) {
    CAPTURE(bad);
    auto r = bake::parse_clip_cut(bad);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message.find("expected NAME=START:END") != std::string::npos);
  }
}

TEST_CASE("take: junk dropped or kept, cuts in the file's frame numbers") {
  bake::ImportedAsset a;
  a.clips.push_back(take(100, 30.0f, 1));
  a.skeleton = Skeleton::create({"a", "b", "c"}, {-1, 0, 1},
                                std::vector<Transform>(3, Transform{})).value();
  {
    bake::ImportedAsset b = a;
    REQUIRE(bake::apply_take_options(b, {}, "t.bvh").ok());
    REQUIRE(b.clips.size() == 1);
    CHECK(b.clips[0].frame_count() == 100);
    CHECK(b.clips[0].frame(0)[0].rotation == a.clips[0].frame(1)[0].rotation);
    REQUIRE(b.warnings.size() == 1);
    CHECK(b.warnings[0].find("t.bvh: clip 'take': frame 0 ends in a pose discontinuity") == 0);
    CHECK(b.warnings[0].find("dropped") != std::string::npos);
  }
  {
    bake::ImportedAsset b = a;
    bake::TakeOptions o;
    o.keep_leading_junk = true;
    REQUIRE(bake::apply_take_options(b, o, "t.bvh").ok());
    CHECK(b.clips[0].frame_count() == 101);
    REQUIRE(b.warnings.size() == 1);
    CHECK(b.warnings[0].find("kept") != std::string::npos);
  }
  {
    bake::ImportedAsset b = a;
    bake::TakeOptions o;
    o.cuts = {{"first", "", 0, 40}, {"second", "take", 40, -1}};
    REQUIRE(bake::apply_take_options(b, o, "t.bvh").ok());
    REQUIRE(b.clips.size() == 2);
    CHECK(b.clips[0].name() == "first");
    CHECK(b.clips[0].frame_count() == 39);  // file frames 1..39: frame 0 was junk
    CHECK(b.clips[1].name() == "second");
    CHECK(b.clips[1].frame_count() == 61);  // file frames 40..100
    CHECK(b.clips[1].frame(0)[1].rotation == a.clips[0].frame(40)[1].rotation);
    CHECK_FALSE(b.clips[1].looping());
  }
  auto fails = [&](std::vector<bake::ClipCut> cuts, const std::string& what) {
    bake::ImportedAsset b = a;
    bake::TakeOptions o;
    o.cuts = std::move(cuts);
    auto r = bake::apply_take_options(b, o, "t.bvh");
    REQUIRE_FALSE(r.ok());
    CHECK_MESSAGE(r.error().message.find(what) != std::string::npos, r.error().message);
  };
  fails({{"x", "", 0, 1}}, "t.bvh: cut 'x': frames 0:1 are all junk leading frames");
  fails({{"x", "", 90, 102}}, "t.bvh: cut 'x': frames 90:102 are outside clip 'take' (frames 0:101)");
  fails({{"x", "nope", 0, 10}}, "t.bvh: cut 'x': no clip 'nope'");
  fails({{"x", "", 2, 10}, {"x", "", 20, 30}}, "t.bvh: cut 'x': the name is given twice");
  a.clips.push_back(take(50, 30.0f, 0));
  fails({{"x", "", 2, 10}}, "the file has 2 clips (take, take); name one as NAME=CLIP@START:END");
}

TEST_CASE("cli: import drops a T-pose frame with a warning, --cut makes named clips") {
  const auto dir = test::scratch_dir("take_cli");
  test::write_text(dir / "take.bvh", bvh_text(1, 90));
  const std::string in = (dir / "take.bvh").string(), out = (dir / "t.anpk").string();
  test::BakeRun r = test::run_bake("import " + in + " -o " + out, dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find("1 clip(s), 90 frames") != std::string::npos);
  CHECK(r.err.find("anima-bake import: warning: " + in +
                   ": clip 'take': frame 0 ends in a pose discontinuity") == 0);
  r = test::run_bake("import " + in + " -o " + out + " --keep-leading-frames", dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find("1 clip(s), 91 frames") != std::string::npos);
  CHECK(r.err.find("kept (--keep-leading-frames)") != std::string::npos);
  r = test::run_bake("import " + in + " -o " + out + " --cut a=0:31 --cut b=31: --rate 15", dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find("2 clip(s)") != std::string::npos);
  const std::string bytes = test::read_text(out);
  auto pack = bake::unpack_asset(
      std::span<const std::byte>(reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()),
      out);
  REQUIRE(pack.ok());
  REQUIRE(pack->clips.size() == 2);
  CHECK(pack->clips[0].name() == "a");
  CHECK(pack->clips[0].duration() == doctest::Approx(29.0f / 30.0f).epsilon(0.05));
  CHECK(pack->clips[1].name() == "b");
  CHECK(pack->clips[0].sample_rate() == doctest::Approx(15.0f).epsilon(0.05));  // --rate after the cut
  // Errors: one line, exit 1, nothing written.
  std::filesystem::remove(out);
  for (const auto& [args, what] : std::vector<std::pair<std::string, std::string>>{
           {"--cut a=0", "anima-bake import: --cut 'a=0': no ':' between"},
           {"--cut a=0:999", ": cut 'a': frames 0:999 are outside clip 'take' (frames 0:91)"},
           {"--cut a=0:1", ": cut 'a': frames 0:1 are all junk leading frames"}}) {
    CAPTURE(args);
    r = test::run_bake("import " + in + " -o " + out + " " + args, dir);
    CHECK(r.status == 1);
    CHECK(r.err.find(what) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_FALSE(std::filesystem::exists(out));
  }
}
