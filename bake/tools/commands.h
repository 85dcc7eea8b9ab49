// anima-bake subcommands. Each registers itself on the CLI11 app; its callback sets `exit_code`.
// Every command reports errors as one line "anima-bake <cmd>: <message>" on stderr and exits 1.
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace anima::tools {

extern int exit_code;

void register_import(CLI::App& app);
void register_export(CLI::App& app);
void register_dump(CLI::App& app);
void register_build(CLI::App& app);
void register_author(CLI::App& app);
void register_preview(CLI::App& app);
void register_embed(CLI::App& app);
void register_plot(CLI::App& app);
void register_clips(CLI::App& app);  // content pipeline: clip sets (cmd_clips.cpp)
void register_cleanup(CLI::App& app);  // foot-skate cleanup (cmd_cleanup.cpp)
void register_segments(CLI::App& app);   // segment databases (cmd_segments.cpp)
void register_interpret(CLI::App& app);  // example-based control (cmd_interpret.cpp)
void register_plan(CLI::App& app);   // grasp-based motion planner (cmd_plan.cpp)
void register_doodle(CLI::App& app);  // motion doodles (cmd_doodle.cpp)
void register_match(CLI::App& app);  // motion matching: match-db, match-rollout (cmd_match.cpp)
void register_clips(CLI::App& app);
void register_policy(CLI::App& app);    // latent controllers (cmd_policy.cpp)
void register_evaluate(CLI::App& app);  // controller evaluation (cmd_evaluate.cpp)  // content pipeline: clip sets (cmd_clips.cpp)

// Prints "anima-bake <command>: <message>" to stderr and sets exit_code to 1.
void fail(const char* command, const std::string& message);

}  // namespace anima::tools
