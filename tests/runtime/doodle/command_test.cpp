// anima-bake doodle: JSON per motion, the glTF performance, and malformed sketch files.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "../../test_util.h"

namespace fs = std::filesystem;
using anima::test::read_text;
using anima::test::run_bake;
using anima::test::write_text;

namespace {
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}
}  // namespace

TEST_CASE("anima-bake doodle: the sketch files of content/doodles, one JSON line per motion") {
  const fs::path dir = anima::test::scratch_dir("doodle_cmd");
  const fs::path src = fs::path(anima::test::source_dir()) / "content" / "doodles";
  for (const char* name : {"walk", "front_flip", "skate", "front_handspring"}) {
    const auto r = run_bake("doodle " + q(src / (std::string(name) + ".csv")), dir);
    INFO(name, r.err);
    REQUIRE(r.status == 0);
    CHECK(lines(r.out) == 1);
    CHECK(r.out.find(std::string("{\"motion\": \"") + name + "\"") == 0);
    CHECK(r.out.find("\"start\": [") != std::string::npos);
    CHECK(r.out.find("\"apex\": [") != std::string::npos);
    CHECK(r.out.find("\"t0\": ") != std::string::npos);
  }
  // A leap's file draws a step first (the feet must be apart): two lines.
  const auto leap = run_bake("doodle " + q(src / "leap.csv"), dir);
  CHECK(leap.out.find("\"walk\"") != std::string::npos);
  CHECK(leap.out.find("\"leap\"") != std::string::npos);
  // -o writes the performance as glTF; --plot the sketch.
  const fs::path glb = dir / "flip.glb", png = dir / "flip.png";
  const auto w = run_bake("doodle " + q(src / "front_flip.csv") + " -o " + q(glb) + " --plot " + q(png), dir);
  INFO(w.err);
  CHECK(w.status == 0);
  CHECK(fs::file_size(glb) > 10000);
  CHECK(fs::file_size(png) > 1000);
  const auto back = run_bake("import " + q(glb) + " -o " + q(dir / "flip.anpk"), dir);
  CHECK(back.status == 0);
}

