// anima-bake content (placeholder until implemented).
#include <CLI/CLI.hpp>

#include "commands.h"

namespace anima::tools {
void register_content(CLI::App& app) {
  auto* cmd = app.add_subcommand("content", "(not yet implemented)");
  cmd->callback([] { fail("content", "not implemented yet"); });
}
}  // namespace anima::tools
