// Manifest parsing, validation messages and expansion into bake steps.
#include "anima/bake/manifest.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../../test_util.h"

namespace fs = std::filesystem;
using anima::test::write_text;
using anima::bake::BakeStep;
using anima::bake::ContentPlan;
using anima::bake::plan_manifest;
using anima::bake::PlanOptions;

namespace {

struct Fixture {
  fs::path dir = anima::test::scratch_dir("manifest_test");
  fs::path out = dir / "packs";
  Fixture() {
    write_text(dir / "walk.bvh", "HIERARCHY\n");
    write_text(dir / "clips" / "run.bvh", "HIERARCHY\n");
  }
  anima::Result<ContentPlan> plan(const std::string& text, const PlanOptions& o = {}) const {
    return plan_manifest(text, "m.json", dir.string(), out.string(), o);
  }
  // The error message for a manifest that must fail.
  std::string error(const std::string& text) const {
    auto r = plan(text);
    REQUIRE_MESSAGE(!r.ok(), "manifest was accepted: ", text);
    return r.error().message;
  }
  std::string error_for_character(const std::string& fields) const {
    return error(R"({"anima_manifest": 1, "characters": [{)" + fields + "}]}");
  }
  std::string abs(const std::string& rel) const { return (dir / rel).lexically_normal().string(); }
  std::string pack(const std::string& name) const {
    return (out / (name + ".anpk")).lexically_normal().string();
  }
};

}  // namespace

TEST_CASE("manifest: top-level errors name the manifest and the key") {
  Fixture f;
  CHECK(f.error("{").rfind("m.json: invalid JSON: parse error at line 1, column 2", 0) == 0);
  CHECK(f.error("[]") == "m.json: expected a JSON object at the top level, got array");
  CHECK(f.error("{}") == "m.json: anima_manifest: missing (expected 1)");
  CHECK(f.error(R"({"anima_manifest": 2})") ==
        "m.json: anima_manifest: version 2 is not supported (this anima-bake reads version 1)");
  CHECK(f.error(R"({"anima_manifest": "1"})") ==
        "m.json: anima_manifest: expected the integer 1, got string");
  CHECK(f.error(R"({"anima_manifest": 1.5})") ==
        "m.json: anima_manifest: expected the integer 1, got number");
  CHECK(f.error(R"({"anima_manifest": 1, "charcters": []})") ==
        "m.json: charcters: unknown key (expected anima_manifest, comment, characters, clip_sets, "
        "models)");
  CHECK(f.error(R"({"anima_manifest": 1, "comment": 3})") ==
        "m.json: comment: expected a string, got number");
  CHECK(f.error(R"({"anima_manifest": 1, "characters": {}})") ==
        "m.json: characters: expected an array, got object");
  CHECK(f.error(R"({"anima_manifest": 1, "characters": ["humanoid"]})") ==
        "m.json: characters[0]: expected an object, got string");
  CHECK(f.error(R"({"anima_manifest": 1, "characters": [{"name": "a", "name": "b"}]})") ==
        "m.json: characters[0].name: duplicate key");
}

TEST_CASE("manifest: hostile sizes are refused before they cost anything") {
  Fixture f;
  std::string deep =
      R"({"anima_manifest": 1, "comment": )" + std::string(100, '[') + std::string(100, ']') + "}";
  const std::string e = f.error(deep);
  CHECK(e.find("m.json: comment") == 0);
  CHECK(e.find("nested deeper than 32 levels") != std::string::npos);
  std::string big = R"({"anima_manifest": 1, "comment": ")" +
                    std::string(anima::bake::kMaxManifestBytes, 'x') + "\"}";
  CHECK(f.error(big).find("more than the limit of") != std::string::npos);
}

