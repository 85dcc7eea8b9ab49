// Pack::open on damaged copies of the golden v1 pack: every flipped bit and every truncation is
// refused, payload damage names the section, and each header and table field has its own message.
#include <doctest/doctest.h>

#include <cctype>

#include "anima/core/sections.h"
#include "pack_test_util.h"

namespace anima::test {
namespace {

// True when `message` mentions "section <i>" as a whole number.
bool names_section(const std::string& message, size_t i) {
  const std::string key = "section " + std::to_string(i);
  for (size_t at = message.find(key); at != std::string::npos; at = message.find(key, at + 1)) {
    const size_t end = at + key.size();
    if (end == message.size() || !std::isdigit(static_cast<unsigned char>(message[end])))
      return true;
  }
  return false;
}

std::string section_label(const PackSection& s, size_t i) {
  return "pack: section " + std::to_string(i) + " " + fourcc_string(s.tag) + " '" + s.name + "'";
}

}  // namespace

TEST_CASE("pack corruption: a flipped bit in any section payload is refused, naming the section") {
  const auto golden = golden_bytes("pack_v1.anpk");
  auto pack = Pack::open(golden);
  REQUIRE(pack.ok());
  auto bytes = golden;
  size_t tried = 0;
  for (size_t i = 0; i < pack->sections().size(); ++i) {
    const PackSection& s = pack->sections()[i];
    const std::string expected = section_label(s, i) + ": hash mismatch";
    for (size_t b = 0; b < s.data.size(); ++b) {
      const size_t at = size_t(s.offset) + b;
      // Every bit of the first 64 bytes (counts and names live there); one rotating bit elsewhere.
      for (int bit = 0; bit < 8; ++bit) {
        if (b >= 64 && bit != int(b % 8)) continue;
        bytes[at] ^= std::byte(uint8_t(1u << bit));
        const std::string e = open_error(bytes);
        bytes[at] = golden[at];
        ++tried;
        if (e.rfind(expected, 0) != 0) {
          FAIL_CHECK("byte " << at << " bit " << bit << ": " << e);
          return;
        }
      }
    }
  }
  CHECK(tried > 5000);
  CHECK(bytes == golden);
}

TEST_CASE("pack corruption: a flipped bit anywhere in the header, table or padding is refused") {
  const auto golden = golden_bytes("pack_v1.anpk");
  auto pack = Pack::open(golden);
  REQUIRE(pack.ok());
  auto bytes = golden;
  const size_t table_end = entry_at(pack->sections().size());
  const auto check_flip = [&](size_t at, int bit) {
    bytes[at] ^= std::byte(uint8_t(1u << bit));
    const std::string e = open_error(bytes);
    bytes[at] = golden[at];
    return e;
  };
  for (size_t at = 0; at < table_end; ++at) {
    for (int bit = 0; bit < 8; ++bit) {
      const std::string e = check_flip(at, bit);
      REQUIRE_MESSAGE(e.rfind("pack: ", 0) == 0, "byte " << at << " bit " << bit << " opened");
      if (at >= pack_format::kHeaderSize) {
        // Damage to an entry's offset, size or hash is reported against that entry.
        const size_t i = (at - pack_format::kHeaderSize) / pack_format::kSectionEntrySize;
        const size_t field = (at - pack_format::kHeaderSize) % pack_format::kSectionEntrySize;
        if (field >= 8 && field < 32) {
          CHECK_MESSAGE(names_section(e, i), "byte " << at << " bit " << bit << ": " << e);
        }
      }
    }
  }
  // The trailing padding after the last section (5291..5295).
  const PackSection& last = pack->sections().back();
  const size_t end = size_t(last.offset) + last.data.size();
  REQUIRE(end < golden.size());
  for (size_t at = end; at < golden.size(); ++at) {
    CHECK(check_flip(at, 3) == "pack: padding byte " + std::to_string(at) +
                                   " after the last section (section 3) is 0x08 (expected 0)");
  }
}

TEST_CASE("pack corruption: the file truncated at every offset, or extended, is refused") {
  const auto golden = golden_bytes("pack_v1.anpk");
  const std::span<const std::byte> all(golden);
  for (size_t n = 0; n < golden.size(); ++n) {
    const std::string e = open_error(all.first(n));
    if (n < 32) {
      REQUIRE(e == "pack: header truncated: " + std::to_string(n) +
                       " bytes, a pack starts with a 32-byte header");
    } else if (n < 288) {
      REQUIRE(e == "pack: section table truncated at byte " + std::to_string(n) +
                       " (4 entries end at byte 288)");
    } else {
      REQUIRE(e == "pack: header: total size 5296 at byte 16 does not match the " +
                       std::to_string(n) + " bytes given (truncated)");
    }
  }
  auto longer = golden;
  longer.resize(golden.size() + 16);
  CHECK(open_error(longer) ==
        "pack: header: total size 5296 at byte 16 does not match the 5312 bytes given (trailing "
        "bytes)");
}

TEST_CASE("pack corruption: each header field has its own message") {
  const auto golden = golden_bytes("pack_v1.anpk");
  auto b = golden;
  b[0] = std::byte{'X'};
  CHECK(open_error(b) ==
        "pack: header: bad magic XNPK at byte 0 (expected ANPK; not an Anima pack)");
  b = golden;
  b[3] = std::byte{0x01};
  CHECK(open_error(b) ==
        "pack: header: bad magic 0x01504e41 at byte 0 (expected ANPK; not an Anima pack)");
  b = golden;
  put_u16(b, 4, 7);
  CHECK(open_error(b) == "pack: header: unknown format version 7 (this runtime reads version 1)");
  b = golden;
  b[6] = std::byte{2};
  CHECK(open_error(b) == "pack: header: endianness byte 2 at byte 6 (expected 1, little-endian)");
  b = golden;
  b[7] = std::byte{0x80};
  CHECK(open_error(b) == "pack: header: reserved byte 7 is 0x80 (expected 0)");
  b = golden;
  put_u32(b, 8, 0xFFFFFFFFu);
  CHECK(open_error(b) ==
        "pack: header: section count 4294967295 at byte 8 exceeds the limit of 4096");
  b = golden;
  put_u32(b, 8, 4096);
  CHECK(open_error(b) ==
        "pack: section table truncated at byte 5296 (4096 entries end at byte 262176)");
  b = golden;
  put_u32(b, 12, 9);
  CHECK(open_error(b) == "pack: header: reserved field at byte 12 is 9 (expected 0)");
  b = golden;
  put_u64(b, 16, 5280);
  CHECK(open_error(b) ==
        "pack: header: total size 5280 at byte 16 does not match the 5296 bytes given (trailing "
        "bytes)");
  b = golden;
  b[24] ^= std::byte{1};
  CHECK(contains(open_error(b), "pack: header: file hash mismatch (header says 0x"));
  CHECK(contains(open_error(b), "the section table or the stored hash is corrupt"));
  // Fewer sections than entries: the stale fourth entry is left in what is now padding.
  b = golden;
  put_u32(b, 8, 3);
  CHECK(open_error(b) ==
        "pack: padding byte 224 after the section table (before section 0) is 0x58 (expected 0)");
}

TEST_CASE("pack corruption: hostile section table entries get clean, specific errors") {
  const auto golden = golden_bytes("pack_v1.anpk");
  const size_t e2 = entry_at(2);  // MESH 'body'
  auto b = golden;
  for (size_t k = 0; k < 32; ++k) b[e2 + 32 + k] = std::byte{'a'};
  CHECK(open_error(b) ==
        "pack: section 2 MESH: name at byte 192 is not NUL-terminated within 32 bytes");
  b = golden;
  b[e2 + 32] = std::byte{0};
  CHECK(open_error(b) == "pack: section 2 MESH: name at byte 192 is empty");
  b = golden;
  b[e2 + 33] = std::byte{'\n'};
  CHECK(open_error(b) ==
        "pack: section 2 MESH: name byte at 193 is 0x0a (expected printable ASCII)");
  b = golden;
  b[e2 + 40] = std::byte{'z'};
  CHECK(open_error(b) == "pack: section 2 MESH: name byte at 200 is 0x7a (expected NUL padding)");
  b = golden;
  b[e2] = std::byte{0x01};
  CHECK(open_error(b) ==
        "pack: section 2 0x48534501: tag at byte 160 is not four printable ASCII characters");
  b = golden;
  put_u16(b, e2 + 6, 1);
  CHECK(open_error(b) == "pack: section 2 MESH 'body': flags 1 at byte 166 (expected 0)");
  b = golden;
  put_u64(b, e2 + 8, 4328);
  CHECK(open_error(b) == "pack: section 2 MESH 'body': offset 4328 is not 16-byte aligned");
  b = golden;
  put_u64(b, e2 + 8, 256);
  CHECK(open_error(b) ==
        "pack: section 2 MESH 'body': offset 256 lies inside the header or section table (which "
        "end at byte 288)");
  b = golden;
  put_u64(b, e2 + 8, 0xFFFFFFFFFFFFFFF0ull);
  CHECK(open_error(b) ==
        "pack: section 2 MESH 'body': bytes 18446744073709551600+928 run past "
        "the end of the 5296-byte file");
  b = golden;
  put_u64(b, e2 + 16, 0xFFFFFFFFFFFFFFFFull);
  CHECK(open_error(b) ==
        "pack: section 2 MESH 'body': bytes 4320+18446744073709551615 run past "
        "the end of the 5296-byte file");
  b = golden;
  put_u64(b, e2 + 8, 688);  // on top of CLIP 'moves'
  CHECK(open_error(b) == "pack: section 2 MESH 'body': bytes 688+928 overlap section 1");
  b = golden;
  put_u64(b, entry_at(1) + 16, 3648);  // CLIP grows into MESH
  CHECK(open_error(b) == "pack: section 2 MESH 'body': bytes 4320+928 overlap section 1");
  // A second MESH 'body': the XTST entry renamed.
  b = golden;
  const size_t e3 = entry_at(3);
  put_u32(b, e3, fourcc("MESH"));
  for (size_t k = 0; k < 32; ++k) b[e3 + 32 + k] = std::byte{0};
  for (size_t k = 0; k < 4; ++k) b[e3 + 32 + k] = std::byte("body"[k]);
  CHECK(open_error(b) == "pack: section 3 MESH 'body': duplicates section 2");
  b = golden;
  put_u64(b, e2 + 24, 0x1234);
  CHECK(open_error(b) ==
        "pack: section 2 MESH 'body': hash mismatch (table says "
        "0x0000000000001234, payload at byte 4320 hashes to 0x6184cf0e78025d99)");
}

TEST_CASE("pack layout: table order need not follow file order; empty sections are fine") {
  const auto golden = golden_bytes("pack_v1.anpk");
  auto b = golden;
  // Swap entries 0 and 2.
  for (size_t k = 0; k < 64; ++k) std::swap(b[entry_at(0) + k], b[entry_at(2) + k]);
  CHECK(contains(open_error(b), "file hash mismatch"));
  reseal_pack(b);
  auto pack = Pack::open(b);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  CHECK(pack->sections()[0].name == "body");
  CHECK(read_mesh(*pack).ok());
  CHECK(read_skeleton(*pack).ok());
  // The XTST section shrunk to nothing.
  b = golden;
  put_u64(b, entry_at(3) + 16, 0);
  for (size_t at = 5248; at < b.size(); ++at) b[at] = std::byte{0};
  reseal_pack(b);
  pack = Pack::open(b);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  CHECK(pack->sections()[3].data.empty());
  CHECK(read_skeleton(*pack).ok());
  CHECK(read_clip_set(*pack).ok());
  CHECK(read_mesh(*pack).ok());
}

}  // namespace anima::test
