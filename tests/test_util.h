// Helpers shared by the test suites.
#pragma once

#include <doctest/doctest.h>
#include <sys/wait.h>

#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace anima::test {

// The name of the running test case (set by the listener in test_main.cpp).
extern std::string g_current_test_case;

// A whole file as text ("" when it cannot be read), and text written to a file, creating its
// folder.
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// `anima-bake ARGS` run by the shell, its stdout and stderr captured in files under `dir`.
struct BakeRun {
  int status = -1;  // the exit code, -1 when it did not exit normally
  std::string out, err;
};

inline std::string source_dir() { return ANIMA_SOURCE_DIR; }
inline std::string bin_dir() { return ANIMA_BIN_DIR; }

inline BakeRun run_bake(const std::string& args, const std::filesystem::path& dir) {
  const std::string cmd = bin_dir() + "/anima-bake " + args + " >" + (dir / "out.txt").string() +
                          " 2>" + (dir / "err.txt").string();
  const int raw = std::system(cmd.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, read_text(dir / "out.txt"), read_text(dir / "err.txt")};
}

// True when the run is a CI run (environment variable CI set to "true", any case, or "1"): there a
// test that cannot run FAILS instead of skipping (ANIMA_SKIP below, docs/testing.md).
inline bool in_ci() {
  const char* env = std::getenv("CI");
  if (!env) return false;
  std::string v(env);
  for (char& c : v) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return v == "true" || v == "1";
}

// The shared motion data folder (ANIMA_MOTIONDATA overrides), or "" when it is absent: an
// ANIMA_MOTIONDATA naming no folder counts as absent too.
inline std::string motiondata_dir() {
  std::error_code ec;
  if (const char* env = std::getenv("ANIMA_MOTIONDATA")) {
    return std::filesystem::is_directory(env, ec) ? std::string(env) : std::string();
  }
  const std::filesystem::path p = std::filesystem::path(ANIMA_SHARED_DIR) / "motiondata";
  return std::filesystem::is_directory(p, ec) ? p.string() : std::string();
}

// Byte fixtures are checked in as hex text (tests/golden/*.hex: two hex digits per byte,
// whitespace ignored, so `xxd -r -p F.hex > F` turns one back into a binary file).
inline std::string to_hex_lines(const std::vector<std::byte>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < bytes.size(); ++i) {
    const auto v = static_cast<unsigned>(bytes[i]);
    out += digits[v >> 4];
    out += digits[v & 15];
    if (i % 32 == 31 || i + 1 == bytes.size()) out += '\n';
  }
  return out;
}
// Decodes a hex fixture; false when the file is missing or holds anything but hex pairs.
inline bool read_hex_file(const std::filesystem::path& path, std::vector<std::byte>& out) {
  std::ifstream in(path);
  if (!in) return false;
  std::stringstream text;
  text << in.rdbuf();
  out.clear();
  int high = -1;
  for (const char c : text.str()) {
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    const int v = (c >= '0' && c <= '9') ? c - '0' : (c >= 'a' && c <= 'f') ? c - 'a' + 10 : -1;
    if (v < 0) return false;
    if (high < 0) {
      high = v;
    } else {
      out.push_back(std::byte(uint8_t(high * 16 + v)));
      high = -1;
    }
  }
  return high < 0;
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

// The one way a test case stops because something it needs is missing (a file, a tool, a
// device). `reason` is streamed (ANIMA_SKIP("no " << path)). Outside CI the case ends with the
// message "ANIMA-SKIP: <reason>", which ctest's SKIP_REGULAR_EXPRESSION "ANIMA-SKIP" (set by
// anima_add_test_suite) reports as a visible skip. With CI=true the case FAILS with
// "skipped in CI (CI=true): <reason>" (no "ANIMA-SKIP" in the text, so ctest counts a failure).
// Only usable in a function returning void (a TEST_CASE body); helpers return a reason instead.
#define ANIMA_SKIP(reason)                                                             \
  do {                                                                                 \
    std::ostringstream anima_skip_reason_;                                             \
    anima_skip_reason_ << reason;                                                      \
    if (::anima::test::in_ci()) {                                                      \
      FAIL("skipped in CI (CI=true): " << anima_skip_reason_.str());                   \
    } else {                                                                           \
      MESSAGE("ANIMA-SKIP: " << anima_skip_reason_.str());                             \
    }                                                                                  \
    return;                                                                            \
  } while (false)

// Declares `dir` as the motion data folder, or skips the rest of the case (ANIMA_SKIP: a failure
// with CI=true) when ../shared/motiondata is absent.
#define ANIMA_REQUIRE_MOTIONDATA(dir)                                                    \
  const std::string dir = ::anima::test::motiondata_dir();                               \
  if (dir.empty()) {                                                                     \
    ANIMA_SKIP("../shared/motiondata is absent (or ANIMA_MOTIONDATA names no folder); "  \
               "set ANIMA_MOTIONDATA to run");                                           \
  }