TEST_CASE("manifest: each bad character field gives its own message") {
  Fixture f;
  CHECK(f.error_for_character(R"("name": "a")") ==
        "m.json: characters[0].source: missing (expected 'author' or 'file')");
  CHECK(f.error_for_character(R"("name": "a", "source": "authr")") ==
        "m.json: characters[0].source: expected 'author' or 'file', got 'authr'");
  CHECK(f.error_for_character(R"("name": "a", "source": 7)") ==
        "m.json: characters[0].source: expected a string, got number");
  CHECK(f.error_for_character(R"("name": "a", "source": "author", "colour": "red")") ==
        "m.json: characters[0].colour: unknown field (expected name, inputs, comment, source, "
        "program, roles)");
  CHECK(f.error_for_character(R"("source": "author")") ==
        "m.json: characters[0].name: missing (expected a name)");
  CHECK(f.error_for_character(R"("name": "a b", "source": "author")") ==
        "m.json: characters[0].name: 'a b' is not a valid name (1-64 of A-Z a-z 0-9 _ - ., not "
        "starting with . or -)");
  CHECK(f.error_for_character(R"("name": "../up", "source": "author")").find("not a valid name") !=
        std::string::npos);
  CHECK(f.error_for_character(R"("name": "a", "source": "author", "program": 1)") ==
        "m.json: characters[0].program: expected a string, got number");
  CHECK(f.error_for_character(R"("name": "a", "source": "author", "comment": 1)") ==
        "m.json: characters[0].comment: expected a string, got number");
  CHECK(f.error_for_character(R"("name": "a", "source": "file")") ==
        "m.json: characters[0].file: missing (expected a BVH or glTF path)");
  CHECK(f.error_for_character(R"("name": "a", "source": "file", "file": "")") ==
        "m.json: characters[0].file: expected a non-empty path");
  CHECK(f.error_for_character(R"("name": "a", "source": "file", "file": "nope.bvh")") ==
        "m.json: characters[0].file: 'nope.bvh' is not a file (looked for " + f.abs("nope.bvh") +
            ")");
  CHECK(f.error_for_character(R"("name": "a", "source": "file", "file": "$data/x.bvh")") ==
        "m.json: characters[0].file: unknown variable in '$data/x.bvh' (only $motiondata/ is "
        "defined)");
  CHECK(f.error_for_character(R"("name": "a", "source": "file", "file": "walk.bvh", "scale": 0)") ==
        "m.json: characters[0].scale: 0 is out of range (expected > 0 and <= 1000000)");
  CHECK(
      f.error_for_character(R"("name": "a", "source": "file", "file": "walk.bvh", "scale": "1")") ==
      "m.json: characters[0].scale: expected a number, got string");
  CHECK(
      f.error_for_character(R"("name": "a", "source": "file", "file": "walk.bvh", "rate": 5000)") ==
      "m.json: characters[0].rate: 5000 is out of range (expected > 0 and <= 1000)");
  CHECK(f.error_for_character(
            R"("name": "a", "source": "file", "file": "walk.bvh", "inputs": ["x.bin"])") ==
        "m.json: characters[0].inputs[0]: 'x.bin' is not a file (looked for " + f.abs("x.bin") +
            ")");
  CHECK(f.error_for_character(
            R"("name": "a", "source": "file", "file": "walk.bvh", "inputs": "x")") ==
        "m.json: characters[0].inputs: expected an array of strings, got string");
  // A field of the other source kind is unknown for this one.
  CHECK(f.error_for_character(R"("name": "a", "source": "author", "file": "walk.bvh")") ==
        "m.json: characters[0].file: unknown field (expected name, inputs, comment, source, "
        "program, roles)");
  CHECK(f.error(R"({"anima_manifest": 1, "characters": [{"name": "a", "source": "author"},
                   {"name": "a", "source": "author"}]})") ==
        "m.json: characters[1].name: 'a' is already the name of characters[0]");
}

