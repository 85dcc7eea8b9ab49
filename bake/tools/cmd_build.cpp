// anima-bake build: expands a content manifest into bake steps and runs the out-of-date ones
// (docs/content-pipeline.md). --list prints the steps instead, for other build systems.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "anima/bake/content_build.h"
#include "anima/bake/manifest.h"
#include "commands.h"

namespace anima::tools {
namespace {

struct BuildArgs {
  std::string content;
  std::string output;
  std::string format = "text";
  std::string motiondata;
  int jobs = 0;
  bool dry_run = false;
  bool list = false;
  bool force = false;
  bool quiet = false;
};

void print_out(std::string_view line) {
  std::fwrite(line.data(), 1, line.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

void print_err(std::string_view line) {
  std::fflush(stdout);
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fputc('\n', stderr);
}

void run_build(const BuildArgs& a) {
  bake::PlanOptions plan_options;
  if (!a.motiondata.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(a.motiondata, ec)) {
      fail("build", "--motiondata: '" + a.motiondata + "' is not a folder");
      return;
    }
    plan_options.motiondata_dir = a.motiondata;
  }
  auto format = bake::parse_step_list_format(a.format);
  if (!format) {
    fail("build", format.error().message);
    return;
  }
  if (!a.list && a.format != "text") {
    fail("build", "--format only applies to --list");
    return;
  }
  auto plan = bake::plan_content(a.content, a.output, plan_options);
  if (!plan) {
    fail("build", plan.error().message);
    return;
  }
  if (a.list) {
    auto text = bake::format_steps(*plan, *format);
    if (!text) {
      fail("build", text.error().message);
      return;
    }
    std::fwrite(text->data(), 1, text->size(), stdout);
    return;
  }

  bake::BuildOptions options;
  options.executable = bake::current_executable();
  options.jobs = a.jobs;
  options.force = a.force;
  options.dry_run = a.dry_run;
  if (!a.quiet) options.print = print_out;
  options.print_error = print_err;
  auto report = bake::build_content(*plan, options);
  if (!report) {
    fail("build", report.error().message);
    return;
  }
  std::string summary = report->summary();
  if (!plan->skipped.empty()) {
    summary += " (" + std::to_string(plan->skipped.size()) +
               (plan->skipped.size() == 1 ? " entry" : " entries") +
               " skipped: they need --motiondata)";
  }
  if (!report->ok()) {
    fail("build", summary);
    return;
  }
  if (!a.quiet) print_out("anima-bake build: " + summary);
}

}  // namespace

void register_build(CLI::App& app) {
  auto args = std::make_shared<BuildArgs>();
  auto* cmd = app.add_subcommand(
      "build", "Bake a content folder's manifest into packs, skipping up-to-date steps");
  cmd->add_option("content", args->content, "content folder holding anima.json, or a manifest")
      ->required();
  cmd->add_option("-o,--output", args->output, "folder the packs are written to")->required();
  cmd->add_option("-j,--jobs", args->jobs, "steps run at once (default: hardware threads)")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("-n,--dry-run", args->dry_run, "report what would bake; run and write nothing");
  cmd->add_flag("--list", args->list, "print the steps instead of running them");
  cmd->add_option("--format", args->format, "format of --list: text, json or cmake");
  cmd->add_flag("-f,--force", args->force, "rebake every step");
  cmd->add_flag("-q,--quiet", args->quiet, "print only errors");
  cmd->add_option("--motiondata", args->motiondata,
                  "folder for $motiondata/ paths; entries using them are skipped without it");
  cmd->callback([args] { run_build(*args); });
}

}  // namespace anima::tools
