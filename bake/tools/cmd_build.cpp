// anima-bake build (placeholder until implemented).
#include <CLI/CLI.hpp>

#include "commands.h"

namespace anima::tools {
void register_build(CLI::App& app) {
  auto* cmd = app.add_subcommand("build", "(not yet implemented)");
  cmd->callback([] { fail("build", "not implemented yet"); });
}
}  // namespace anima::tools