TEST_CASE("manifest: each bad clip set and model field gives its own message") {
  Fixture f;
  const std::string head =
      R"({"anima_manifest": 1, "characters": [{"name": "hero", "source": "author"}], )";
  auto clip_set = [&](const std::string& fields) {
    return f.error(head + R"("clip_sets": [{"name": "set", )" + fields + "}]}");
  };
  CHECK(f.error(head + R"("clip_sets": [{"name": "set"}]})") ==
        "m.json: clip_sets[0].character: missing (expected a name)");
  CHECK(clip_set(R"("character": "ghost")") ==
        "m.json: clip_sets[0].character: no character named 'ghost'");
  CHECK(clip_set(R"("character": "hero", "kind": "clip")") ==
        "m.json: clip_sets[0].kind: expected 'clips' or 'cleanup', got 'clip'");
  CHECK(clip_set(R"("character": "hero", "clips": "walk")") ==
        "m.json: clip_sets[0].clips: expected an array of strings, got string");
  CHECK(clip_set(R"("character": "hero", "clips": ["walk", 3])") ==
        "m.json: clip_sets[0].clips[1]: expected a string, got number");
  CHECK(clip_set(R"("character": "hero", "clips": ["walk", "walk"])") ==
        "m.json: clip_sets[0].clips[1]: 'walk' is listed twice");
  CHECK(clip_set(R"("character": "hero", "rate": 0)") ==
        "m.json: clip_sets[0].rate: 0 is out of range (expected > 0 and <= 1000)");
  CHECK(clip_set(R"("character": "hero", "mirror": 1)") ==
        "m.json: clip_sets[0].mirror: expected true or false, got number");
  CHECK(clip_set(R"("character": "hero", "scale": 2)") ==
        "m.json: clip_sets[0].scale: unknown field (expected name, inputs, comment, kind, "
        "character, clips, rate, mirror)");
  CHECK(f.error(head + R"("clip_sets": [{"name": "a", "character": "hero"},
                                        {"name": "b", "character": "a"}]})") ==
        "m.json: clip_sets[1].character: 'a' is clip_sets[0], expected a character");
  CHECK(f.error(head + R"("clip_sets": [{"name": "hero", "character": "hero"}]})") ==
        "m.json: clip_sets[0].name: 'hero' is already the name of characters[0]");
  CHECK(f.error(head + R"("models": [{"name": "m", "kind": "gplvm"}]})") ==
        "m.json: models[0].kind: expected one of 'embed', 'policy', 'matching', got 'gplvm'");
  CHECK(f.error(head + R"("models": [{"name": "m"}]})") ==
        "m.json: models[0].kind: missing (expected one of 'embed', 'policy', 'matching')");
  CHECK(f.error(head + R"("models": {}})") == "m.json: models: expected an array, got object");
}

TEST_CASE("manifest: each bad embed field gives its own message") {
  Fixture f;
  const std::string head = R"({"anima_manifest": 1, "characters": [{"name": "hero", "source": )"
                           R"("author"}], "clip_sets": [{"name": "set", "character": "hero"}], )";
  auto model = [&](const std::string& fields) {
    return f.error(head + R"("models": [{"name": "m", "kind": "embed", )" + fields + "}]}");
  };
  CHECK(model(R"("clips": ["walk"])") ==
        "m.json: models[0].character: missing (expected the name of a character or a clip set)");
  CHECK(model(R"("character": "hero", "clip_set": "set")") ==
        "m.json: models[0].clip_set: give either character or clip_set, not both");
  CHECK(model(R"("character": "ghost")") ==
        "m.json: models[0].character: no character named 'ghost'");
  CHECK(model(R"("character": "set")") ==
        "m.json: models[0].character: 'set' is clip_sets[0], expected a character");
  CHECK(model(R"("clip_set": "hero")") ==
        "m.json: models[0].clip_set: 'hero' is characters[0], expected a clip set");
  CHECK(model(R"("character": "hero", "clips": ["walk", "walk"])") ==
        "m.json: models[0].clips[1]: 'walk' is listed twice");
  CHECK(model(R"("character": "hero", "preset": "dance")") ==
        "m.json: models[0].preset: expected 'locomotion' or 'strikes', got 'dance'");
  CHECK(model(R"("character": "hero", "options": [1])") ==
        "m.json: models[0].options: expected an object, got array");
  CHECK(model(R"("character": "hero", "options": {"latent_dims": 3})")
            .rfind("m.json: models[0].options.latent_dims: unknown embed option (expected "
                   "latent_dim, mirror, ",
                   0) == 0);
  CHECK(model(R"("character": "hero", "options": {"latent_dim": null})") ==
        "m.json: models[0].options.latent_dim: expected a number, true/false, a string or an "
        "array of numbers, got null");
  CHECK(model(R"("character": "hero", "options": {"dynamics_gamma": [0.005, "a"]})") ==
        "m.json: models[0].options.dynamics_gamma[1]: expected a number, got string");
  CHECK(model(R"("character": "hero", "options": {"dynamics_input": "a;b"})") ==
        "m.json: models[0].options.dynamics_input: expected a non-empty string without control "
        "characters or ';'");
  CHECK(
      model(R"("character": "hero", "latent_dim": 4)")
          .rfind(
              "m.json: models[0].latent_dim: unknown field (expected name, inputs, comment, kind, "
              "character, clip_set, clips, preset, options)",
              0) == 0);
}

