// anima-bake dump PACK [--full]: prints a pack as text (anima/bake/dump.h) on stdout.
// Errors: one line "anima-bake dump: <file>: <message>" on stderr, exit 1.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "anima/bake/dump.h"
#include "anima/core/pack.h"
#include "commands.h"

namespace anima::tools {
namespace {
struct DumpArgs {
  std::string pack;
  bool full = false;
};
}  // namespace

void register_dump(CLI::App& app) {
  auto args = std::make_shared<DumpArgs>();
  auto* cmd = app.add_subcommand("dump", "Print a pack (.anpk) as readable text");
  cmd->add_option("pack", args->pack, "Pack file to print")->required();
  cmd->add_flag("--full", args->full, "Print every frame, vertex, index and matrix value");
  cmd->callback([args] {
    // read_file_bytes names the file in its own messages.
    auto bytes = read_file_bytes(args->pack);
    if (!bytes) {
      fail("dump", bytes.error().message);
      return;
    }
    bake::DumpOptions options;
    options.full = args->full;
    std::string text;
    auto ok = bake::dump_pack(*bytes, options, text);
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    if (!ok) fail("dump", args->pack + ": " + ok.error().message);
  });
}
}  // namespace anima::tools
