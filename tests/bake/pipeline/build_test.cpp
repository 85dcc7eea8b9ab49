// build_content(): stamps, up-to-date decisions, dependencies, failures and parallel runs.
// Steps run a fake anima-bake (a shell script) that logs each run and writes its -o output from
// its arguments and the content of its inputs, so every decision is observable and the tests do
// not depend on what the real subcommands bake.
#include <doctest/doctest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../../test_util.h"
#include "build_test_util.h"
#include "anima/bake/content_build.h"
#include "anima/bake/manifest.h"

namespace fs = std::filesystem;
using anima::test::read_text;
using anima::test::write_text;
using anima::bake::BuildOptions;
using anima::bake::BuildReport;
using anima::bake::ContentPlan;
using anima::bake::StepState;
using anima::test::step_states;

namespace {

// Characters named FAIL make it exit 3 with a message; NOWRITE exits 0 without an output.
constexpr const char* kFakeBake = R"SH(#!/bin/sh
echo "$*" >> "$(dirname "$0")/runs.log"
out=""; prev=""
for a in "$@"; do [ "$prev" = "-o" ] && out="$a"; prev="$a"; done
case "$*" in *FAIL*) echo "fake-bake: failing on purpose" >&2; echo "line two" >&2; exit 3;; esac
case "$*" in *NOWRITE*) exit 0;; esac
{ echo "$*"; for a in "$@"; do if [ -f "$a" ] && [ "$a" != "$out" ]; then cat "$a"; fi; done; } > "$out.tmp"
mv "$out.tmp" "$out"
)SH";

struct Fixture {
  fs::path dir;
  fs::path exe;
  fs::path out;
  std::vector<std::string> lines;
  std::vector<std::string> errors;

  explicit Fixture(const std::string& name) : dir(anima::test::scratch_dir(name)) {
    exe = dir / "fake-bake";
    out = dir / "packs";
    write_text(exe, kFakeBake);
    fs::permissions(exe, fs::perms::owner_all);
    write_text(dir / "walk.bvh", "walk v1\n");
  }

  ContentPlan plan(const std::string& text) {
    auto p = anima::bake::plan_manifest(text, "m.json", dir.string(), out.string());
    REQUIRE_MESSAGE(p.ok(), p.error().message);
    return *p;
  }

  BuildReport build(const ContentPlan& p, BuildOptions o = {}) {
    o.executable = exe.string();
    if (o.jobs == 0) o.jobs = 2;
    lines.clear();
    errors.clear();
    o.print = [this](std::string_view l) { lines.emplace_back(l); };
    o.print_error = [this](std::string_view l) { errors.emplace_back(l); };
    auto r = anima::bake::build_content(p, o);
    REQUIRE_MESSAGE(r.ok(), r.error().message);
    return *r;
  }

  int runs() const {
    std::istringstream in(read_text(dir / "runs.log"));
    int n = 0;
    for (std::string l; std::getline(in, l);) ++n;
    return n;
  }
  std::string pack(const std::string& name) const { return (out / (name + ".anpk")).string(); }
};

const char* kManifest = R"({"anima_manifest": 1,
  "characters": [{"name": "hero", "source": "author"},
                 {"name": "walker", "source": "file", "file": "walk.bvh", "scale": 0.01}],
  "clip_sets": [{"name": "walker_set", "character": "walker", "mirror": true}]})";

constexpr StepState kUp = StepState::kUpToDate;
constexpr StepState kBaked = StepState::kBaked;

}  // namespace