TEST_CASE("manifest: embed models depend on their source pack and pass every option") {
  Fixture f;
  auto plan = f.plan(R"({
    "anima_manifest": 1,
    "models": [
      {"name": "walk", "kind": "embed", "character": "humanoid", "clips": ["walk", "walk_turn"],
       "preset": "locomotion",
       "options": {"mirror": false, "iterations": 250, "connectivity_weight": 0.1,
                   "gradient_tolerance": 1e-7, "dynamics_gamma": [0.005, 0.5, 0.0001],
                   "dynamics_input": "previous_velocity", "scale_weight_with_n": true}},
      {"name": "fromset", "kind": "embed", "clip_set": "set"}
    ],
    "clip_sets": [{"name": "set", "character": "humanoid"}],
    "characters": [{"name": "humanoid", "source": "author"}]})");
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  REQUIRE(plan->steps.size() == 4);
  CHECK(plan->steps[0].id == "author humanoid");
  CHECK(plan->steps[1].id == "clips set");
  const BakeStep& walk = plan->steps[2];
  CHECK(walk.id == "embed walk");
  CHECK(walk.entry == "models[0]");
  CHECK(walk.output == f.pack("walk"));
  CHECK(walk.deps == std::vector<size_t>{0});
  CHECK(walk.inputs == std::vector<std::string>{f.pack("humanoid")});
  CHECK(walk.args == std::vector<std::string>{"embed",
                                              f.pack("humanoid"),
                                              "-o",
                                              f.pack("walk"),
                                              "--name",
                                              "walk",
                                              "--quiet",
                                              "--clips",
                                              "walk,walk_turn",
                                              "--preset",
                                              "locomotion",
                                              "--set",
                                              "connectivity_weight=0.1",
                                              "--set",
                                              "dynamics_gamma=0.005,0.5,0.0001",
                                              "--set",
                                              "dynamics_input=previous_velocity",
                                              "--set",
                                              "gradient_tolerance=0.0000001",
                                              "--set",
                                              "iterations=250",
                                              "--set",
                                              "mirror=false",
                                              "--set",
                                              "scale_weight_with_n=true"});
  // (--set options come in key order, JSON objects being unordered; each key appears once.)
  const BakeStep& set = plan->steps[3];
  CHECK(set.id == "embed fromset");
  CHECK(set.deps == std::vector<size_t>{1});
  CHECK(set.args == std::vector<std::string>{"embed", f.pack("set"), "-o", f.pack("fromset"),
                                             "--name", "fromset", "--quiet"});
}

TEST_CASE("manifest: a matching database indexes its embed model's clips from the model's source") {
  Fixture f;
  auto plan = f.plan(R"({
    "anima_manifest": 1,
    "models": [
      {"name": "mm", "kind": "matching", "model": "walk",
       "options": {"weights": [0.75, 1, 1, 2, 1.5], "rate": 30, "drop_first": 1, "hip": "Hips"}},
      {"name": "walk", "kind": "embed", "clip_set": "set", "clips": ["walk", "walk_turn"]},
      {"name": "every", "kind": "matching", "character": "humanoid"}
    ],
    "clip_sets": [{"name": "set", "character": "humanoid"}],
    "characters": [{"name": "humanoid", "source": "author"}]})");
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  REQUIRE(plan->steps.size() == 5);
  const BakeStep* mm = nullptr;
  const BakeStep* every = nullptr;
  for (const BakeStep& s : plan->steps) {
    if (s.id == "matching mm") mm = &s;
    if (s.id == "matching every") every = &s;
  }
  REQUIRE(mm != nullptr);
  REQUIRE(every != nullptr);
  CHECK(mm->entry == "models[0]");
  CHECK(mm->output == f.pack("mm"));
  // The model's source (the clip set), not the model: no wait for training.
  CHECK(mm->inputs == std::vector<std::string>{f.pack("set")});
  REQUIRE(mm->deps.size() == 1);
  CHECK(plan->steps[mm->deps[0]].id == "clips set");
  CHECK(mm->args == std::vector<std::string>{"match-db", f.pack("set"), "-o", f.pack("mm"),
                                             "--name", "mm", "--quiet", "--clips", "walk,walk_turn",
                                             "--drop-first", "1", "--hip", "Hips", "--rate", "30",
                                             "--weights", "0.75,1,1,2,1.5"});
  CHECK(every->args == std::vector<std::string>{"match-db", f.pack("humanoid"), "-o",
                                                f.pack("every"), "--name", "every", "--quiet",
                                                "--all-clips"});

  const std::string head = R"({"anima_manifest": 1, "characters": [{"name": "hero", "source": )"
                           R"("author"}], "models": [{"name": "walk", "kind": "embed", )"
                           R"("character": "hero"}, {"name": "p", "kind": "policy", "model": "walk"}, )";
  auto model = [&](const std::string& fields) {
    return f.error(head + R"({"name": "m", "kind": "matching", )" + fields + "}]}");
  };
  CHECK(model(R"("model": "ghost")") == "m.json: models[2].model: no model named 'ghost'");
  CHECK(model(R"("model": "p")") ==
        "m.json: models[2].model: 'p' is models[1], expected an embed model");
  CHECK(model(R"("model": "walk", "clips": ["walk"])") ==
        "m.json: models[2].clips: give either model or character/clip_set and clips, not both");
  CHECK(model(R"("clips": ["walk"])") ==
        "m.json: models[2].character: missing (expected the name of a character or a clip set)");
  CHECK(model(R"("model": "walk", "options": {"speed": 1})")
            .rfind("m.json: models[2].options.speed: unknown matching option (expected rate, ", 0) == 0);
  CHECK(model(R"("model": "walk", "options": {"weights": [1, 2]})")
            .rfind("m.json: models[2].options.weights: expected an array of 5 numbers", 0) == 0);
  CHECK(model(R"("model": "walk", "options": {"weights": [1, 1, 1, 1, -1]})") ==
        "m.json: models[2].options.weights[4]: expected a number >= 0");
  CHECK(model(R"("model": "walk", "options": {"hip": 3})") ==
        "m.json: models[2].options.hip: expected a joint name, got number");
  CHECK(model(R"("model": "walk", "options": {"rate": "30"})") ==
        "m.json: models[2].options.rate: expected a finite number, got string");
}

