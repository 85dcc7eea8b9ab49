// Running a content plan: the engine behind `anima-bake build` (docs/content-pipeline.md).
//
// build_content() runs each out-of-date step of a ContentPlan as a child process
// (`<executable> <step.args...>`), up to `jobs` at once, a step only after every step it depends
// on has succeeded. A step is up to date when its stamp (<output>.stamp) holds the step key and
// the output's hash: the key hashes the step's command line, the content of every input file and
// the content of the executable, so edits, option changes and a rebuilt anima-bake all rebake
// exactly the steps they affect, and timestamps (touch, checkout, copy) never matter. A dependent
// step is keyed after its dependencies finish, so a rebake that reproduces the same bytes leaves
// dependents up to date.
//
// A failing step (non-zero exit, or exit 0 without writing its output) is reported with its
// stderr; its old stamp is gone so it reruns next time, steps depending on it do not run and no
// new steps start. The subcommands write their outputs atomically, so a failed step never leaves
// a partial output. POSIX only (posix_spawn, poll). Not thread-safe against another build of the
// same output folder.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "anima/bake/manifest.h"
#include "anima/core/result.h"

namespace anima::bake {

struct BuildOptions {
  std::string executable;  // the anima-bake each step runs; its bytes are part of every key
  int jobs = 0;            // steps run at once; 0 = hardware threads
  bool force = false;      // rebake every step
  bool dry_run = false;    // decide and report, run nothing, write nothing
  // Progress lines ("[2/5] author humanoid -> packs/humanoid.anpk (0.4 s)") and the stderr of
  // steps that succeeded; null prints nothing.
  std::function<void(std::string_view line)> print;
  // The line of a failed step, its stderr, and the steps left unrun; null prints nothing.
  std::function<void(std::string_view line)> print_error;
};

enum class StepState { kUpToDate, kBaked, kWouldBake, kFailed, kNotRun };

struct StepOutcome {
  StepState state = StepState::kNotRun;
  double seconds = 0.0;  // wall time of the child process
  std::string log;       // the child's stderr (and its stdout when stderr was empty), bounded
};

struct BuildReport {
  std::vector<StepOutcome> steps;  // parallel to ContentPlan::steps
  int count(StepState s) const;
  bool ok() const { return count(StepState::kFailed) == 0 && count(StepState::kNotRun) == 0; }
  // "3 up to date, 2 baked" (+ ", 1 failed, 1 not run" when non-zero; "would bake" in a dry run).
  std::string summary() const;
};

// Errors only for a build that cannot start (unreadable executable); failing steps are reported
// in the BuildReport.
Result<BuildReport> build_content(const ContentPlan& plan, const BuildOptions& options);

// 64-bit FNV-1a of a file's content, streamed in 64 KiB blocks.
Result<uint64_t> hash_file(const std::string& path);
// Where a step's stamp lives: next to the output.
std::string stamp_path(const BakeStep& step);
// The step key: the command line, each input's path and content hash, and the executable's hash.
Result<uint64_t> step_key(const BakeStep& step, uint64_t executable_hash);

// The absolute path of the running executable (/proc/self/exe), or "" when unknown.
std::string current_executable();

}  // namespace anima::bake