TEST_CASE("build: a second build runs nothing; edits rebake exactly the affected steps") {
  Fixture f("build_uptodate");
  ContentPlan plan = f.plan(kManifest);

  BuildReport first = f.build(plan);
  CHECK(step_states(first) == std::vector<StepState>{kBaked, kBaked, kBaked});
  CHECK(first.ok());
  CHECK(first.summary() == "0 up to date, 3 baked");
  CHECK(f.runs() == 3);
  for (const auto& s : plan.steps) {
    CHECK(fs::is_regular_file(s.output));
    CHECK(fs::is_regular_file(anima::bake::stamp_path(s)));
  }
  // The clip set ran after its character and read its output.
  CHECK(read_text(f.pack("walker_set")).find("walk v1") != std::string::npos);
  REQUIRE(f.lines.size() == 3);
  for (const std::string& l : f.lines) {
    CHECK(l.find(" -> ") != std::string::npos);
    CHECK(l.find(" s)") != std::string::npos);
  }
  CHECK(f.lines[0].rfind("[1/3] ", 0) == 0);

  SUBCASE("nothing changed") {
    BuildReport again = f.build(plan);
    CHECK(step_states(again) == std::vector<StepState>{kUp, kUp, kUp});
    CHECK(again.summary() == "3 up to date, 0 baked");
    CHECK(f.runs() == 3);
    CHECK(f.lines[0] == "[1/3] author hero: up to date");
  }
  SUBCASE("an input rewritten with the same bytes is still up to date (hashes, not times)") {
    write_text(f.dir / "walk.bvh", "walk v1\n");
    CHECK(step_states(f.build(plan)) == std::vector<StepState>{kUp, kUp, kUp});
    CHECK(f.runs() == 3);
  }
  SUBCASE("an edited input rebakes its step and the steps that read its output") {
    write_text(f.dir / "walk.bvh", "walk v2\n");
    CHECK(step_states(f.build(plan)) == std::vector<StepState>{kUp, kBaked, kBaked});
    CHECK(f.runs() == 5);
    CHECK(read_text(f.pack("walker_set")).find("walk v2") != std::string::npos);
  }
  SUBCASE("a changed option rebakes only the step whose command changed") {
    std::string text = kManifest;
    text.replace(text.find("\"mirror\": true"), 14, "\"mirror\": false");
    CHECK(step_states(f.build(f.plan(text))) == std::vector<StepState>{kUp, kUp, kBaked});
    CHECK(f.runs() == 4);
  }
  SUBCASE("a changed import option rebakes the import and, as its output changed, the clip set") {
    std::string text = kManifest;
    text.replace(text.find("0.01"), 4, "0.02");
    CHECK(step_states(f.build(f.plan(text))) == std::vector<StepState>{kUp, kBaked, kBaked});
  }
  SUBCASE("a dependency rebaked to identical bytes leaves its users up to date") {
    fs::remove(f.pack("walker"));
    CHECK(step_states(f.build(plan)) == std::vector<StepState>{kUp, kBaked, kUp});
    CHECK(f.runs() == 4);
  }
  SUBCASE("a damaged output is rebaked") {
    write_text(f.pack("hero"), "damaged");
    CHECK(step_states(f.build(plan)) == std::vector<StepState>{kBaked, kUp, kUp});
    CHECK(read_text(f.pack("hero")).find("author hero") == 0);
  }
  SUBCASE("a damaged stamp is rebaked") {
    write_text(anima::bake::stamp_path(plan.steps[0]), "anima-bake-stamp 1\nkey zz\n");
    CHECK(step_states(f.build(plan)) == std::vector<StepState>{kBaked, kUp, kUp});
  }
  SUBCASE("a different anima-bake rebakes everything") {
    std::ofstream(f.exe, std::ios::app) << "# rebuilt\n";
    CHECK(step_states(f.build(plan)) == std::vector<StepState>{kBaked, kBaked, kBaked});
    CHECK(f.runs() == 6);
  }
  SUBCASE("--force rebakes everything") {
    BuildOptions o;
    o.force = true;
    CHECK(step_states(f.build(plan, o)) == std::vector<StepState>{kBaked, kBaked, kBaked});
  }
  SUBCASE("a dry run reports and changes nothing") {
    write_text(f.dir / "walk.bvh", "walk v3\n");
    const std::string stamp_before = read_text(anima::bake::stamp_path(plan.steps[1]));
    BuildOptions o;
    o.dry_run = true;
    BuildReport dry = f.build(plan, o);
    CHECK(step_states(dry) == std::vector<StepState>{kUp, StepState::kWouldBake, StepState::kWouldBake});
    CHECK(dry.summary() == "1 up to date, 2 would bake");
    CHECK(dry.ok());
    CHECK(f.runs() == 3);
    CHECK(read_text(anima::bake::stamp_path(plan.steps[1])) == stamp_before);
    CHECK(read_text(f.pack("walker")).find("walk v1") != std::string::npos);
  }
}