TEST_CASE("manifest: every matching option is a flag of anima-bake match-db") {
  const auto dir = anima::test::scratch_dir("manifest_matching_flags");
  const auto r = anima::test::run_bake("match-db --help", dir);
  REQUIRE(r.status == 0);
  for (std::string_view key : anima::bake::kMatchingOptionKeys) {
    std::string flag = "--" + std::string(key);
    std::replace(flag.begin(), flag.end(), '_', '-');
    CHECK_MESSAGE(r.out.find(flag + " ") != std::string::npos, flag);
  }
}

TEST_CASE("manifest: characters expand to author and import steps") {
  Fixture f;
  auto plan = f.plan(R"({
    "anima_manifest": 1,
    "comment": "test",
    "characters": [
      {"name": "humanoid", "source": "author"},
      {"name": "hero", "source": "author", "program": "humanoid", "comment": "same program"},
      {"name": "walker", "source": "file", "file": "clips/../walk.bvh", "scale": 0.01, "rate": 60,
       "inputs": ["clips/run.bvh"]},
      {"name": "runner", "source": "file", "file": "clips/run.bvh"}
    ]})");
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  REQUIRE(plan->steps.size() == 4);
  CHECK(plan->skipped.empty());
  CHECK(plan->manifest == "m.json");

  const BakeStep& a = plan->steps[0];
  CHECK(a.id == "author humanoid");
  CHECK(a.entry == "characters[0]");
  CHECK(a.output == f.pack("humanoid"));
  CHECK(a.inputs.empty());
  CHECK(a.deps.empty());
  CHECK(a.args == std::vector<std::string>{"author", "humanoid", "-o", f.pack("humanoid")});

  CHECK(plan->steps[1].id == "author hero");
  CHECK(plan->steps[1].args ==
        std::vector<std::string>{"author", "humanoid", "-o", f.pack("hero")});

  const BakeStep& w = plan->steps[2];
  CHECK(w.id == "import walker");
  CHECK(w.inputs == std::vector<std::string>{f.abs("walk.bvh"), f.abs("clips/run.bvh")});
  CHECK(w.args == std::vector<std::string>{"import", f.abs("walk.bvh"), "-o", f.pack("walker"),
                                           "--scale", "0.01", "--rate", "60"});
  CHECK(plan->steps[3].args ==
        std::vector<std::string>{"import", f.abs("clips/run.bvh"), "-o", f.pack("runner")});
  for (const BakeStep& s : plan->steps) CHECK(fs::path(s.output).is_absolute());
}

