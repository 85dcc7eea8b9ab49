// anima-bake dump (placeholder until implemented).
#include <CLI/CLI.hpp>

#include "commands.h"

namespace anima::tools {
void register_dump(CLI::App& app) {
  auto* cmd = app.add_subcommand("dump", "(not yet implemented)");
  cmd->callback([] { fail("dump", "not implemented yet"); });
}
}  // namespace anima::tools
