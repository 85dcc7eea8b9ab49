// anima::default_section_registry(): one line per module that defines section kinds.
#include "anima/registry/registry.h"

#include <cstdio>
#include <cstdlib>

#include "anima/control/policy.h"
#include "anima/latent/model.h"
#include "anima/segments/database.h"
#include "anima/matching/database.h"

namespace anima {

const SectionRegistry& default_section_registry() {
  static const SectionRegistry registry = [] {
    SectionRegistry r;
    for (std::span<const SectionKind> kinds : {
             core_section_kinds(),     // SKEL, CLIP, MESH, ROLE
             latent::section_kinds(),  // LATM
             segments::section_kinds(),  // SEGD
             matching::section_kinds(),  // MTCH
             control::section_kinds(), // PLCY
         }) {
      if (auto ok = r.add(kinds); !ok) {
        // Two modules claiming one (tag, version) is a programming error caught by every test run.
        std::fprintf(stderr, "anima: %s\n", ok.error().message.c_str());
        std::abort();
      }
    }
    return r;
  }();
  return registry;
}

}  // namespace anima