TEST_CASE("manifest: an imported take's cuts and leading frames become import flags") {
  Fixture f;
  auto plan = f.plan(R"({
    "anima_manifest": 1,
    "characters": [
      {"name": "take", "source": "file", "file": "walk.bvh", "scale": 0.5,
       "cuts": [{"name": "walk", "start": 0, "end": 300}, {"name": "turn", "start": 300},
                {"name": "other", "clip": "Take 2", "start": 5, "end": 9}],
       "keep_leading_frames": true}
    ]})");
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  CHECK(plan->steps[0].args ==
        std::vector<std::string>{"import", f.abs("walk.bvh"), "-o", f.pack("take"), "--scale", "0.5",
                                 "--cut", "walk=0:300", "--cut", "turn=300:", "--cut",
                                 "other=Take 2@5:9", "--keep-leading-frames"});
  const std::string head = R"("name": "a", "source": "file", "file": "walk.bvh", )";
  CHECK(f.error_for_character(head + R"("cuts": [])") ==
        "m.json: characters[0].cuts: expected a non-empty array of {\"name\", \"start\", \"end\"} "
        "objects, got array");
  CHECK(f.error_for_character(head + R"("cuts": [{"start": 0}])") ==
        "m.json: characters[0].cuts[0].name: missing (expected a clip name)");
  CHECK(f.error_for_character(head + R"("cuts": [{"name": "w"}])") ==
        "m.json: characters[0].cuts[0].start: missing (expected a frame number)");
  CHECK(f.error_for_character(head + R"("cuts": [{"name": "w", "start": 1.5}])") ==
        "m.json: characters[0].cuts[0].start: expected a whole frame number from 0 to 1048576");
  CHECK(f.error_for_character(head + R"("cuts": [{"name": "w", "start": 5, "end": 5}])") ==
        "m.json: characters[0].cuts[0].end: must be after start");
  CHECK(f.error_for_character(head + R"("cuts": [{"name": "w=x", "start": 5}])") ==
        "m.json: characters[0].cuts[0].name: expected a clip name of 1-255 bytes without control "
        "characters, ';', '=' or '@'");
  CHECK(f.error_for_character(head + R"("cuts": [{"name": "w", "start": 0}, {"name": "w", "start": 9}])") ==
        "m.json: characters[0].cuts[1].name: 'w' is cut twice");
  CHECK(f.error_for_character(head + R"("cuts": [{"name": "w", "start": 0, "frames": 9}])") ==
        "m.json: characters[0].cuts[0].frames: unknown field (expected name, start, end, clip)");
  CHECK(f.error_for_character(head + R"("keep_leading_frames": 1)") ==
        "m.json: characters[0].keep_leading_frames: expected true or false, got number");
}

TEST_CASE("manifest: clip sets depend on their character's step") {
  Fixture f;
  auto plan = f.plan(R"({
    "anima_manifest": 1,
    "clip_sets": [
      {"name": "locomotion", "character": "walker", "clips": ["walk", "turn"], "rate": 30,
       "mirror": true},
      {"name": "all", "kind": "clips", "character": "walker"}
    ],
    "characters": [
      {"name": "humanoid", "source": "author"},
      {"name": "walker", "source": "file", "file": "walk.bvh"}
    ]})");
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  REQUIRE(plan->steps.size() == 4);
  CHECK(plan->steps[0].id == "author humanoid");
  CHECK(plan->steps[1].id == "import walker");
  const BakeStep& loco = plan->steps[2];
  CHECK(loco.id == "clips locomotion");
  CHECK(loco.entry == "clip_sets[0]");
  CHECK(loco.deps == std::vector<size_t>{1});
  CHECK(loco.inputs == std::vector<std::string>{f.pack("walker")});
  CHECK(loco.args == std::vector<std::string>{"clips", f.pack("walker"), "-o", f.pack("locomotion"),
                                              "--name", "locomotion", "--clip", "walk", "--clip",
                                              "turn", "--rate", "30", "--mirror"});
  CHECK(plan->steps[3].args ==
        std::vector<std::string>{"clips", f.pack("walker"), "-o", f.pack("all"), "--name", "all"});
  // Every dependency precedes its user.
  for (size_t i = 0; i < plan->steps.size(); ++i) {
    for (size_t d : plan->steps[i].deps) CHECK(d < i);
  }
}

