// Replays every input the BVH fuzzer ever crashed on (tests/fuzz/regressions/bvh/): each must
// parse or fail with a one-line "file:line: ..." error, never crash.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../../test_util.h"
#include "anima/bake/import.h"

namespace fs = std::filesystem;

TEST_CASE("fuzz regressions: BVH parser") {
  const fs::path dir = fs::path(anima::test::source_dir()) / "tests/fuzz/regressions/bvh";
  REQUIRE(fs::is_directory(dir));
  int replayed = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
    CAPTURE(e.path().string());
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    auto r = anima::bake::parse_bvh(ss.str(), "fuzz.bvh");
    if (!r.ok()) {
      CHECK(r.error().message.rfind("fuzz.bvh:", 0) == 0);
      CHECK(r.error().message.find('\n') == std::string::npos);
    }
    ++replayed;
  }
  MESSAGE("replayed " << replayed << " inputs");
  CHECK(replayed >= 1);
}
