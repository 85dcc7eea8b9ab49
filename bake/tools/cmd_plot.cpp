// anima-bake plot (placeholder until implemented).
#include <CLI/CLI.hpp>

#include "commands.h"

namespace anima::tools {
void register_plot(CLI::App& app) {
  auto* cmd = app.add_subcommand("plot", "(not yet implemented)");
  cmd->callback([] { fail("plot", "not implemented yet"); });
}
}  // namespace anima::tools