TEST_CASE("manifest: $motiondata entries are skipped unless a folder is given") {
  Fixture f;
  const fs::path md = f.dir / "motiondata";
  write_text(md / "cmu" / "walk.bvh", "HIERARCHY\n");
  const std::string text = R"({
    "anima_manifest": 1,
    "characters": [
      {"name": "humanoid", "source": "author"},
      {"name": "cmu", "source": "file", "file": "$motiondata/cmu/walk.bvh", "scale": 0.056444}
    ],
    "clip_sets": [{"name": "cmu_set", "character": "cmu"}]})";
  auto hermetic = f.plan(text);
  REQUIRE_MESSAGE(hermetic.ok(), hermetic.error().message);
  REQUIRE(hermetic->steps.size() == 1);
  CHECK(hermetic->steps[0].id == "author humanoid");
  CHECK(hermetic->skipped ==
        std::vector<std::string>{"characters[1] 'cmu' (needs motion data)",
                                 "clip_sets[0] 'cmu_set' (needs motion data)"});

  PlanOptions o;
  o.motiondata_dir = md.string();
  auto real = f.plan(text, o);
  REQUIRE_MESSAGE(real.ok(), real.error().message);
  REQUIRE(real->steps.size() == 3);
  CHECK(real->skipped.empty());
  CHECK(real->steps[1].inputs == std::vector<std::string>{(md / "cmu" / "walk.bvh").string()});
  CHECK(real->steps[1].args[5] == "0.056444");
  CHECK(real->steps[2].deps == std::vector<size_t>{1});

  // With a folder, a missing file is an error again.
  o.motiondata_dir = (f.dir / "elsewhere").string();
  auto missing = f.plan(text, o);
  REQUIRE(!missing.ok());
  CHECK(missing.error().message.find("m.json: characters[1].file: '$motiondata/cmu/walk.bvh' is "
                                     "not a file") == 0);
}

TEST_CASE("manifest: step lists in text, json and cmake") {
  Fixture f;
  auto plan = f.plan(R"({"anima_manifest": 1,
    "characters": [{"name": "walker", "source": "file", "file": "walk.bvh", "scale": 0.5}],
    "clip_sets": [{"name": "set", "character": "walker", "mirror": true}]})");
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);

  auto text = anima::bake::format_steps(*plan, anima::bake::StepListFormat::kText);
  REQUIRE(text.ok());
  CHECK(text->find("clips set  (clip_sets[0])\n") != std::string::npos);
  CHECK(text->find("  after   import walker\n") != std::string::npos);
  CHECK(text->find("  command anima-bake import " + f.abs("walk.bvh") + " -o " + f.pack("walker") +
                   " --scale 0.5\n") != std::string::npos);

  auto json = anima::bake::format_steps(*plan, anima::bake::StepListFormat::kJson);
  REQUIRE(json.ok());
  const auto j = nlohmann::json::parse(*json);
  CHECK(j["anima_steps"] == 1);
  REQUIRE(j["steps"].size() == 2);
  CHECK(j["steps"][1]["id"] == "clips set");
  CHECK(j["steps"][1]["depends"] == nlohmann::json::array({"import walker"}));
  CHECK(j["steps"][1]["command"].get<std::vector<std::string>>() == plan->steps[1].args);
  CHECK(j["steps"][0]["inputs"].get<std::vector<std::string>>() == plan->steps[0].inputs);

  auto cmake = anima::bake::format_steps(*plan, anima::bake::StepListFormat::kCmake);
  REQUIRE(cmake.ok());
  CHECK(cmake->find("anima_add_bake_step(NAME [==[import walker]==]\n  OUTPUT [==[" +
                    f.pack("walker") + "]==]\n  INPUTS\n    [==[" + f.abs("walk.bvh") +
                    "]==]\n  COMMAND [==[import]==] [==[" + f.abs("walk.bvh") +
                    "]==] [==[-o]==] "
                    "[==[" +
                    f.pack("walker") + "]==] [==[--scale]==] [==[0.5]==])\n") != std::string::npos);
  CHECK(cmake->find("set(ANIMA_CONTENT_OUTPUTS\n  [==[" + f.pack("walker") + "]==]\n  [==[" +
                    f.pack("set") + "]==])\n") != std::string::npos);

  CHECK(anima::bake::parse_step_list_format("cmake").ok());
  auto bad = anima::bake::parse_step_list_format("xml");
  REQUIRE(!bad.ok());
  CHECK(bad.error().message == "--format: expected 'text', 'json' or 'cmake', got 'xml'");
}

