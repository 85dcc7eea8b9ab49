// PackWriter: assembles sections and writes a pack atomically (temporary file + rename), so a
// failed bake never leaves a partial pack. Section encoders mirror the readers in
// anima/core/sections.h byte for byte (docs/pack-format.md) and write every payload through the
// shared anima::bake::PayloadWriter (anima/bake/payload_writer.h). Each add_* refuses what the
// runtime's decoder would refuse, with a one-line message naming the section.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "anima/core/result.h"
#include "anima/core/sections.h"

namespace anima::bake {

class PackWriter {
 public:
  // Raw section; name at most pack_format::kMaxSectionName bytes; (tag, name) pairs unique.
  Result<void> add_section(uint32_t tag, uint16_t version, std::string name,
                           std::vector<std::byte> payload);
  Result<void> add_skeleton(std::string name, const Skeleton& skeleton);
  Result<void> add_clip_set(const ClipSet& clips);
  Result<void> add_mesh(std::string name, const MeshSection& mesh);
  // ROLE section `name`. Refuses an empty clip set name, empty or repeated roles, empty clip
  // names, more than kMaxClipRoles entries, and (when this writer already holds the CLIP section
  // roles.clip_set) a clip that set does not hold.
  Result<void> add_clip_roles(std::string name, const ClipRoles& roles);

  // The finished pack bytes.
  std::vector<std::byte> bytes() const;
  // Writes bytes() to path through path + ".tmp.<pid>" and rename; creates parent folders.
  Result<void> write_file(const std::string& path) const;

 private:
  struct Entry {
    uint32_t tag;
    uint16_t version;
    std::string name;
    std::vector<std::byte> payload;
  };
  std::vector<Entry> entries_;
};

std::vector<std::byte> encode_skeleton(const Skeleton& skeleton);
std::vector<std::byte> encode_clip_set(const ClipSet& clips);
std::vector<std::byte> encode_mesh(const MeshSection& mesh);
std::vector<std::byte> encode_clip_roles(const ClipRoles& roles);

// Writes arbitrary bytes atomically (temporary file + rename); used by every bake output.
Result<void> write_file_atomic(const std::string& path, const std::vector<std::byte>& bytes);

}  // namespace anima::bake
