// The shared PayloadReader (anima/core/payload.h): every method's bounds check, its messages
// (section label, what, payload byte offset) and counts that would overflow a byte total.
#include <doctest/doctest.h>

#include <bit>

#include "anima/core/payload.h"
#include "pack_test_util.h"

namespace anima::test {
namespace {

std::vector<std::byte> bytes_of(std::initializer_list<int> v) {
  std::vector<std::byte> out;
  for (int b : v) out.push_back(std::byte(uint8_t(b)));
  return out;
}

}  // namespace

TEST_CASE("payload reader: scalars, strings and padding, little-endian") {
  std::vector<std::byte> b =
      bytes_of({0x34, 0x12, 0x78, 0x56, 0x34, 0x12, 3, 'a', 'b', 'c', 0, 0, 0, 0, 0, 0});
  PackSection s;
  s.tag = fourcc("XTST");
  s.name = "t";
  s.data = b;
  PayloadReader r(s);
  uint16_t a = 0;
  uint32_t c = 0;
  REQUIRE(r.u16(a, "a"));
  CHECK(a == 0x1234);
  REQUIRE(r.u32(c, "c"));
  CHECK(c == 0x12345678u);
  CHECK(r.offset() == 6);
  // A string's length is a u32: bytes 6-9 are 3, 'a', 'b', 'c' = 0x63626103, far too long.
  std::string str;
  CHECK_FALSE(r.string(str, "name"));
  CHECK(r.error().message ==
        "section XTST 't': name at payload byte 6 claims 1667391747 bytes (at most 255)");

  put_u32(b, 6, 3);
  b[10] = std::byte{'x'};
  b[11] = std::byte{'y'};
  b[12] = std::byte{'z'};
  PayloadReader r2(b, "label: ");
  REQUIRE(r2.skip(6, "head"));
  REQUIRE(r2.string(str, "name"));
  CHECK(str == "xyz");
  REQUIRE(r2.align());
  CHECK(r2.offset() == 16);
  CHECK(r2.end());
  CHECK_FALSE(r2.skip(1, "more"));
  CHECK(r2.error().message ==
        "label: more needs 1 bytes at payload byte 16 but only 0 remain (payload is 16 bytes)");
}

TEST_CASE("payload reader: array counts are checked before anything is sized") {
  const std::vector<std::byte> b(32, std::byte{0});
  PayloadReader r(b, "x: ");
  std::vector<double> d;
  // 2^61 doubles would overflow a 64-bit byte count; refused without allocating.
  CHECK_FALSE(r.f64s(d, uint64_t(1) << 61, "big"));
  CHECK(d.empty());
  CHECK(r.error().message ==
        "x: big needs 18446744073709551615 bytes at payload byte 0 but only 32 remain (payload "
        "is 32 bytes)");
  CHECK_FALSE(r.f64s(d, 5, "five"));
  CHECK(d.empty());
  REQUIRE(r.f64s(d, 4, "four"));
  CHECK(d.size() == 4);
  CHECK(r.end());
  PayloadReader f(b, "x: ");
  CHECK(f.fits(4, 8, "entry"));
  CHECK_FALSE(f.fits(5, 8, "entry"));
  CHECK(f.error().message == "x: entry count 5 cannot fit in the 32 bytes after payload byte 0");
  CHECK_FALSE(f.fits(UINT64_MAX, 1, "entry"));
}

TEST_CASE("payload reader: reserved fields, ranges, NUL bytes, padding, trailing bytes") {
  std::vector<std::byte> b(16, std::byte{0});
  put_u32(b, 0, 5);
  put_u32(b, 4, 9);
  PayloadReader r(b, "s: ");
  uint32_t v = 0;
  REQUIRE(r.u32_in(v, 1, 5, "count"));
  CHECK_FALSE(r.u32_in(v, 1, 5, "other"));
  CHECK(r.error().message == "s: other 9 at payload byte 4 is outside [1, 5]");
  PayloadReader z(b, "s: ");
  CHECK_FALSE(z.zero_u32("reserved field"));
  CHECK(z.error().message == "s: reserved field at payload byte 0 is 5 (expected 0)");

  std::vector<std::byte> str = bytes_of({2, 0, 0, 0, 'a', 0, 0, 0});
  PayloadReader n(str, "s: ");
  std::string out;
  CHECK_FALSE(n.string(out, "name"));
  CHECK(n.error().message == "s: name at payload byte 0 contains a NUL byte");

  std::vector<std::byte> pad = bytes_of({1, 0, 0, 0, 0, 7, 0, 0});
  PayloadReader p(pad, "s: ");
  uint8_t one = 0;
  REQUIRE(p.u8(one, "one"));
  CHECK_FALSE(p.align());
  CHECK(p.error().message ==
        "s: alignment padding needs 15 bytes at payload byte 1 but only 7 "
        "remain (payload is 8 bytes)");
  std::vector<std::byte> pad16(16, std::byte{0});
  pad16[9] = std::byte{7};
  PayloadReader p16(pad16, "s: ");
  REQUIRE(p16.u8(one, "one"));
  CHECK_FALSE(p16.align());
  CHECK(p16.error().message == "s: padding byte at payload byte 9 is not zero");

  PayloadReader t(pad16, "s: ");
  REQUIRE(t.skip(4, "head"));
  CHECK_FALSE(t.end());
  CHECK(t.error().message == "s: 12 unexpected bytes after the last field at payload byte 4");

  std::vector<std::byte> fl(12, std::byte{0});
  put_u32(fl, 0, std::bit_cast<uint32_t>(1.5f));
  put_u64(fl, 4, std::bit_cast<uint64_t>(-2.25));
  PayloadReader fr(fl, "s: ");
  float f = 0;
  double d = 0;
  REQUIRE(fr.f32(f, "f"));
  REQUIRE(fr.f64(d, "d"));
  CHECK(f == 1.5f);
  CHECK(d == -2.25);
}

TEST_CASE("check_section_kind: wrong tag and unknown version name the section") {
  PackSection s;
  s.tag = fourcc("SKEL");
  s.version = 3;
  s.name = "m";
  CHECK(check_section_kind(s, fourcc("SKEL"), 1).error().message ==
        "section SKEL 'm': unknown section version 3 (this runtime reads version 1)");
  CHECK(check_section_kind(s, fourcc("CLIP"), 1).error().message ==
        "section SKEL 'm': is not a CLIP section");
  s.version = 1;
  CHECK(check_section_kind(s, fourcc("SKEL"), 1).ok());
}

}  // namespace anima::test
