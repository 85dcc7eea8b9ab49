// Replays every input kept in tests/fuzz/regressions/pack/ (crashers and slow inputs found by
// fuzz-pack) through the same code the fuzzer runs, so that a fixed bug stays fixed in the
// regular suite (and under the sanitizer build). Also proves the exercise reaches the decoders.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>

#include "../core/pack_exercise.h"
#include "../core/pack_test_util.h"

namespace anima::test {

TEST_CASE("fuzz regressions: every kept pack input is handled without a crash") {
  const auto dir = std::filesystem::path(source_dir()) / "tests/fuzz/regressions/pack";
  REQUIRE(std::filesystem::is_directory(dir));
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    INFO(f.filename().string());
    auto bytes = read_file_bytes(f.string());
    REQUIRE(bytes.ok());
    (void)exercise_pack_bytes(*bytes);  // must return; a crash or sanitizer report fails the suite
  }
  MESSAGE(files.size() << " regression inputs replayed");
}

TEST_CASE("fuzz exercise: the golden pack decodes through every path the fuzzer takes") {
  const auto bytes = golden_bytes("pack_v1.anpk");
  // 3 typed sections when opened as is, 3 again after re-sealing, none as raw payloads.
  CHECK(exercise_pack_bytes(bytes) == 6);
  auto pack = Pack::open(bytes);
  REQUIRE(pack.ok());
  // Each payload on its own, as the raw-payload path would see it.
  for (const PackSection& s : pack->sections()) {
    if (s.tag == kSectionSkeleton || s.tag == kSectionClipSet || s.tag == kSectionMesh) {
      CHECK(exercise_pack_bytes(s.data) == 1);
    }
  }
}

}  // namespace anima::test
