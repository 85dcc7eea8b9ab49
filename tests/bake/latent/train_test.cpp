// Training: monotone accepted iterations, determinism for a seed, improvement over the start.
#include <doctest/doctest.h>

#include <cmath>

#include "anima/bake/latent/embed.h"
#include "latent_fixtures.h"

using namespace anima;
using namespace anima::bake::latent;

namespace {

EmbedOptions small_options(int iterations) {
  EmbedOptions o;
  o.objective.latent_dim = 3;
  o.train.max_iterations = iterations;
  o.sparse_points = 16;
  return o;
}

std::vector<Clip> two_gaits(const Skeleton& s) {
  return {test::latent_test_clip(s, "walk", 40, 0.0f), test::latent_test_clip(s, "turn", 30, 2.0f, 1.0f, 0.7f)};
}

}  // namespace

TEST_CASE("training never lowers the log posterior between accepted iterations") {
  const Skeleton s = test::latent_test_skeleton();
  int calls = 0;
  EmbedOptions o = small_options(40);
  o.train.progress = [&](const TrainProgress& p) {
    ++calls;
    CHECK(p.iteration == calls);
    CHECK(p.max_iterations == 40);
    CHECK(std::isfinite(p.objective));
    CHECK(p.gradient_norm >= 0.0);
  };
  auto e = embed(s, "test", two_gaits(s), o);
  REQUIRE(e.ok());
  const auto& h = e->train.history;
  REQUIRE(h.size() >= 10);
  CHECK(calls == e->train.iterations);
  CHECK(h.size() == size_t(e->train.iterations) + 1);
  for (size_t i = 1; i < h.size(); ++i) {
    CAPTURE(i);
    CHECK(h[i] >= h[i - 1]);
  }
  CHECK(e->train.final_terms.total() > e->train.initial_terms.total() + 1.0);
  CHECK(e->train.final_terms.total() == doctest::Approx(h.back()).epsilon(1e-9));
  CHECK(e->train.evaluations >= e->train.iterations);
}

TEST_CASE("training is deterministic for a seed") {
  const Skeleton s = test::latent_test_skeleton();
  const auto clips = two_gaits(s);
  auto a = embed(s, "test", clips, small_options(15));
  auto b = embed(s, "test", clips, small_options(15));
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a->train.params == b->train.params);
  CHECK(a->model.pose_weights == b->model.pose_weights);
  EmbedOptions other = small_options(15);
  other.init.seed = 99;
  auto c = embed(s, "test", clips, other);
  REQUIRE(c.ok());
  CHECK(c->train.params != a->train.params);
}

TEST_CASE("embed report names every term and the connectivity statistics") {
  const Skeleton s = test::latent_test_skeleton();
  auto e = embed(s, "test", two_gaits(s), small_options(5));
  REQUIRE(e.ok());
  const std::string r = embedding_report_json(*e);
  for (const char* key : {"\"objective_final\"", "\"pose\"", "\"velocity\"", "\"dynamics\"",
                          "\"connectivity\"", "\"hyper_prior\"", "\"kd_min\"", "\"kd_softmin\"",
                          "\"kd_mean\"", "\"kd_mean_temporal_neighbors\"",
                          "\"kd_mean_between_clips\"", "\"train_seconds\"", "\"iterations\""}) {
    CAPTURE(key);
    CHECK(r.find(key) != std::string::npos);
  }
  CHECK(e->connectivity.mean_temporal_neighbors > 0.0);
  CHECK(e->connectivity.min <= e->connectivity.mean);
}

TEST_CASE("clip-centred initialisation starts clips that differ by a constant offset together") {
  // Two clips on the same circle in channels 0-1, the second shifted by 5 in channels 2-3 (as a
  // mirrored copy's asymmetric joints are): plain PCA gives the shift the first dimension.
  ObjectiveData d;
  d.pose_dim = 4;
  d.segments = {{0, 24}, {24, 24}};
  d.frame_count = 48;
  for (int t = 0; t < 48; ++t) {
    const double a = 6.283185307179586 * (t % 24) / 24.0;
    const double shift = t < 24 ? -2.5 : 2.5;
    d.pose.insert(d.pose.end(), {std::cos(a), std::sin(a), shift, shift});
  }
  ObjectiveOptions oo;
  oo.latent_dim = 2;
  oo.velocity_term = false;
  auto f = Objective::create(d, oo);
  REQUIRE(f.ok());
  auto mean_gap = [&](bool centred) {
    InitOptions io;
    io.clip_centred = centred;
    const std::vector<double> p = initial_parameters(*f, io);
    double gap2 = 0.0;
    for (int k = 0; k < 2; ++k) {
      double a = 0.0, b = 0.0;
      for (int t = 0; t < 24; ++t) a += p[static_cast<size_t>(2 * t + k)] / 24.0;
      for (int t = 24; t < 48; ++t) b += p[static_cast<size_t>(2 * t + k)] / 24.0;
      gap2 += (a - b) * (a - b);
    }
    return std::sqrt(gap2);
  };
  CHECK(mean_gap(false) > 1.0);   // the clips start on opposite sides
  CHECK(mean_gap(true) < 0.01);   // the same circle, up to the jitter
  EmbedOptions o;
  REQUIRE(set_embed_option(o, "init_clip_centred", "true").ok());
  CHECK(o.init.clip_centred);
  CHECK_FALSE(set_embed_option(o, "init_clip_centred", "maybe").ok());
}

TEST_CASE("embed options by key, presets and rejection of bad values") {
  EmbedOptions o;
  CHECK(set_embed_option(o, "latent_dim", "5").ok());
  CHECK(o.objective.latent_dim == 5);
  CHECK(set_embed_option(o, "connectivity_weight", "0").ok());
  CHECK(o.objective.connectivity_weight == 0.0);
  CHECK(set_embed_option(o, "dynamics_gamma", "0.01,0.4,0.001").ok());
  CHECK(o.objective.dynamics_gamma[1] == 0.4);
  CHECK(set_embed_option(o, "mirror", "on").ok());
  CHECK(o.dataset.mirror);
  CHECK_FALSE(set_embed_option(o, "latent_dim", "0").ok());
  CHECK_FALSE(set_embed_option(o, "latent_dim", "4x").ok());
  CHECK_FALSE(set_embed_option(o, "diffusion_rate", "-3").ok());
  CHECK_FALSE(set_embed_option(o, "dynamics_gamma", "1,2").ok());
  auto bad = set_embed_option(o, "no_such_key", "1");
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message.find("no_such_key") != std::string::npos);
  CHECK(o.objective.latent_dim == 5);  // failed sets leave the options alone
  CHECK(apply_embed_preset(o, "strikes").ok());
  CHECK(o.objective.latent_dim == 5);
  CHECK_FALSE(o.dataset.mirror);
  CHECK_FALSE(o.init.clip_centred);
  CHECK(apply_embed_preset(o, "locomotion").ok());
  CHECK(o.objective.latent_dim == 4);
  CHECK(o.dataset.mirror);
  CHECK(o.init.clip_centred);
  CHECK_FALSE(apply_embed_preset(o, "dance").ok());
  CHECK(embed_option_help().find("connectivity_weight (0.1)") != std::string::npos);
}
