// Pack text dump (anima/bake/dump.h): the header, the section table, then every section described
// by its kind in the section registry (the same entries Pack::open validates with).
#include "anima/bake/dump.h"

#include <algorithm>
#include <cstdio>
#include <optional>

#include "anima/core/pack.h"
#include "anima/registry/registry.h"

namespace anima::bake {
namespace {

constexpr auto put = append_printf;

void dump_raw(const PackSection& s, size_t limit, std::string& out) {
  const size_t n = std::min(limit, s.data.size());
  for (size_t row = 0; row < n; row += 16) {
    put(out, "  %06zx ", row);
    std::string text;
    for (size_t k = row; k < row + 16; ++k) {
      if (k < n) {
        const unsigned b = unsigned(s.data[k]);
        put(out, " %02x", b);
        text += (b >= 0x20 && b <= 0x7e) ? char(b) : '.';
      } else {
        out += "   ";
      }
    }
    put(out, "  |%s|\n", text.c_str());
  }
  if (n < s.data.size()) put(out, "  ... %zu more bytes (--full shows all)\n", s.data.size() - n);
}

}  // namespace

Result<void> dump_pack(std::span<const std::byte> bytes, const DumpOptions& options,
                       std::string& result, const SectionRegistry* registry) {
  if (!registry) registry = &default_section_registry();
  auto pack = Pack::open(bytes);
  if (!pack) return pack.error();
  std::string out;
  const auto sections = pack->sections();
  put(out, "ANPK format version %u, little-endian, %zu sections, %llu bytes, file hash 0x%016llx\n",
      unsigned(pack->format_version()), sections.size(),
      static_cast<unsigned long long>(pack->file_size()),
      static_cast<unsigned long long>(pack->file_hash()));
  size_t width = 4;
  for (const PackSection& s : sections) width = std::max(width, s.name.size());
  put(out, "  %3s  %-4s  %5s  %-*s  %10s  %10s  %s\n", "#", "tag", "ver", int(width), "name",
      "offset", "size", "hash");
  for (size_t i = 0; i < sections.size(); ++i) {
    const PackSection& s = sections[i];
    put(out, "  %3zu  %-4s  %5u  %-*s  %10llu  %10zu  0x%016llx\n", i, fourcc_string(s.tag).c_str(),
        unsigned(s.version), int(width), s.name.c_str(), static_cast<unsigned long long>(s.offset),
        s.data.size(), static_cast<unsigned long long>(s.hash));
  }

  std::optional<Error> first_error;
  DescribeOptions describe;
  describe.full = options.full;
  for (size_t i = 0; i < sections.size(); ++i) {
    const PackSection& s = sections[i];
    put(out, "\nsection %zu %s '%s' (version %u, %zu bytes)", i, fourcc_string(s.tag).c_str(),
        s.name.c_str(), unsigned(s.version), s.data.size());
    const SectionKind* kind = registry->find(s.tag, s.version);
    if (!kind) {
      const std::vector<uint16_t> readable = registry->versions(s.tag);
      if (readable.empty()) {
        out += ": unknown section type, shown raw\n";
      } else {
        std::string list;
        for (uint16_t v : readable) list += (list.empty() ? "" : ", ") + std::to_string(v);
        put(out, ": version %u is not readable by this build (it reads %s), shown raw\n",
            unsigned(s.version), list.c_str());
      }
      dump_raw(s, options.full ? s.data.size() : options.raw_preview, out);
      continue;
    }
    out += ": ";
    if (auto ok = kind->validate(*pack, s); !ok) {
      put(out, "%s\n  error: %s\n", kind->title, ok.error().message.c_str());
      if (!first_error) first_error = ok.error();
      continue;
    }
    kind->describe(*pack, s, describe, out);
  }
  result += out;
  if (first_error) return *first_error;
  return {};
}

}  // namespace anima::bake
