// anima-bake preview (placeholder until implemented).
#include <CLI/CLI.hpp>

#include "commands.h"

namespace anima::tools {
void register_preview(CLI::App& app) {
  auto* cmd = app.add_subcommand("preview", "(not yet implemented)");
  cmd->callback([] { fail("preview", "not implemented yet"); });
}
}  // namespace anima::tools