TEST_CASE("build: a failing step shows its stderr, stops its users and leaves no stamp") {
  Fixture f("build_fail");
  ContentPlan plan = f.plan(R"({"anima_manifest": 1,
    "characters": [{"name": "FAIL", "source": "author"}],
    "clip_sets": [{"name": "set", "character": "FAIL"}]})");
  BuildOptions o;
  o.jobs = 1;
  BuildReport r = f.build(plan, o);
  CHECK_FALSE(r.ok());
  CHECK(step_states(r) == std::vector<StepState>{StepState::kFailed, StepState::kNotRun});
  CHECK(r.summary() == "0 up to date, 0 baked, 1 failed, 1 not run");
  CHECK(r.steps[0].log.find("fake-bake: failing on purpose\nline two\n") == 0);
  CHECK(r.steps[0].log.find("exit status 3") != std::string::npos);
  CHECK_FALSE(fs::exists(f.pack("FAIL")));
  CHECK_FALSE(fs::exists(anima::bake::stamp_path(plan.steps[0])));
  CHECK(f.runs() == 1);
  REQUIRE(f.errors.size() >= 4);
  CHECK(f.errors[0].rfind("[1/2] FAILED author FAIL -> ", 0) == 0);
  CHECK(f.errors[1] == "  fake-bake: failing on purpose");
  CHECK(f.errors[2] == "  line two");
  CHECK(f.errors.back() == "not run: clips set (the build stopped after a failure)");
  CHECK(f.lines.empty());
}

TEST_CASE("build: a step that exits 0 without its output fails") {
  Fixture f("build_nowrite");
  ContentPlan plan = f.plan(R"({"anima_manifest": 1,
    "characters": [{"name": "NOWRITE", "source": "author"}]})");
  BuildReport r = f.build(plan);
  CHECK(step_states(r) == std::vector<StepState>{StepState::kFailed});
  CHECK(r.steps[0].log.find("exited 0 but did not write " + f.pack("NOWRITE")) !=
        std::string::npos);
}

TEST_CASE("build: a vanished input fails its step; restoring it needs no rebake") {
  Fixture f("build_fail_again");
  ContentPlan good = f.plan(kManifest);
  REQUIRE(f.build(good).ok());
  fs::remove(f.dir / "walk.bvh");
  BuildReport r = f.build(good);
  CHECK(step_states(r) == std::vector<StepState>{kUp, StepState::kFailed, StepState::kNotRun});
  CHECK(r.steps[1].log.find("input " + (f.dir / "walk.bvh").string() + ": cannot read") == 0);
  write_text(f.dir / "walk.bvh", "walk v1\n");
  CHECK(step_states(f.build(good)) == std::vector<StepState>{kUp, kUp, kUp});
}

TEST_CASE("build: independent steps all run with several jobs") {
  Fixture f("build_parallel");
  std::string text = R"({"anima_manifest": 1, "characters": [)";
  for (const char* name : {"c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7"}) {
    if (text.back() == '}') text += ",";
    text += std::string(R"({"source": "author", "name": ")") + name + "\"}";
  }
  text += "]}";
  ContentPlan plan = f.plan(text);
  BuildOptions o;
  o.jobs = 4;
  BuildReport r = f.build(plan, o);
  CHECK(r.count(StepState::kBaked) == 8);
  CHECK(f.runs() == 8);
  for (const std::string name : {"c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7"}) {
    CHECK(read_text(f.pack(name)).rfind("author " + name, 0) == 0);
  }
  CHECK(f.build(plan, o).count(StepState::kUpToDate) == 8);
}

TEST_CASE("build: keys cover the command, the inputs and the executable") {
  Fixture f("build_keys");
  ContentPlan plan = f.plan(kManifest);
  const auto& walker = plan.steps[1];
  auto k1 = anima::bake::step_key(walker, 1);
  REQUIRE(k1.ok());
  CHECK(*anima::bake::step_key(walker, 1) == *k1);
  CHECK(*anima::bake::step_key(walker, 2) != *k1);
  auto changed_args = walker;
  changed_args.args.back() = "0.02";
  CHECK(*anima::bake::step_key(changed_args, 1) != *k1);
  write_text(f.dir / "walk.bvh", "walk v2\n");
  CHECK(*anima::bake::step_key(walker, 1) != *k1);
  fs::remove(f.dir / "walk.bvh");
  CHECK_FALSE(anima::bake::step_key(walker, 1).ok());
  CHECK(anima::bake::stamp_path(walker) == f.pack("walker") + ".stamp");
}

TEST_CASE("build: an unreadable executable is an error before anything runs") {
  Fixture f("build_noexe");
  ContentPlan plan = f.plan(kManifest);
  BuildOptions o;
  o.executable = (f.dir / "missing-bake").string();
  auto r = anima::bake::build_content(plan, o);
  REQUIRE(!r.ok());
  CHECK(r.error().message.find("executable " + o.executable + ": cannot read") == 0);
  CHECK_FALSE(fs::exists(f.out));
}
