// The manifest's "embed" model kind end to end: a manifest with a model step expands, the real
// anima-bake bakes it (a few iterations, so it takes about a second), the output holds a model
// the runtime decodes, up-to-date checks hold, and a bad option fails the step with one line.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "../../test_util.h"
#include "../pipeline/build_test_util.h"
#include "anima/bake/content_build.h"
#include "anima/bake/latent/embed.h"
#include "anima/bake/manifest.h"
#include "anima/core/pack.h"
#include "anima/latent/model.h"

namespace fs = std::filesystem;
using anima::bake::BuildOptions;
using anima::bake::BuildReport;
using anima::bake::ContentPlan;
using anima::bake::StepState;
using anima::test::step_states;

namespace {

std::string manifest(const std::string& options) {
  return R"({"anima_manifest": 1,
    "characters": [{"name": "humanoid", "source": "author"}],
    "models": [{"name": "tiny", "kind": "embed", "character": "humanoid",
                "clips": ["punch_forward", "kick"], "preset": "strikes",
                "options": {)" +
         options + "}}]}";
}

}  // namespace

TEST_CASE("latent embed step: the manifest accepts exactly the keys of anima-bake embed --set") {
  const std::set<std::string> manifest_keys(std::begin(anima::bake::kEmbedOptionKeys),
                                            std::end(anima::bake::kEmbedOptionKeys));
  const std::vector<std::string> keys = anima::bake::latent::embed_option_keys();
  const std::set<std::string> embed_keys(keys.begin(), keys.end());
  CHECK(embed_keys.size() == keys.size());
  CHECK(manifest_keys == embed_keys);
  // Every key really is settable with a value of the type the manifest passes.
  anima::bake::latent::EmbedOptions o;
  CHECK(anima::bake::latent::set_embed_option(o, "threads", "1").ok());
  CHECK(o.objective.threads == 1);
  CHECK(anima::bake::latent::set_embed_option(o, "init_jitter", "0.002").ok());
  CHECK(o.init.jitter == 0.002);
  CHECK(anima::bake::latent::set_embed_option(o, "distance_epsilon", "0.0000001").ok());
  CHECK(o.objective.distance_epsilon == 1e-7);
  CHECK(anima::bake::latent::set_embed_option(o, "channel_epsilon", "0.0001").ok());
  CHECK(o.channel_epsilon == 1e-4);
  CHECK_FALSE(anima::bake::latent::set_embed_option(o, "threads", "3").ok());
}

TEST_CASE("latent embed step: a manifest with a model bakes it, then finds it up to date") {
  const fs::path dir = anima::test::scratch_dir("latent_embed_build");
  const fs::path out = dir / "packs";
  auto plan_for = [&](const std::string& text) {
    auto p = anima::bake::plan_manifest(text, "m.json", dir.string(), out.string());
    REQUIRE_MESSAGE(p.ok(), p.error().message);
    return *p;
  };
  std::vector<std::string> errors;
  auto build = [&](const ContentPlan& p) {
    BuildOptions o;
    o.executable = anima::test::bin_dir() + "/anima-bake";
    o.jobs = 2;
    errors.clear();
    o.print_error = [&](std::string_view l) { errors.emplace_back(l); };
    auto r = anima::bake::build_content(p, o);
    REQUIRE_MESSAGE(r.ok(), r.error().message);
    return *r;
  };

  const ContentPlan plan = plan_for(manifest(R"("iterations": 6, "sparse_points": 16)"));
  REQUIRE(plan.steps.size() == 2);
  CHECK(plan.steps[1].id == "embed tiny");
  CHECK(plan.steps[1].deps == std::vector<size_t>{0});

  const BuildReport first = build(plan);
  INFO("errors: ", errors.empty() ? std::string() : errors[0]);
  REQUIRE(first.ok());
  CHECK(step_states(first) == std::vector<StepState>{StepState::kBaked, StepState::kBaked});

  auto bytes = anima::read_file_bytes((out / "tiny.anpk").string());
  REQUIRE_MESSAGE(bytes.ok(), bytes.error().message);
  auto pack = anima::Pack::open(*bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto model = anima::latent::read_latent_model(*pack, "tiny");
  REQUIRE_MESSAGE(model.ok(), model.error().message);
  CHECK(model->latent_dim() == 5);  // the strikes preset
  CHECK(model->frame_count() == 31 + 40);
  const auto& clips = model->desc().clips;
  REQUIRE(clips.size() == 2);
  CHECK(clips[0].name == "punch_forward");
  CHECK(clips[1].name == "kick");
  CHECK(model->desc().sparse_points.size() == size_t(16 * 5));

  CHECK(step_states(build(plan)) == std::vector<StepState>{StepState::kUpToDate, StepState::kUpToDate});

  // A changed option retrains the model only.
  const ContentPlan more = plan_for(manifest(R"("iterations": 7, "sparse_points": 16)"));
  CHECK(step_states(build(more)) == std::vector<StepState>{StepState::kUpToDate, StepState::kBaked});

  // A value out of range fails the step with anima-bake embed's one line and writes nothing.
  fs::remove(out / "tiny.anpk");
  const BuildReport bad = build(plan_for(manifest(R"("latent_dim": 17)")));
  CHECK(step_states(bad) == std::vector<StepState>{StepState::kUpToDate, StepState::kFailed});
  CHECK(bad.steps[1].log.rfind("anima-bake embed: latent options: bad value '17' for latent_dim",
                               0) == 0);
  CHECK_FALSE(fs::exists(out / "tiny.anpk"));
  CHECK_FALSE(fs::exists(out / "tiny.anpk.stamp"));
}