TEST_CASE("manifest: cmake lists refuse what CMake cannot quote") {
  Fixture f;
  write_text(f.dir / "a;b.bvh", "HIERARCHY\n");
  auto plan = f.plan(R"({"anima_manifest": 1,
    "characters": [{"name": "walker", "source": "file", "file": "a;b.bvh"}]})");
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  auto cmake = anima::bake::format_steps(*plan, anima::bake::StepListFormat::kCmake);
  REQUIRE(!cmake.ok());
  CHECK(cmake.error().message.find("step 'import walker': argument") == 0);
}

TEST_CASE("manifest: plan_content reads a folder's anima.json") {
  Fixture f;
  write_text(f.dir / "content" / "anima.json",
             R"({"anima_manifest": 1, "characters": [{"name": "w", "source": "file",
                 "file": "../walk.bvh"}]})");
  auto plan = anima::bake::plan_content((f.dir / "content").string(), f.out.string());
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  CHECK(plan->manifest == (f.dir / "content" / "anima.json").string());
  REQUIRE(plan->steps.size() == 1);
  CHECK(plan->steps[0].inputs == std::vector<std::string>{f.abs("walk.bvh")});

  auto missing = anima::bake::plan_content((f.dir / "nothing").string(), f.out.string());
  REQUIRE(!missing.ok());
  CHECK(missing.error().message == (f.dir / "nothing").string() +
                                       ": no such file or folder (expected a manifest, or a "
                                       "folder holding anima.json)");
  auto empty = anima::bake::plan_content((f.dir / "clips").string(), f.out.string());
  REQUIRE(!empty.ok());
  CHECK(empty.error().message ==
        (f.dir / "clips" / "anima.json").string() + ": no such manifest file");
}

TEST_CASE("manifest: the default content trains the walk and strikes models from the humanoid") {
  const fs::path out = anima::test::scratch_dir("manifest_default_models");
  auto plan = anima::bake::plan_content(anima::test::source_dir() + "/content", out.string());
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  for (const char* name : {"walk", "strikes"}) {
    const BakeStep* step = nullptr;
    for (const BakeStep& s : plan->steps) {
      if (s.id == std::string("embed ") + name) step = &s;
    }
    REQUIRE_MESSAGE(step != nullptr, name);
    CHECK(step->output == (out / (std::string(name) + ".anpk")).string());
    CHECK(step->inputs == std::vector<std::string>{(out / "humanoid.anpk").string()});
    REQUIRE(step->deps.size() == 1);
    CHECK(plan->steps[step->deps[0]].id == "author humanoid");
  }
}

TEST_CASE("manifest: the default content bakes motion matching from the walk model's clips") {
  const fs::path out = anima::test::scratch_dir("manifest_default_matching");
  auto plan = anima::bake::plan_content(anima::test::source_dir() + "/content", out.string());
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  const BakeStep* walk = nullptr;
  const BakeStep* mm = nullptr;
  for (const BakeStep& s : plan->steps) {
    if (s.id == "embed walk") walk = &s;
    if (s.id == "matching walk_matching") mm = &s;
  }
  REQUIRE(walk != nullptr);
  REQUIRE(mm != nullptr);
  CHECK(mm->inputs == walk->inputs);
  auto clips_of = [](const BakeStep& s) {
    auto it = std::find(s.args.begin(), s.args.end(), "--clips");
    return it == s.args.end() || it + 1 == s.args.end() ? std::string() : *(it + 1);
  };
  CHECK(!clips_of(*walk).empty());
  CHECK(clips_of(*mm) == clips_of(*walk));
}

TEST_CASE("manifest: the default content is hermetic and bakes the humanoid") {
  const fs::path out = anima::test::scratch_dir("manifest_default");
  auto plan = anima::bake::plan_content(anima::test::source_dir() + "/content", out.string());
  REQUIRE_MESSAGE(plan.ok(), plan.error().message);
  REQUIRE(plan->steps.size() >= 1);
  CHECK(plan->steps[0].id == "author humanoid");
  CHECK(plan->steps[0].output == (out / "humanoid.anpk").string());
  for (const BakeStep& s : plan->steps) {
    for (const std::string& in : s.inputs) {
      bool from_step = false;
      for (size_t d : s.deps) from_step = from_step || plan->steps[d].output == in;
      CHECK_MESSAGE((from_step || in.rfind(anima::test::source_dir(), 0) == 0),
                    "input outside the repo: ", in);
    }
  }
}
