// The real `anima-bake build` on the real content: packs that open with the expected sections,
// up-to-date reruns, failing steps, broken manifests and bad flags, and agreement with the steps
// CMake baked for the anima_content target.
#include <doctest/doctest.h>

#include <cstring>
#include <tuple>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../test_util.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"

namespace fs = std::filesystem;
using anima::test::read_text;
using anima::test::write_text;

namespace {

struct Run {
  int rc = -1;
  std::string out;
  std::string err;
  std::vector<std::string> err_lines() const {
    std::vector<std::string> lines;
    std::istringstream in(err);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs anima-bake with `args` (already shell-quoted), capturing its output in `dir`.
Run anima_bake(const fs::path& dir, const std::string& args) {
  const fs::path out = dir / "stdout.txt";
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = quote(anima::test::bin_dir() + "/anima-bake") + " " + args + " >" +
                          quote(out.string()) + " 2>" + quote(err.string());
  const int status = std::system(cmd.c_str());
  Run r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

std::string content_dir() { return anima::test::source_dir() + "/content"; }

// Opens a pack and checks the humanoid's three sections decode.
void check_humanoid_pack(const fs::path& path) {
  auto bytes = anima::read_file_bytes(path.string());
  REQUIRE_MESSAGE(bytes.ok(), bytes.error().message);
  auto pack = anima::Pack::open(*bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  CHECK(pack->find(anima::kSectionSkeleton) != nullptr);
  CHECK(pack->find(anima::kSectionClipSet) != nullptr);
  CHECK(pack->find(anima::kSectionMesh) != nullptr);
  auto skel = anima::read_skeleton(*pack);
  REQUIRE_MESSAGE(skel.ok(), skel.error().message);
  CHECK(skel->joint_count() >= 20);
  CHECK(skel->joint_count() <= 25);
  auto clips = anima::read_clip_set(*pack);
  REQUIRE_MESSAGE(clips.ok(), clips.error().message);
  CHECK(clips->clips.size() >= 10);
  auto mesh = anima::read_mesh(*pack);
  REQUIRE_MESSAGE(mesh.ok(), mesh.error().message);
  CHECK(mesh->mesh.vertex_count() > 0);
}

}  // namespace

TEST_CASE("integration: anima-bake build bakes the default content, then finds it up to date") {
  const fs::path dir = anima::test::scratch_dir("content_build_default");
  const fs::path packs = dir / "packs";
  const std::string args = quote(content_dir()) + " -o " + quote(packs.string());

  Run first = anima_bake(dir, "build " + args);
  INFO("stderr: ", first.err);
  REQUIRE(first.rc == 0);
  CHECK(first.err.empty());
  CHECK(first.out.find("author humanoid -> ") != std::string::npos);
  CHECK(first.out.find("embed walk -> ") != std::string::npos);
  CHECK(first.out.find("embed strikes -> ") != std::string::npos);
  CHECK(first.out.find("embed run -> ") != std::string::npos);
  for (const char* policy : {"walk_policy", "run_policy", "punch_policy", "kick_policy"}) {
    CHECK(first.out.find(std::string("policy ") + policy + " -> ") != std::string::npos);
  }
  CHECK(first.out.find("anima-bake build: 0 up to date, 9 baked") != std::string::npos);
  CHECK(first.out.find("matching walk_matching -> ") != std::string::npos);
  check_humanoid_pack(packs / "humanoid.anpk");
  CHECK(fs::is_regular_file(packs / "humanoid.anpk.stamp"));
  // The latent models (docs/latent-model.md) trained from the humanoid's clips.
  for (const char* model : {"walk", "run", "strikes"}) {
    auto bytes = anima::read_file_bytes((packs / (std::string(model) + ".anpk")).string());
    REQUIRE_MESSAGE(bytes.ok(), bytes.error().message);
    auto pack = anima::Pack::open(*bytes);
    REQUIRE_MESSAGE(pack.ok(), pack.error().message);
    CHECK(pack->find(anima::kSectionSkeleton) != nullptr);
    CHECK(pack->find(anima::fourcc("LATM")) != nullptr);
  }
  // The walk, run, punch and kick controllers (docs/controllers.md), each bound to the model it
  // carries; the punch and kick controllers are strike policies.
  for (const auto& [policy, model, task] :
       {std::tuple{"walk_policy", "walk", 0u}, std::tuple{"run_policy", "run", 0u},
        std::tuple{"punch_policy", "strikes", 1u}, std::tuple{"kick_policy", "strikes", 1u}}) {
    auto bytes = anima::read_file_bytes((packs / (std::string(policy) + ".anpk")).string());
    REQUIRE_MESSAGE(bytes.ok(), bytes.error().message);
    auto pack = anima::Pack::open(*bytes);
    REQUIRE_MESSAGE(pack.ok(), pack.error().message);
    const anima::PackSection* s = pack->find(anima::fourcc("PLCY"), policy);
    REQUIRE(s != nullptr);
    CHECK(pack->find(anima::fourcc("LATM"), model) != nullptr);
    // The payload starts with the task kind (PLCY v2: 0 heading, 1 strike).
    uint32_t kind = 99;
    REQUIRE(s->data.size() >= 4);
    std::memcpy(&kind, s->data.data(), 4);
    CHECK(kind == task);
  }
  // Motion matching (docs/matching.md) on the walk model's clips: the pack carries its MTCH
  // section, the database indexes exactly those clips, and the runtime method runs on it.
  {
    auto bytes = anima::read_file_bytes((packs / "walk_matching.anpk").string());
    REQUIRE_MESSAGE(bytes.ok(), bytes.error().message);
    auto pack = anima::Pack::open(*bytes);
    REQUIRE_MESSAGE(pack.ok(), pack.error().message);
    CHECK(pack->find(anima::fourcc("MTCH"), "walk_matching") != nullptr);
    CHECK(pack->find(anima::kSectionClipSet) != nullptr);
    const std::string mm = quote((packs / "walk_matching.anpk").string());
    Run dump = anima_bake(dir, "dump " + mm);
    REQUIRE(dump.rc == 0);
    CHECK(dump.out.find("5 ranges") != std::string::npos);
    for (const char* clip : {"walk ", "walk_turn_left_gentle ", "walk_turn_right_gentle ",
                             "walk_turn_left_sharp ", "walk_turn_right_sharp "}) {
      CHECK_MESSAGE(dump.out.find(std::string("  range ") + clip) != std::string::npos, clip);
    }
    Run roll = anima_bake(dir, "match-rollout " + mm + " --steps 90");
    INFO("stderr: ", roll.err);
    CHECK(roll.rc == 0);
    CHECK(roll.out.find("90 frames") != std::string::npos);
  }
  // Hermetic default: the motion-data entry is skipped, so nothing else was written.
  CHECK_FALSE(fs::exists(packs / "cmu_walk.anpk"));

  Run second = anima_bake(dir, "build " + args);
  REQUIRE(second.rc == 0);
  CHECK(second.out.find("[1/9] author humanoid: up to date") != std::string::npos);
  CHECK(second.out.find("9 up to date, 0 baked") != std::string::npos);

  Run quiet = anima_bake(dir, "build " + args + " --quiet");
  CHECK(quiet.rc == 0);
  CHECK(quiet.out.empty());
  CHECK(quiet.err.empty());

  Run dry = anima_bake(dir, "build " + args + " --dry-run --force");
  CHECK(dry.rc == 0);
  CHECK(dry.out.find("would bake") != std::string::npos);
}

TEST_CASE("integration: the anima_content target baked the same pack as anima-bake build") {
  // ninja builds anima_content (ALL) before this suite: <build>/packs/humanoid.anpk.
  const fs::path built = fs::path(anima::test::bin_dir()).parent_path() / "packs" / "humanoid.anpk";
  REQUIRE_MESSAGE(fs::is_regular_file(built), built.string(), " was not baked by CMake");
  check_humanoid_pack(built);
  const fs::path dir = anima::test::scratch_dir("content_build_same");
  Run r =
      anima_bake(dir, "build " + quote(content_dir()) + " -o " + quote((dir / "packs").string()));
  REQUIRE(r.rc == 0);
  // Bakes are deterministic and do not depend on where they write (training included).
  for (const char* pack : {"humanoid.anpk", "walk.anpk", "run.anpk", "strikes.anpk", "walk_policy.anpk",
                           "run_policy.anpk", "punch_policy.anpk", "kick_policy.anpk", "walk_matching.anpk"}) {
    CHECK_MESSAGE(read_text(built.parent_path() / pack) == read_text(dir / "packs" / pack), pack);
  }
}

TEST_CASE("integration: the CMake steps file is what anima-bake build --list prints") {
  const fs::path build_dir = fs::path(anima::test::bin_dir()).parent_path();
  const fs::path steps = build_dir / "content" / "anima_content.steps.cmake";
  REQUIRE_MESSAGE(fs::is_regular_file(steps), steps.string());
  const std::string expected = read_text(steps);
  // A build tree configured with -DANIMA_BAKE_MOTIONDATA=ON lists the motion-data import with its
  // source path; the same list comes from --motiondata with the folder that path is in.
  std::string motiondata;
  if (expected.find("# skipped characters[1]") == std::string::npos) {
    const std::string tail = "/cmu/cmu_02_01_walk.bvh]==]";
    const size_t end = expected.find(tail);
    REQUIRE_MESSAGE(end != std::string::npos, "neither skipped nor imported: " << expected);
    const size_t begin = expected.rfind("[==[", end);
    REQUIRE(begin != std::string::npos);
    motiondata = " --motiondata " + quote(expected.substr(begin + 4, end - begin - 4));
  }
  const fs::path dir = anima::test::scratch_dir("content_build_list");
  Run r = anima_bake(dir, "build " + quote(content_dir() + "/anima.json") + " -o " +
                              quote((build_dir / "packs").string()) + " --list --format cmake" +
                              motiondata);
  REQUIRE(r.rc == 0);
  CHECK(r.out == expected);
}

TEST_CASE(
    "integration: clip sets bake from the character; a failing step exits 1 and writes nothing") {
  const fs::path dir = anima::test::scratch_dir("content_build_clips");
  write_text(dir / "content" / "anima.json", R"({"anima_manifest": 1,
    "characters": [{"name": "humanoid", "source": "author"}],
    "clip_sets": [{"name": "loco", "character": "humanoid", "clips": ["idle", "walk"],
                   "rate": 60, "mirror": true},
                  {"name": "broken", "character": "humanoid", "clips": ["no_such_clip"]}]})");
  const fs::path packs = dir / "packs";
  Run r = anima_bake(dir, "build " + quote((dir / "content").string()) + " -o " +
                              quote(packs.string()) + " --jobs 1");
  CHECK(r.rc == 1);
  CHECK(r.err.find("FAILED clips broken") != std::string::npos);
  CHECK(r.err.find("no clip 'no_such_clip'") != std::string::npos);
  CHECK(r.err.find("anima-bake build: 0 up to date, 2 baked, 1 failed") != std::string::npos);
  CHECK_FALSE(fs::exists(packs / "broken.anpk"));
  CHECK_FALSE(fs::exists(packs / "broken.anpk.stamp"));
  for (const auto& e : fs::directory_iterator(packs)) {
    CHECK_MESSAGE(e.path().string().find(".tmp") == std::string::npos, e.path().string());
  }

  auto bytes = anima::read_file_bytes((packs / "loco.anpk").string());
  REQUIRE(bytes.ok());
  auto pack = anima::Pack::open(*bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto set = anima::read_clip_set(*pack, "loco");
  REQUIRE_MESSAGE(set.ok(), set.error().message);
  REQUIRE(set->clips.size() == 4);
  CHECK(set->clips[0].name() == "idle");
  CHECK(set->clips[1].name() == "walk");
  CHECK(set->clips[2].name() == "idle_mirror");
  CHECK(set->clips[3].name() == "walk_mirror");
  CHECK(set->clips[1].sample_rate() == doctest::Approx(60.0f).epsilon(0.02));
  CHECK(anima::read_skeleton(*pack).ok());

  // The failure is not remembered as success: the next run tries the failed step again only.
  Run again = anima_bake(
      dir, "build " + quote((dir / "content").string()) + " -o " + quote(packs.string()));
  CHECK(again.rc == 1);
  CHECK(again.err.find("2 up to date, 0 baked, 1 failed") != std::string::npos);
}

TEST_CASE("integration: a broken manifest is one line, exit 1, nothing written") {
  const fs::path dir = anima::test::scratch_dir("content_build_broken");
  const fs::path manifest = dir / "content" / "anima.json";
  write_text(manifest,
             R"({"anima_manifest": 1, "characters": [{"name": "x", "source": "authr"}]})");
  const fs::path packs = dir / "packs";
  Run r = anima_bake(dir,
                     "build " + quote((dir / "content").string()) + " -o " + quote(packs.string()));
  CHECK(r.rc == 1);
  CHECK(r.out.empty());
  REQUIRE(r.err_lines().size() == 1);
  CHECK(r.err_lines()[0] == "anima-bake build: " + manifest.string() +
                                ": characters[0].source: expected 'author' or 'file', got 'authr'");
  CHECK_FALSE(fs::exists(packs));

  write_text(manifest, "{\"anima_manifest\": 1, \"characters\": [\n");
  r = anima_bake(dir, "build " + quote(manifest.string()) + " -o " + quote(packs.string()));
  CHECK(r.rc == 1);
  REQUIRE(r.err_lines().size() == 1);
  CHECK(r.err_lines()[0].find("anima-bake build: " + manifest.string() + ": invalid JSON: ") == 0);
  CHECK_FALSE(fs::exists(packs));

  r = anima_bake(dir,
                 "build " + quote((dir / "nowhere").string()) + " -o " + quote(packs.string()));
  CHECK(r.rc == 1);
  REQUIRE(r.err_lines().size() == 1);
  CHECK(r.err_lines()[0] == "anima-bake build: " + (dir / "nowhere").string() +
                                ": no such file or folder (expected a manifest, or a folder "
                                "holding anima.json)");

  fs::create_directories(dir / "empty");
  r = anima_bake(dir, "build " + quote((dir / "empty").string()) + " -o " + quote(packs.string()));
  CHECK(r.rc == 1);
  REQUIRE(r.err_lines().size() == 1);
  CHECK(r.err_lines()[0] ==
        "anima-bake build: " + (dir / "empty" / "anima.json").string() + ": no such manifest file");
  CHECK_FALSE(fs::exists(packs));
}

TEST_CASE("integration: bad flags exit non-zero with one line") {
  const fs::path dir = anima::test::scratch_dir("content_build_flags");
  const std::string content = quote(content_dir());
  const std::string out = " -o " + quote((dir / "packs").string());
  for (const std::string& args :
       {"build " + content + out + " --jobs 0", "build " + content + out + " --jobs lots",
        "build " + content + out + " --frobnicate", "build " + content,
        "build " + content + out + " --list --format xml",
        "build " + content + out + " --format json",
        "build " + content + out + " --motiondata " + quote((dir / "absent").string())}) {
    Run r = anima_bake(dir, args);
    INFO("args: ", args, "\nstderr: ", r.err);
    CHECK(r.rc != 0);
    CHECK(r.err_lines().size() == 1);
    CHECK(r.out.empty());
  }
  CHECK_FALSE(fs::exists(dir / "packs"));
}
