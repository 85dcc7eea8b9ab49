// anima_add_content() and anima_add_bake_step() under a real CMake + Ninja build of a small
// project (tests/integration/cmake_project): one Ninja edge per step, nothing rerun when nothing
// changed, exactly the affected steps rerun after an input or manifest edit, and a broken
// manifest failing the configure with its one-line message.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../test_util.h"

namespace fs = std::filesystem;
using anima::test::read_text;
using anima::test::write_text;

namespace {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

int shell(const std::string& cmd, const fs::path& log) {
  const int status = std::system((cmd + " >" + quote(log.string()) + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

constexpr const char* kManifest = R"({"anima_manifest": 1,
  "characters": [{"name": "hero", "source": "author"},
                 {"name": "walker", "source": "file", "file": "walk.bvh", "scale": 0.01}],
  "clip_sets": [{"name": "walker_set", "character": "walker", "mirror": true}]})";

}  // namespace

TEST_CASE("integration: anima_add_content gives Ninja one edge per step and correct rebuilds") {
  if (std::system("command -v ninja >/dev/null 2>&1 && command -v cmake >/dev/null 2>&1") != 0) {
    ANIMA_SKIP("cmake or ninja is not on PATH");
  }
  const fs::path dir = anima::test::scratch_dir("cmake_content");
  const fs::path build = dir / "build";
  const fs::path log = dir / "log.txt";
  write_text(dir / "walk.bvh", "walk v1\n");
  write_text(dir / "extra.txt", "extra v1\n");
  write_text(dir / "m.json", kManifest);

  const std::string configure =
      "cmake -S " + quote(anima::test::source_dir() + "/tests/integration/cmake_project") + " -B " +
      quote(build.string()) + " -G Ninja -DANIMA_SOURCE=" + quote(anima::test::source_dir()) +
      " -DMANIFEST=" + quote((dir / "m.json").string()) +
      " -DEXTRA_INPUT=" + quote((dir / "extra.txt").string()) +
      " -DANIMA_BAKE_PLANNER=" + quote(anima::test::bin_dir() + "/anima-bake");
  REQUIRE_MESSAGE(shell(configure, log) == 0, read_text(log));
  const std::string ninja = "ninja -C " + quote(build.string());
  const fs::path runs_log = build / "packs" / "runs.log";
  auto runs = [&] { return lines(read_text(runs_log)); };

  // Each step is its own edge, so Ninja can schedule them in parallel with anything else.
  const std::string graph = read_text(build / "build.ninja");
  for (const char* out : {"hero.anpk", "walker.anpk", "walker_set.anpk", "extra.anpk"}) {
    CHECK_MESSAGE(graph.find("\nbuild packs/" + std::string(out) + " ") != std::string::npos, out);
  }

  REQUIRE_MESSAGE(shell(ninja, log) == 0, read_text(log));
  std::vector<std::string> r = runs();
  REQUIRE(r.size() == 4);
  // The clip set ran after the import whose pack it reads.
  const auto pos = [&](const std::string& l) {
    return std::find(r.begin(), r.end(), l) - r.begin();
  };
  CHECK(pos("import walker.anpk") < pos("clips walker_set.anpk"));
  CHECK(pos("clips walker_set.anpk") < 4);
  CHECK(read_text(build / "packs" / "walker_set.anpk").find("walk v1") != std::string::npos);

  // One configure, then edits in sequence: each check starts from the state the previous left.
  // Nothing changed: nothing runs.
  REQUIRE(shell(ninja, log) == 0);
  CHECK(read_text(log).find("no work to do") != std::string::npos);
  CHECK(runs().size() == 4);

  // An edited input reruns its step and the steps that read its output.
  write_text(dir / "walk.bvh", "walk v2\n");
  REQUIRE(shell(ninja, log) == 0);
  r = runs();
  REQUIRE(r.size() == 6);
  CHECK(std::vector<std::string>(r.begin() + 4, r.end()) ==
        std::vector<std::string>{"import walker.anpk", "clips walker_set.anpk"});
  CHECK(read_text(build / "packs" / "walker_set.anpk").find("walk v2") != std::string::npos);

  // An input of a hand-written step reruns only that step.
  write_text(dir / "extra.txt", "extra v2\n");
  REQUIRE(shell(ninja, log) == 0);
  r = runs();
  REQUIRE(r.size() == 7);
  CHECK(r[6] == "author extra.anpk");

  // A manifest edit re-runs CMake and reruns only the step whose command changed.
  std::string text = kManifest;
  text.replace(text.find("\"mirror\": true"), 14, "\"mirror\": false");
  write_text(dir / "m.json", text);
  REQUIRE_MESSAGE(shell(ninja, log) == 0, read_text(log));
  r = runs();
  REQUIRE(r.size() == 8);
  CHECK(r[7] == "clips walker_set.anpk");
  CHECK(read_text(build / "packs" / "walker_set.anpk").find("--mirror") == std::string::npos);

  // A broken manifest fails the build with its one-line message and runs nothing.
  write_text(dir / "m.json", R"({"anima_manifest": 1, "characters": [{"name": "x"}]})");
  CHECK(shell(ninja, log) != 0);
  CHECK(read_text(log).find("anima_add_content: " + (dir / "m.json").string() +
                            ": characters[0].source: missing (expected 'author' or 'file')") !=
        std::string::npos);
  CHECK(runs().size() == 8);
}
