// Human-readable text dump of a pack (what `anima-bake dump` prints), for bug reports and review.
//
// The dump lists the header, the section table (index, tag, version, name, offset, size, hash) and
// then describes every section through its kind in the section registry (SectionKind::describe,
// anima/core/section_registry.h; by default anima::default_section_registry()): the skeleton's
// joint tree with parents, mirror partners and rest transforms; each clip's rate, frames,
// duration, looping and root-motion travel; a mesh's counts and bounds; clip roles; a latent
// model's dimensions, clips, hyperparameters, channel counts and sizes. Unknown tags, and known
// tags of a version this build does not read, are shown as raw bytes. `full` adds every frame,
// vertex, index and matrix value (large for real packs). Costs are linear in the pack size; nothing
// is written anywhere.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "anima/core/result.h"
#include "anima/core/section_registry.h"

namespace anima::bake {

struct DumpOptions {
  bool full = false;        // every value instead of summaries
  size_t raw_preview = 64;  // bytes of an unknown section shown without `full`
};

// Appends the dump of `bytes` to `out`. Fails without touching `out` when the pack does not open.
// When a known section fails to decode, `out` still receives the whole dump with that section
// marked "error: ...", and the first such error is returned. `registry` null: the default one.
Result<void> dump_pack(std::span<const std::byte> bytes, const DumpOptions& options,
                       std::string& out, const SectionRegistry* registry = nullptr);

}  // namespace anima::bake
