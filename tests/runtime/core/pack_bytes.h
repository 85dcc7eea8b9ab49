// Byte-level helpers for pack tests and the pack fuzzer: little-endian loads and stores, and
// re-sealing a mutated pack's sizes and hashes. Core only (no doctest, no other module).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "anima/core/pack.h"

namespace anima::test {

inline uint64_t le_load(const std::byte* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= uint64_t(p[i]) << (8 * i);
  return v;
}
inline void le_store(std::byte* p, int n, uint64_t v) {
  for (int i = 0; i < n; ++i) p[i] = std::byte(uint8_t(v >> (8 * i)));
}

// Sets the total size, recomputes every in-range section hash and then the file hash, in place, so
// that a mutated pack passes those checks and is judged by its structure alone.
inline void reseal_pack(std::vector<std::byte>& b) {
  if (b.size() < pack_format::kHeaderSize) return;
  le_store(b.data() + 16, 8, b.size());
  const uint64_t count = le_load(b.data() + 8, 4);
  if (count > pack_format::kMaxSections) return;
  for (uint64_t i = 0; i < count; ++i) {
    const uint64_t e = pack_format::kHeaderSize + i * pack_format::kSectionEntrySize;
    if (e + pack_format::kSectionEntrySize > b.size()) break;
    const uint64_t offset = le_load(b.data() + e + 8, 8);
    const uint64_t size = le_load(b.data() + e + 16, 8);
    if (offset > b.size() || size > b.size() - offset) continue;
    le_store(b.data() + e + 24, 8,
             pack_hash(std::span<const std::byte>(b).subspan(size_t(offset), size_t(size))));
  }
  le_store(b.data() + 24, 8,
           pack_hash(std::span<const std::byte>(b).subspan(pack_format::kHeaderSize)));
}

}  // namespace anima::test
