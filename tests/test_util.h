// Helpers shared by the test suites.
#pragma once

#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace anima::test {

inline std::string source_dir() { return ANIMA_SOURCE_DIR; }
inline std::string bin_dir() { return ANIMA_BIN_DIR; }

// The shared motion data folder (ANIMA_MOTIONDATA overrides), or "" when it is absent.
inline std::string motiondata_dir() {
  if (const char* env = std::getenv("ANIMA_MOTIONDATA")) return env;
  const std::filesystem::path p = std::filesystem::path(ANIMA_SHARED_DIR) / "motiondata";
  return std::filesystem::is_directory(p) ? p.string() : std::string();
}

// A fresh scratch folder for one test case.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto p = std::filesystem::path(ANIMA_TEST_TMP) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace anima::test

// Skips the rest of a realdata test case when ../shared/motiondata is absent; ctest reports the
// test as skipped (SKIP_REGULAR_EXPRESSION "ANIMA-SKIP").
#define ANIMA_REQUIRE_MOTIONDATA(dir)                                                  \
  const std::string dir = ::anima::test::motiondata_dir();                             \
  if (dir.empty()) {                                                                   \
    MESSAGE("ANIMA-SKIP: ../shared/motiondata is absent; set ANIMA_MOTIONDATA to run"); \
    return;                                                                            \
  }
