// anima-bake embed (placeholder until implemented).
#include <CLI/CLI.hpp>

#include "commands.h"

namespace anima::tools {
void register_embed(CLI::App& app) {
  auto* cmd = app.add_subcommand("embed", "(not yet implemented)");
  cmd->callback([] { fail("embed", "not implemented yet"); });
}
}  // namespace anima::tools
