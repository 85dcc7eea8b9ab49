// Pack container reader (docs/pack-format.md). Every check happens before any view is handed
// out; errors are one line naming the header field or the section and the byte offset.
#include "anima/core/pack.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>

#include "anima/core/section_registry.h"

namespace anima {
namespace {

uint16_t load_u16(const std::byte* p) {
  return static_cast<uint16_t>(uint16_t(p[0]) | uint16_t(p[1]) << 8);
}
uint32_t load_u32(const std::byte* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t load_u64(const std::byte* p) {
  return uint64_t(load_u32(p)) | uint64_t(load_u32(p + 4)) << 32;
}

std::string hex64(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string hex8(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x", v & 0xffu);
  return buf;
}

bool printable(uint8_t c) { return c >= 0x20 && c <= 0x7e; }

// Section table entry layout (64 bytes).
constexpr size_t kEntryTag = 0, kEntryVersion = 4, kEntryFlags = 6, kEntryOffset = 8,
                 kEntrySize = 16, kEntryHash = 24, kEntryName = 32;

}  // namespace

std::string fourcc_string(uint32_t tag) {
  std::string s(4, ' ');
  bool ok = true;
  for (int i = 0; i < 4; ++i) {
    const uint8_t c = static_cast<uint8_t>(tag >> (8 * i));
    ok = ok && printable(c);
    s[i] = static_cast<char>(c);
  }
  if (ok) return s;
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", tag);
  return buf;
}

uint64_t pack_hash(std::span<const std::byte> bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (std::byte b : bytes) {
    h ^= static_cast<uint64_t>(b);
    h *= 0x100000001b3ull;
  }
  return h;
}

Result<Pack> Pack::open(std::span<const std::byte> bytes, const SectionRegistry* registry) {
  using namespace pack_format;
  const size_t file_size = bytes.size();
  const std::byte* p = bytes.data();
  if (file_size < kHeaderSize) {
    return make_error("pack: header truncated: " + std::to_string(file_size) +
                      " bytes, a pack starts with a " + std::to_string(kHeaderSize) +
                      "-byte header");
  }
  if (std::memcmp(p, kMagic, 4) != 0) {
    return make_error("pack: header: bad magic " + fourcc_string(load_u32(p)) +
                      " at byte 0 (expected ANPK; not an Anima pack)");
  }
  const uint16_t version = load_u16(p + 4);
  if (version != kVersion) {
    return make_error("pack: header: unknown format version " + std::to_string(version) +
                      " (this runtime reads version " + std::to_string(kVersion) + ")");
  }
  const uint8_t endian = static_cast<uint8_t>(p[6]);
  if (endian != kLittleEndian) {
    return make_error("pack: header: endianness byte " + std::to_string(endian) +
                      " at byte 6 (expected 1, little-endian)");
  }
  if (p[7] != std::byte{0}) {
    return make_error("pack: header: reserved byte 7 is " + hex8(unsigned(p[7])) + " (expected 0)");
  }
  const uint32_t count = load_u32(p + 8);
  if (count > kMaxSections) {
    return make_error("pack: header: section count " + std::to_string(count) +
                      " at byte 8 exceeds the limit of " + std::to_string(kMaxSections));
  }
  if (load_u32(p + 12) != 0) {
    return make_error("pack: header: reserved field at byte 12 is " +
                      std::to_string(load_u32(p + 12)) + " (expected 0)");
  }
  const uint64_t table_end = kHeaderSize + uint64_t(count) * kSectionEntrySize;
  if (table_end > file_size) {
    return make_error("pack: section table truncated at byte " + std::to_string(file_size) + " (" +
                      std::to_string(count) + " entries end at byte " + std::to_string(table_end) +
                      ")");
  }
  const uint64_t total = load_u64(p + 16);
  if (total != file_size) {
    return make_error("pack: header: total size " + std::to_string(total) +
                      " at byte 16 does not match the " + std::to_string(file_size) +
                      " bytes given (" + (total > file_size ? "truncated" : "trailing bytes") +
                      ")");
  }

  Pack pack;
  pack.version_ = version;
  pack.file_size_ = file_size;
  pack.sections_.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    const std::byte* e = p + kHeaderSize + size_t(i) * kSectionEntrySize;
    PackSection& s = pack.sections_[i];
    s.tag = load_u32(e + kEntryTag);
    s.version = load_u16(e + kEntryVersion);
    const std::string where = "pack: section " + std::to_string(i) + " " + fourcc_string(s.tag);
    const size_t entry_at = kHeaderSize + size_t(i) * kSectionEntrySize;
    for (int k = 0; k < 4; ++k) {
      if (!printable(static_cast<uint8_t>(e[kEntryTag + k]))) {
        return make_error(where + ": tag at byte " + std::to_string(entry_at) +
                          " is not four printable ASCII characters");
      }
    }
    // Name: 1..31 printable bytes, then NUL padding to 32.
    size_t len = 0;
    while (len < 32 && e[kEntryName + len] != std::byte{0}) ++len;
    if (len == 32) {
      return make_error(where + ": name at byte " + std::to_string(entry_at + kEntryName) +
                        " is not NUL-terminated within 32 bytes");
    }
    if (len == 0) {
      return make_error(where + ": name at byte " + std::to_string(entry_at + kEntryName) +
                        " is empty");
    }
    for (size_t k = 0; k < 32; ++k) {
      const uint8_t c = static_cast<uint8_t>(e[kEntryName + k]);
      if (k < len ? !printable(c) : c != 0) {
        return make_error(where + ": name byte at " + std::to_string(entry_at + kEntryName + k) +
                          " is " + hex8(c) +
                          (k < len ? " (expected printable ASCII)" : " (expected NUL padding)"));
      }
    }
    s.name.assign(reinterpret_cast<const char*>(e + kEntryName), len);
    const std::string who = where + " '" + s.name + "'";
    const uint16_t flags = load_u16(e + kEntryFlags);
    if (flags != 0) {
      return make_error(who + ": flags " + std::to_string(flags) + " at byte " +
                        std::to_string(entry_at + kEntryFlags) + " (expected 0)");
    }
    const uint64_t offset = load_u64(e + kEntryOffset);
    const uint64_t size = load_u64(e + kEntrySize);
    if (offset % kAlignment != 0) {
      return make_error(who + ": offset " + std::to_string(offset) + " is not " +
                        std::to_string(kAlignment) + "-byte aligned");
    }
    if (offset < table_end) {
      return make_error(who + ": offset " + std::to_string(offset) +
                        " lies inside the header or section table (which end at byte " +
                        std::to_string(table_end) + ")");
    }
    if (offset > file_size || size > file_size - offset) {
      return make_error(who + ": bytes " + std::to_string(offset) + "+" + std::to_string(size) +
                        " run past the end of the " + std::to_string(file_size) + "-byte file");
    }
    s.offset = offset;
    s.hash = load_u64(e + kEntryHash);
    s.data = bytes.subspan(size_t(offset), size_t(size));
  }

  // Sections must not overlap (checked in file order).
  std::vector<uint32_t> order(count);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const PackSection& x = pack.sections_[a];
    const PackSection& y = pack.sections_[b];
    return x.offset != y.offset ? x.offset < y.offset : a < b;
  });
  uint64_t cursor = table_end;
  uint32_t previous = count;  // none yet
  for (uint32_t i : order) {
    const PackSection& s = pack.sections_[i];
    if (s.offset < cursor) {
      return make_error("pack: section " + std::to_string(i) + " " + fourcc_string(s.tag) + " '" +
                        s.name + "': bytes " + std::to_string(s.offset) + "+" +
                        std::to_string(s.data.size()) + " overlap section " +
                        std::to_string(previous));
    }
    cursor = s.offset + s.data.size();
    previous = i;
  }
  // (tag, name) pairs are unique so that find() is unambiguous.
  std::vector<uint32_t> by_name = order;
  std::sort(by_name.begin(), by_name.end(), [&](uint32_t a, uint32_t b) {
    const PackSection& x = pack.sections_[a];
    const PackSection& y = pack.sections_[b];
    if (x.tag != y.tag) return x.tag < y.tag;
    if (x.name != y.name) return x.name < y.name;
    return a < b;
  });
  for (size_t k = 1; k < by_name.size(); ++k) {
    const PackSection& x = pack.sections_[by_name[k - 1]];
    const PackSection& y = pack.sections_[by_name[k]];
    if (x.tag == y.tag && x.name == y.name) {
      return make_error("pack: section " + std::to_string(by_name[k]) + " " + fourcc_string(y.tag) +
                        " '" + y.name + "': duplicates section " + std::to_string(by_name[k - 1]));
    }
  }