TEST_CASE("anima-bake doodle: malformed sketches give one line and exit 1, writing nothing") {
  const fs::path dir = anima::test::scratch_dir("doodle_bad");
  const fs::path out = dir / "out.glb";
  struct Case {
    const char* name;
    std::string text;
    const char* message;
  };
  std::string million = "t,x,y\n";
  million.reserve(20u << 20);
  for (int i = 0; i < 1000000; ++i) million += std::to_string(i * 0.001) + ",0.1,0.0\n";
  const Case cases[] = {
      {"empty", "", "no points"},
      {"header", "t,x,y\n\n", "no points"},
      {"nan", "t,x,y\n0,0,0\n0.1,nan,0.2\n", "line 3: a value is not finite"},
      {"backwards", "0,0,0\n0.2,0.1,0.1\n0.1,0.2,0\n", "line 3: time goes backwards"},
      {"short", "0,0,0\n0.1,0.1\n", "line 2: expected 't,x,y'"},
      {"words", "0,0,0\nhello\n", "line 2: expected 't,x,y'"},
      {"million", million, "more than 200000 points (the cap)"},
  };
  for (const Case& c : cases) {
    const fs::path f = dir / (std::string(c.name) + ".csv");
    write_text(f, c.text);
    const auto r = run_bake("doodle " + q(f) + " -o " + q(out), dir);
    INFO(c.name, " ", r.err);
    CHECK(r.status == 1);
    CHECK(lines(r.err) == 1);
    CHECK(r.err.find("anima-bake doodle: ") == 0);
    CHECK(r.err.find(c.message) != std::string::npos);
    CHECK(r.out.empty());
    CHECK_FALSE(fs::exists(out));
  }
  const auto missing = run_bake("doodle " + q(dir / "nope.csv"), dir);
  CHECK(missing.status == 1);
  CHECK(missing.err.find("nope.csv") != std::string::npos);
  write_text(dir / "ok.csv", "0,0,0\n0.2,0.2,0.2\n0.4,0.4,0\n");
  const auto rate = run_bake("doodle " + q(dir / "ok.csv") + " --rate 0 -o " + q(out), dir);
  CHECK(rate.status == 1);
  CHECK(rate.err.find("--rate") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("anima-bake doodle --3d: a sketch drawn over a camera view, mapped onto ground and planes") {
  const fs::path dir = anima::test::scratch_dir("doodle_3d");
  const fs::path src = fs::path(anima::test::source_dir()) / "content" / "doodles";
  const fs::path glb = dir / "seq3d.glb";
  const auto r = run_bake("doodle " + q(src / "sequence3d.csv") + " --3d -o " + q(glb), dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  // The file draws walk, walk, leap, walk, front flip, walk, in-place stomp, tip-toe, stand, jump,
  // stomp walk, back flip, walk: each is recognized in order, with its place in the world.
  const char* want[] = {"walk", "walk", "leap", "walk", "front_flip", "walk", "in_place_stomp", "tiptoe_walk",
                        "stand", "jump", "stomp_walk", "back_flip", "walk"};
  size_t at = 0;
  for (const char* m : want) {
    at = r.out.find(std::string("{\"motion\": \"") + m + "\"", at);
    INFO(m);
    REQUIRE(at != std::string::npos);
    ++at;
  }
  CHECK(lines(r.out) == 13);
  CHECK(r.out.find("\"start3d\": [") != std::string::npos);
  CHECK(r.out.find("\"heading\": ") != std::string::npos);
  CHECK(fs::file_size(glb) > 10000);
  // Bad 3D files: no eye, a short line; one line, nothing written.
  const fs::path out = dir / "bad.glb";
  write_text(dir / "noeye.csv", "t,x,y,z\n0,0,0,0\n0.1,0.1,0.2,0\n");
  write_text(dir / "short.csv", "# eye 0 5 -8\n0,0,0,0\n0.1,0.1,0.2\n");
  for (const char* f : {"noeye.csv", "short.csv"}) {
    const auto b = run_bake("doodle " + q(dir / f) + " --3d -o " + q(out), dir);
    INFO(f, b.err);
    CHECK(b.status == 1);
    CHECK(lines(b.err) == 1);
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("anima-bake doodle --character: a drawn character performs the sketch; bad ones fail in one line") {
  const fs::path dir = anima::test::scratch_dir("doodle_character");
  const fs::path src = fs::path(anima::test::source_dir()) / "content" / "doodles";
  const fs::path glb = dir / "drawn.glb", png = dir / "character.png";
  const auto r = run_bake("doodle " + q(src / "sequence.csv") + " --character " + q(src / "character_long_legs.csv") +
                              " -o " + q(glb),
                          dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(fs::file_size(glb) > 10000);
  const auto back = run_bake("import " + q(glb) + " -o " + q(dir / "drawn.anpk"), dir);
  CHECK(back.status == 0);
  const auto p = run_bake("doodle --character " + q(src / "character.csv") + " --plot " + q(png), dir);
  CHECK(p.status == 0);
  CHECK(p.out.find("\"joints\": 21") != std::string::npos);
  CHECK(fs::file_size(png) > 1000);
  // Six strokes only: one line, nothing written.
  std::string six = read_text(src / "character.csv");
  size_t cut = 0;
  for (int k = 0; k < 6; ++k) cut = six.find("\n\n", cut) + 2;
  write_text(dir / "six.csv", six.substr(0, cut));
  const auto bad = run_bake("doodle " + q(src / "walk.csv") + " --character " + q(dir / "six.csv") + " -o " +
                                q(dir / "bad.glb"),
                            dir);
  INFO(bad.err);
  CHECK(bad.status == 1);
  CHECK(lines(bad.err) == 1);
  CHECK(bad.err.find("seven link strokes") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "bad.glb"));
}
