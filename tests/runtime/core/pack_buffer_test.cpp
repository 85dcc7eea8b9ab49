// PackBuffer: owning (moved-in vector, read_file) and borrowing (engine memory) buffers, and the
// lifetime rules of anima/core/pack.h: Packs view the buffer's bytes in place, across moves.
#include <doctest/doctest.h>

#include <fstream>

#include "anima/core/section_registry.h"
#include "anima/core/sections.h"
#include "pack_test_util.h"

namespace anima::test {

TEST_CASE("PackBuffer: owning a moved-in vector keeps the bytes where they were") {
  auto bytes = golden_bytes("pack_v1.anpk");
  const std::byte* where = bytes.data();
  PackBuffer buffer = PackBuffer::own(std::move(bytes));
  CHECK(buffer.owns());
  CHECK(buffer.size() == 5296);
  CHECK(buffer.bytes().data() == where);  // no copy
  auto pack = buffer.open();
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  CHECK(pack->sections()[0].data.data() == where + 288);
  // Moving the buffer moves ownership, not the bytes: the Pack's views stay valid.
  PackBuffer moved = std::move(buffer);
  CHECK(buffer.empty());  // NOLINT(bugprone-use-after-move): the documented moved-from state
  CHECK_FALSE(buffer.owns());
  CHECK(moved.bytes().data() == where);
  auto sk = read_skeleton(*pack);
  REQUIRE(sk.ok());
  CHECK(sk->joint_count() == 7);
  PackBuffer assigned;
  assigned = std::move(moved);
  CHECK(assigned.bytes().data() == where);
  CHECK(moved.empty());  // NOLINT(bugprone-use-after-move)
}

TEST_CASE("PackBuffer: borrowing engine memory copies nothing") {
  const auto engine_memory = golden_bytes("pack_v1.anpk");
  PackBuffer buffer = PackBuffer::borrow(engine_memory);
  CHECK_FALSE(buffer.owns());
  CHECK(buffer.bytes().data() == engine_memory.data());
  SectionRegistry registry;
  REQUIRE(registry.add(core_section_kinds()).ok());
  auto pack = buffer.open(&registry);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  CHECK(pack->find(kSectionMesh)->data.data() == engine_memory.data() + 4320);
  // An empty buffer is not a pack.
  CHECK(PackBuffer().open().error().message == open_error({}));
}

TEST_CASE("PackBuffer: read_file owns the file's bytes and names the file in errors") {
  const auto golden = golden_bytes("pack_v1.anpk");
  const auto path = (scratch_dir("pack_buffer") / "v1.anpk").string();
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(golden.data()), std::streamsize(golden.size()));
  }
  auto buffer = PackBuffer::read_file(path);
  REQUIRE_MESSAGE(buffer.ok(), buffer.error().message);
  CHECK(buffer->owns());
  CHECK(std::equal(golden.begin(), golden.end(), buffer->bytes().begin(), buffer->bytes().end()));
  CHECK(buffer->open().ok());
  auto small = PackBuffer::read_file(path, 100);
  REQUIRE_FALSE(small.ok());
  CHECK(small.error().message == path + ": file is 5296 bytes, over the limit of 100");
  auto missing = PackBuffer::read_file(path + ".nope");
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().message == path + ".nope: cannot open for reading");
}

}  // namespace anima::test
