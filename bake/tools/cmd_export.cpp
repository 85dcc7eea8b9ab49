// anima-bake export (placeholder until implemented).
#include <CLI/CLI.hpp>

#include "commands.h"

namespace anima::tools {
void register_export(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "(not yet implemented)");
  cmd->callback([] { fail("export", "not implemented yet"); });
}
}  // namespace anima::tools
