// The manifest's "cleanup" clip-set kind: expansion into `anima-bake cleanup` (sources, clips,
// thresholds), its one-line errors, and end to end with the real anima-bake: the step's output is
// exactly what the command writes, a second build finds it up to date, a changed threshold rebakes
// the cleanup step only, and an out-of-range threshold fails the step with the command's line.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "../../test_util.h"
#include "build_test_util.h"
#include "anima/bake/content_build.h"
#include "anima/bake/manifest.h"

namespace fs = std::filesystem;
using anima::bake::BuildOptions;
using anima::bake::BuildReport;
using anima::bake::ContentPlan;
using anima::bake::StepState;
using anima::test::step_states;

namespace {

std::string manifest(const std::string& cleanup_fields) {
  return R"({"anima_manifest": 1,
    "characters": [{"name": "humanoid", "source": "author"}],
    "clip_sets": [{"name": "walks", "character": "humanoid", "clips": ["walk", "run"]},
                  {"name": "clean", "kind": "cleanup", )" +
         cleanup_fields + "}]}";
}

struct Fixture {
  fs::path dir;
  fs::path out;
  std::vector<std::string> errors;
  explicit Fixture(const std::string& name) : dir(anima::test::scratch_dir(name)), out(dir / "packs") {}
  anima::Result<ContentPlan> plan(const std::string& text) const {
    return anima::bake::plan_manifest(text, "m.json", dir.string(), out.string());
  }
  std::string error(const std::string& text) const {
    auto r = plan(text);
    REQUIRE_MESSAGE(!r.ok(), "manifest was accepted: ", text);
    return r.error().message;
  }
  BuildReport build(const ContentPlan& p) {
    BuildOptions o;
    o.executable = anima::test::bin_dir() + "/anima-bake";
    o.jobs = 2;
    errors.clear();
    o.print_error = [&](std::string_view l) { errors.emplace_back(l); };
    auto r = anima::bake::build_content(p, o);
    REQUIRE_MESSAGE(r.ok(), r.error().message);
    return *r;
  }
  std::string pack(const std::string& name) const {
    return (out / (name + ".anpk")).lexically_normal().string();
  }
};

}  // namespace

TEST_CASE("cleanup step: expands to anima-bake cleanup with its clips and thresholds") {
  Fixture f("cleanup_step_plan");
  auto p = f.plan(manifest(R"("clip_set": "walks", "clips": ["walk"],
      "options": {"contact_height": 0.04, "release_cone": 60, "ground": 0})"));
  REQUIRE_MESSAGE(p.ok(), p.error().message);
  REQUIRE(p->steps.size() == 3);
  const auto& s = p->steps[2];
  CHECK(s.id == "cleanup clean");
  CHECK(s.entry == "clip_sets[1]");
  CHECK(s.deps == std::vector<size_t>{1});
  CHECK(s.inputs == std::vector<std::string>{f.pack("walks")});
  // Options in key order (JSON objects are unordered; sorted keys keep step keys stable).
  CHECK(s.args == std::vector<std::string>{"cleanup", f.pack("walks"), "-o", f.pack("clean"), "--quiet",
                                           "--clip", "walk", "--contact-height", "0.04", "--ground", "0",
                                           "--release-cone", "60"});
  auto from_character = f.plan(manifest(R"("character": "humanoid")"));
  REQUIRE_MESSAGE(from_character.ok(), from_character.error().message);
  CHECK(from_character->steps[2].deps == std::vector<size_t>{0});
  CHECK(from_character->steps[2].args ==
        std::vector<std::string>{"cleanup", f.pack("humanoid"), "-o", f.pack("clean"), "--quiet"});
}

TEST_CASE("cleanup step: each bad field gives its own one-line message") {
  Fixture f("cleanup_step_errors");
  CHECK(f.error(manifest(R"("clips": ["walk"])")) ==
        "m.json: clip_sets[1].character: missing (expected the name of a character or a clip set)");
  CHECK(f.error(manifest(R"("character": "humanoid", "clip_set": "walks")")) ==
        "m.json: clip_sets[1].clip_set: give either character or clip_set, not both");
  CHECK(f.error(manifest(R"("character": "nobody")")) ==
        "m.json: clip_sets[1].character: no character named 'nobody'");
  CHECK(f.error(manifest(R"("clip_set": "humanoid")")).find("expected a clip set") != std::string::npos);
  const std::string unknown = f.error(manifest(R"("character": "humanoid", "options": {"speed": 1})"));
  CHECK(unknown.rfind("m.json: clip_sets[1].options.speed: unknown cleanup option (expected ground, ", 0) == 0);
  CHECK(f.error(manifest(R"("character": "humanoid", "options": {"ground": "low"})")) ==
        "m.json: clip_sets[1].options.ground: expected a finite number, got string");
  CHECK(f.error(manifest(R"("character": "humanoid", "options": [1])")) ==
        "m.json: clip_sets[1].options: expected an object, got array");
  CHECK(f.error(manifest(R"("character": "humanoid", "rate": 30)")).find("clip_sets[1].rate: unknown field") !=
        std::string::npos);
}

TEST_CASE("cleanup step: the real anima-bake bakes it like the command, then finds it up to date") {
  Fixture f("cleanup_step_build");
  // Every threshold key, so a key the command does not know fails here.
  const std::string all = R"("contact_height": 0.03, "contact_speed": 0.45, "release_speed": 0.5,
      "release_cone": 69, "blend_out": 0.2)";
  auto plan = f.plan(manifest(R"("clip_set": "walks", "clips": ["walk"], "options": {)" + all + "}"));
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  const BuildReport first = f.build(*plan);
  INFO("errors: ", f.errors.empty() ? std::string() : f.errors[0]);
  REQUIRE(first.ok());
  CHECK(step_states(first) == std::vector<StepState>(3, StepState::kBaked));
  // The same bytes as anima-bake cleanup run by hand.
  const fs::path by_hand = f.dir / "by_hand.anpk";
  auto direct = anima::test::run_bake("cleanup " + f.pack("walks") + " --clip walk -o " + by_hand.string(), f.dir);
  REQUIRE(direct.status == 0);
  CHECK(anima::test::read_text(by_hand) == anima::test::read_text(f.pack("clean")));
  CHECK(anima::test::read_text(by_hand) != anima::test::read_text(f.pack("walks")));  // walk changed

  CHECK(step_states(f.build(*plan)) == std::vector<StepState>(3, StepState::kUpToDate));
  auto changed = f.plan(manifest(R"("clip_set": "walks", "clips": ["walk"], "options": {"blend_out": 0.3})"));
  REQUIRE(changed.ok());
  CHECK(step_states(f.build(*changed)) ==
        std::vector<StepState>{StepState::kUpToDate, StepState::kUpToDate, StepState::kBaked});

  auto bad = f.plan(manifest(R"("clip_set": "walks", "options": {"contact_height": 5})"));
  REQUIRE(bad.ok());
  fs::remove(f.pack("clean"));
  const BuildReport failed = f.build(*bad);
  CHECK_FALSE(failed.ok());
  CHECK(failed.steps[2].state == StepState::kFailed);
  bool named = false;
  for (const std::string& l : f.errors) named |= l.find("anima-bake cleanup: --contact-height") != std::string::npos;
  CHECK(named);
  CHECK_FALSE(fs::exists(f.pack("clean")));
}
