// The default section registry: every section kind this runtime knows (docs/registry.md).
//
//   auto pack = anima::Pack::open(bytes, &anima::default_section_registry());
//
// validates every known section of the pack once, at open; `anima-bake dump` describes sections
// through the same registry. A module that adds a section kind exposes its kinds
// (e.g. latent::section_kinds()) and adds one line to default_section_registry() in
// runtime/registry/src/registry.cpp.
#pragma once

#include "anima/core/section_registry.h"

namespace anima {

// Built once on first use (thread-safe), immutable afterwards: core (SKEL, CLIP, MESH, ROLE) and
// latent (LATM).
const SectionRegistry& default_section_registry();

}  // namespace anima
