// anima-bake author (placeholder until implemented).
#include <CLI/CLI.hpp>

#include "commands.h"

namespace anima::tools {
void register_author(CLI::App& app) {
  auto* cmd = app.add_subcommand("author", "(not yet implemented)");
  cmd->callback([] { fail("author", "not implemented yet"); });
}
}  // namespace anima::tools
