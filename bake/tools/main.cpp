// anima-bake: the offline tool that turns source clips into packs.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "anima/bake/latent/train.h"
#include "commands.h"

namespace anima::tools {
int exit_code = 0;
void fail(const char* command, const std::string& message) {
  std::fprintf(stderr, "anima-bake %s: %s\n", command, message.c_str());
  exit_code = 1;
}
}  // namespace anima::tools

int main(int argc, char** argv) {
  anima::bake::latent::retain_freed_memory();
  CLI::App app{"anima-bake: bake motion clips into Anima packs"};
  app.require_subcommand(1);
  anima::tools::register_import(app);
  anima::tools::register_export(app);
  anima::tools::register_dump(app);
  anima::tools::register_build(app);
  anima::tools::register_author(app);
  anima::tools::register_preview(app);
  anima::tools::register_embed(app);
  anima::tools::register_plot(app);
  anima::tools::register_clips(app);
  anima::tools::register_cleanup(app);
  anima::tools::register_segments(app);
  anima::tools::register_interpret(app);
  anima::tools::register_plan(app);
  anima::tools::register_doodle(app);
  anima::tools::register_match(app);
  anima::tools::register_policy(app);
  anima::tools::register_evaluate(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "anima-bake: %s (see anima-bake --help)\n", e.what());
    return 2;
  }
  return anima::tools::exit_code;
}
