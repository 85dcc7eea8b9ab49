// Helpers shared by the test suites.
#pragma once

#include <doctest/doctest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace anima::test {

// The name of the running test case (set by the listener in test_main.cpp).
extern std::string g_current_test_case;

inline std::string source_dir() { return ANIMA_SOURCE_DIR; }
inline std::string bin_dir() { return ANIMA_BIN_DIR; }

// The shared motion data folder (ANIMA_MOTIONDATA overrides), or "" when it is absent.
inline std::string motiondata_dir() {
  if (const char* env = std::getenv("ANIMA_MOTIONDATA")) return env;
  const std::filesystem::path p = std::filesystem::path(ANIMA_SHARED_DIR) / "motiondata";
  return std::filesystem::is_directory(p) ? p.string() : std::string();
}

// A fresh scratch folder for one test case: ANIMA_TEST_TMP/<name>/<test case>, so that test cases
// sharing a name (a fixture) can run as parallel processes without removing each other's files.
inline std::filesystem::path scratch_dir(const std::string& name) {
  std::string slug;
  uint64_t hash = 1469598103934665603ull;  // FNV-1a keeps long names that share a prefix apart
  for (const char c : g_current_test_case) {
    hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (slug.size() < 48) slug += plain ? c : '_';
  }
  slug += "-" + std::to_string(hash % 1000000007ull);
  const auto p = std::filesystem::path(ANIMA_TEST_TMP) / name / slug;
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