  // Hashes after the structure, so that structural damage gets the more specific message above;
  // each section before the file, so that a corrupt payload is reported by name.
  for (uint32_t i = 0; i < count; ++i) {
    const PackSection& s = pack.sections_[i];
    const uint64_t h = pack_hash(s.data);
    if (h != s.hash) {
      return make_error("pack: section " + std::to_string(i) + " " + fourcc_string(s.tag) + " '" +
                        s.name + "': hash mismatch (table says " + hex64(s.hash) +
                        ", payload at byte " + std::to_string(s.offset) + " hashes to " + hex64(h) +
                        ")");
    }
  }
  // The gaps between sections (and after the table) hold zero padding. Checked after the hashes,
  // so that a section moved or resized by damage is reported by its own name.
  cursor = table_end;
  previous = count;
  for (uint32_t i : order) {
    const PackSection& s = pack.sections_[i];
    for (uint64_t b = cursor; b < s.offset; ++b) {
      if (p[b] != std::byte{0}) {
        const std::string between =
            previous == count ? "after the section table (before section " + std::to_string(i) + ")"
                              : "between section " + std::to_string(previous) + " and section " +
                                    std::to_string(i);
        return make_error("pack: padding byte " + std::to_string(b) + " " + between + " is " +
                          hex8(unsigned(p[b])) + " (expected 0)");
      }
    }
    cursor = s.offset + s.data.size();
    previous = i;
  }
  for (uint64_t b = cursor; b < file_size; ++b) {
    if (p[b] != std::byte{0}) {
      const std::string after =
          previous == count ? "after the section table"
                            : "after the last section (section " + std::to_string(previous) + ")";
      return make_error("pack: padding byte " + std::to_string(b) + " " + after + " is " +
                        hex8(unsigned(p[b])) + " (expected 0)");
    }
  }

