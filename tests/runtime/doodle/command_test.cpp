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
