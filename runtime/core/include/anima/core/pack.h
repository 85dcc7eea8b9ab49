// Pack: a versioned, checksummed, 16-byte-aligned binary container of sections (docs/pack-format.md).
//
// Pack::open() validates the header, the section table, every section's offset, size and
// alignment, the per-section hashes and the whole-file hash before it returns; afterwards the
// section views are safe to read. It does not copy: `bytes` must outlive the Pack and every view.
// Errors name the section (tag and name) or the header field and the byte offset involved.
// The typed readers in sections.h decode section payloads into runtime objects, validating every
// count and index again. Thread-safe once opened (immutable).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/result.h"

namespace anima {

// FourCC tag: four ASCII characters, first character in the lowest byte.
constexpr uint32_t fourcc(const char (&s)[5]) {
  return uint32_t(uint8_t(s[0])) | uint32_t(uint8_t(s[1])) << 8 | uint32_t(uint8_t(s[2])) << 16 |
         uint32_t(uint8_t(s[3])) << 24;
}
std::string fourcc_string(uint32_t tag);

namespace pack_format {
inline constexpr char kMagic[4] = {'A', 'N', 'P', 'K'};
// Format versions are never reused. 1: first release.
inline constexpr uint16_t kVersion = 1;
inline constexpr uint8_t kLittleEndian = 1;
inline constexpr size_t kAlignment = 16;
inline constexpr size_t kHeaderSize = 32;
inline constexpr size_t kSectionEntrySize = 64;
inline constexpr size_t kMaxSectionName = 31;  // bytes, NUL-padded to 32
inline constexpr uint32_t kMaxSections = 4096;
}  // namespace pack_format

// 64-bit FNV-1a, the hash used for sections and the whole file.
uint64_t pack_hash(std::span<const std::byte> bytes);

struct PackSection {
  uint32_t tag = 0;
  uint16_t version = 0;
  std::string name;
  std::span<const std::byte> data;
  uint64_t offset = 0;  // payload position in the file (for dumps and error messages)
  uint64_t hash = 0;    // FNV-1a 64 of data, as stored in the table (verified by open)
};

class Pack {
 public:
  static Result<Pack> open(std::span<const std::byte> bytes);

  uint16_t format_version() const { return version_; }
  uint64_t file_size() const { return file_size_; }
  // FNV-1a 64 of every byte after the header, as stored in the header (verified by open).
  uint64_t file_hash() const { return file_hash_; }
  std::span<const PackSection> sections() const { return sections_; }
  // First section with this tag and (when non-empty) this name; nullptr when absent.
  const PackSection* find(uint32_t tag, std::string_view name = {}) const;
  // All sections with this tag, in file order.
  std::vector<const PackSection*> find_all(uint32_t tag) const;

 private:
  uint16_t version_ = 0;
  uint64_t file_size_ = 0;
  uint64_t file_hash_ = 0;
  std::vector<PackSection> sections_;
};

// Reads a whole file into memory (runtime-side convenience for hosts and tools; engines usually
// hand Pack::open their own buffer). Refuses files over max_bytes.
Result<std::vector<std::byte>> read_file_bytes(const std::string& path,
                                               size_t max_bytes = size_t(1) << 31);

}  // namespace anima