  const uint64_t stored = load_u64(p + 24);
  pack.file_hash_ = pack_hash(bytes.subspan(kHeaderSize));
  if (pack.file_hash_ != stored) {
    return make_error("pack: header: file hash mismatch (header says " + hex64(stored) +
                      ", bytes 32.." + std::to_string(file_size) + " hash to " +
                      hex64(pack.file_hash_) +
                      "): the section table or the stored hash is corrupt");
  }
  // Payloads last: the container is sound, so each section is judged by its own codec.
  if (registry) {
    if (auto ok = registry->validate_all(pack); !ok) return ok.error();
  }
  return pack;
}

PackBuffer::PackBuffer(PackBuffer&& other) noexcept
    : owned_(std::move(other.owned_)), view_(other.view_) {
  other.owned_.clear();
  other.view_ = {};
}

PackBuffer& PackBuffer::operator=(PackBuffer&& other) noexcept {
  if (this != &other) {
    owned_ = std::move(other.owned_);
    view_ = other.view_;
    other.owned_.clear();
    other.view_ = {};
  }
  return *this;
}

PackBuffer PackBuffer::own(std::vector<std::byte> bytes) {
  PackBuffer b;
  b.owned_ = std::move(bytes);
  b.view_ = b.owned_;
  return b;
}

PackBuffer PackBuffer::borrow(std::span<const std::byte> bytes) {
  PackBuffer b;
  b.view_ = bytes;
  return b;
}

Result<PackBuffer> PackBuffer::read_file(const std::string& path, size_t max_bytes) {
  auto bytes = read_file_bytes(path, max_bytes);
  if (!bytes) return bytes.error();
  return own(std::move(bytes).value());
}

Result<Pack> PackBuffer::open(const SectionRegistry* registry) const {
  return Pack::open(view_, registry);
}

const PackSection* Pack::find(uint32_t tag, std::string_view name) const {
  for (const PackSection& s : sections_) {
    if (s.tag == tag && (name.empty() || s.name == name)) return &s;
  }
  return nullptr;
}

std::vector<const PackSection*> Pack::find_all(uint32_t tag) const {
  std::vector<const PackSection*> out;
  for (const PackSection& s : sections_) {
    if (s.tag == tag) out.push_back(&s);
  }
  return out;
}

Result<std::vector<std::byte>> read_file_bytes(const std::string& path, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return make_error(path + ": cannot open for reading");
  const std::streamoff end = in.tellg();
  if (end < 0) return make_error(path + ": cannot determine the file size");
  if (static_cast<uint64_t>(end) > max_bytes) {
    return make_error(path + ": file is " + std::to_string(end) + " bytes, over the limit of " +
                      std::to_string(max_bytes));
  }
  std::vector<std::byte> bytes(static_cast<size_t>(end));
  in.seekg(0);
  if (!bytes.empty() && !in.read(reinterpret_cast<char*>(bytes.data()), end)) {
    return make_error(path + ": read failed after " + std::to_string(in.gcount()) + " bytes");
  }
  return bytes;
}

}  // namespace anima
