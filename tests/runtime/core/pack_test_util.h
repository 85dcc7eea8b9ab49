// Helpers for the pack reader tests: the checked-in golden packs and byte patching.
#pragma once

#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "../../test_util.h"
#include "anima/core/pack.h"
#include "pack_bytes.h"

namespace anima::test {

// The bytes of golden pack `name` (checked in as tests/golden/<name>.hex).
inline std::vector<std::byte> golden_bytes(const std::string& name) {
  const std::string path = source_dir() + "/tests/golden/" + name + ".hex";
  std::vector<std::byte> bytes;
  REQUIRE_MESSAGE(read_hex_file(path, bytes), path << ": missing or not hex");
  return bytes;
}

// The error Pack::open gives for `bytes`, or "" when it opens.
inline std::string open_error(std::span<const std::byte> bytes) {
  auto pack = Pack::open(bytes);
  return pack.ok() ? std::string() : pack.error().message;
}

inline void put_u16(std::vector<std::byte>& b, size_t at, uint16_t v) {
  le_store(b.data() + at, 2, v);
}
inline void put_u32(std::vector<std::byte>& b, size_t at, uint32_t v) {
  le_store(b.data() + at, 4, v);
}
inline void put_u64(std::vector<std::byte>& b, size_t at, uint64_t v) {
  le_store(b.data() + at, 8, v);
}

// Byte position of section table entry i.
inline size_t entry_at(size_t i) {
  return pack_format::kHeaderSize + i * pack_format::kSectionEntrySize;
}

inline bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

}  // namespace anima::test
