// write_file_atomic: the file appears whole or not at all, and a failed write leaves any existing
// file untouched and no temporary behind.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "../../test_util.h"
#include "anima/bake/pack_writer.h"
#include "anima/core/pack.h"
#include "sample_content.h"

namespace anima::test {
namespace {
namespace fs = std::filesystem;

size_t entries(const fs::path& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}
}  // namespace

TEST_CASE("write_file_atomic creates folders, replaces files and leaves no temporary") {
  const auto dir = scratch_dir("pack_atomic_ok");
  const auto path = dir / "a" / "b" / "out.anpk";
  REQUIRE(bake::write_file_atomic(path.string(), text_bytes("first")).ok());
  REQUIRE(bake::write_file_atomic(path.string(), text_bytes("second!")).ok());
  auto bytes = read_file_bytes(path.string());
  REQUIRE(bytes.ok());
  CHECK(*bytes == text_bytes("second!"));
  CHECK(entries(path.parent_path()) == 1);
  REQUIRE(bake::write_file_atomic(path.string(), {}).ok());
  CHECK(fs::file_size(path) == 0);
}

TEST_CASE("write_file_atomic failures leave the existing target untouched") {
  const auto dir = scratch_dir("pack_atomic_fail");
  // The target is a non-empty folder: the rename fails after the temporary was written.
  const auto target = dir / "occupied";
  fs::create_directories(target / "inside");
  auto r = bake::write_file_atomic(target.string(), text_bytes("data"));
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find(target.string() + ": cannot replace the file") == 0);
  CHECK(fs::is_directory(target / "inside"));
  CHECK(entries(dir) == 1);  // no temporary left behind

  // The parent is a regular file: nothing can be created.
  const auto file = dir / "plain";
  REQUIRE(bake::write_file_atomic(file.string(), text_bytes("keep me")).ok());
  auto r2 = bake::write_file_atomic((file / "child.anpk").string(), text_bytes("x"));
  REQUIRE_FALSE(r2.ok());
  CHECK(r2.error().message.find("child.anpk") != std::string::npos);
  auto kept = read_file_bytes(file.string());
  REQUIRE(kept.ok());
  CHECK(*kept == text_bytes("keep me"));
  CHECK(entries(dir) == 2);
}

TEST_CASE("read_file_bytes reports missing and oversized files") {
  const auto dir = scratch_dir("pack_read_bytes");
  auto missing = read_file_bytes((dir / "nope.anpk").string());
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().message == (dir / "nope.anpk").string() + ": cannot open for reading");
  const auto path = dir / "big.anpk";
  REQUIRE(bake::write_file_atomic(path.string(), std::vector<std::byte>(100)).ok());
  auto big = read_file_bytes(path.string(), 99);
  REQUIRE_FALSE(big.ok());
  CHECK(big.error().message == path.string() + ": file is 100 bytes, over the limit of 99");
  CHECK(read_file_bytes(path.string(), 100)->size() == 100);
}

}  // namespace anima::test
