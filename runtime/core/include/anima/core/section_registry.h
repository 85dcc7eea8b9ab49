// Section registry: the section kinds a build knows, each as {tag, version, title, validate,
// describe} (docs/registry.md). Pack::open(bytes, &registry) validates every section whose tag the
// registry knows; `anima-bake dump` describes every section through the same entries. Adding a
// section kind is one SectionKind next to its codec plus one line in
// anima::default_section_registry() (anima/registry/registry.h).
//
// Modules expose their kinds as a span of static SectionKind values: core_section_kinds() here
// (SKEL, CLIP, MESH, ROLE), latent::section_kinds() (LATM), and so on. A registry holds pointers to
// those static entries, so it never copies a kind and may be shared between threads once built.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "anima/core/pack.h"
#include "anima/core/result.h"

namespace anima {

struct DescribeOptions {
  bool full = false;  // every value (frames, vertices, matrices) instead of a summary
};

struct SectionKind {
  uint32_t tag = 0;
  uint16_t version = 0;
  const char* title = "";  // what the section is, for dumps: "skeleton", "clip set", ...
  // Decodes the section and checks it against the rest of the pack (e.g. a clip set against its
  // skeleton); the error names the section. Called only for sections of this tag and version.
  Result<void> (*validate)(const Pack& pack, const PackSection& section) = nullptr;
  // Appends a readable description. The first line continues the dump's section heading (it
  // starts with the title, e.g. "skeleton, 7 joints\n"); the lines after it are indented by two
  // spaces. Must not fail or crash on any bytes: a section that does not decode is described by
  // its error ("error: ...").
  void (*describe)(const Pack& pack, const PackSection& section, const DescribeOptions& options,
                   std::string& out) = nullptr;
};

class SectionRegistry {
 public:
  SectionRegistry() = default;

  // Adds kinds (each must outlive the registry: normally static entries). Refuses a null
  // callback, an unprintable tag or a (tag, version) already present.
  Result<void> add(const SectionKind& kind);
  Result<void> add(std::span<const SectionKind> kinds);

  // The kind for this tag and version; nullptr when unknown.
  const SectionKind* find(uint32_t tag, uint16_t version) const;
  // The first kind registered for this tag, whatever its version; nullptr when the tag is unknown.
  const SectionKind* find(uint32_t tag) const;
  // Every registered version of `tag`, in registration order.
  std::vector<uint16_t> versions(uint32_t tag) const;
  std::span<const SectionKind* const> kinds() const { return kinds_; }

  // Validates one section: unknown tags pass (forward compatibility); a known tag with a version
  // this registry does not know is an error naming the section ("section SKEL 'x': unknown
  // section version 2 (this runtime reads version 1)"); otherwise the kind's validate().
  Result<void> validate(const Pack& pack, const PackSection& section) const;
  // validate() for every section in table order; the first error.
  Result<void> validate_all(const Pack& pack) const;

 private:
  std::vector<const SectionKind*> kinds_;
};

// printf-style append for describe() implementations.
void append_printf(std::string& out, const char* format, ...) __attribute__((format(printf, 2, 3)));

// The core module's kinds: SKEL, CLIP, MESH and ROLE (anima/core/sections.h).
std::span<const SectionKind> core_section_kinds();

}  // namespace anima
