// Pack: a versioned, checksummed, 16-byte-aligned binary container of sections
// (docs/pack-format.md).
//
// Pack::open() validates the header, the section table, every section's offset, size and
// alignment, the per-section hashes and the whole-file hash before it returns; afterwards the
// section views are safe to read. It does not copy: `bytes` must outlive the Pack and every view.
// Errors name the section (tag and name) or the header field and the byte offset involved.
// The typed readers in sections.h decode section payloads into runtime objects, validating every
// count and index again. Thread-safe once opened (immutable).
//
// Given a SectionRegistry (anima/core/section_registry.h; anima::default_section_registry() in
// anima/registry/registry.h knows every kind of this runtime), open() also decodes and validates
// every section whose tag the registry knows, after the container checks, so that a pack that
// opens is known to be readable; unknown tags stay allowed (forward compatibility).
//
// Lifetime rules:
// - A Pack never owns bytes. Its PackSection::data views point into the buffer it was opened
//   from, which must stay alive and unchanged for as long as the Pack, any copy of it, or any
//   PackSection or span taken from it is used.
// - PackBuffer is the usual owner of those bytes: it either owns them (read_file, or a vector
//   handed over by move) or borrows memory the engine owns (borrow(): no copy; the engine promises
//   the memory outlives the PackBuffer and every Pack opened from it). Moving a PackBuffer keeps
//   the bytes where they are, so Packs opened from it stay valid across the move; destroying or
//   reassigning it invalidates them.
// - Objects decoded from sections (Skeleton, ClipSet, LatentModel, ...) own their data and do not
//   borrow from the buffer; they may outlive it.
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

class SectionRegistry;

class Pack {
 public:
  // Container checks (docs/pack-format.md); with `registry`, then registry->validate_all().
  static Result<Pack> open(std::span<const std::byte> bytes,
                           const SectionRegistry* registry = nullptr);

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

// The bytes of one pack, owned or borrowed (see the lifetime rules above). Move-only, so that an
// owned buffer cannot be copied by accident; default-constructed it is empty.
class PackBuffer {
 public:
  PackBuffer() = default;
  // The moved-from buffer is left empty; the bytes themselves do not move.
  PackBuffer(PackBuffer&& other) noexcept;
  PackBuffer& operator=(PackBuffer&& other) noexcept;
  PackBuffer(const PackBuffer&) = delete;
  PackBuffer& operator=(const PackBuffer&) = delete;

  // Takes ownership of `bytes` without copying them.
  static PackBuffer own(std::vector<std::byte> bytes);
  // Borrows engine-owned memory without copying: `bytes` must outlive this PackBuffer and every
  // Pack opened from it, and must not change meanwhile.
  static PackBuffer borrow(std::span<const std::byte> bytes);
  // Reads a whole file into an owned buffer (read_file_bytes; refuses files over max_bytes).
  static Result<PackBuffer> read_file(const std::string& path, size_t max_bytes = size_t(1) << 31);

  std::span<const std::byte> bytes() const { return view_; }
  size_t size() const { return view_.size(); }
  bool empty() const { return view_.empty(); }
  // True when this buffer owns its bytes (own, read_file); false when borrowed or empty.
  bool owns() const { return !owned_.empty(); }

  // Pack::open over bytes(); the Pack borrows from this buffer.
  Result<Pack> open(const SectionRegistry* registry = nullptr) const;

 private:
  std::vector<std::byte> owned_;
  std::span<const std::byte> view_;
};

// Reads a whole file into memory (runtime-side convenience for hosts and tools; engines usually
// hand Pack::open their own buffer). Refuses files over max_bytes.
Result<std::vector<std::byte>> read_file_bytes(const std::string& path, size_t max_bytes = size_t(1)
                                                                                           << 31);

}  // namespace anima
