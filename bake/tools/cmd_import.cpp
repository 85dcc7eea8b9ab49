// anima-bake import (placeholder until implemented).
#include <CLI/CLI.hpp>

#include "commands.h"

namespace anima::tools {
void register_import(CLI::App& app) {
  auto* cmd = app.add_subcommand("import", "(not yet implemented)");
  cmd->callback([] { fail("import", "not implemented yet"); });
}
}  // namespace anima::tools
