// The latent model on real capture: a CMU walk (subject 02) and a punch clip, trained briefly.
#include <doctest/doctest.h>

#include <cmath>

#include "anima/bake/import.h"
#include "anima/bake/latent/embed.h"
#include "anima/latent/model.h"
#include "anima/latent/pose_vector.h"
#include "anima/latent/predict.h"
#include "../test_util.h"

using namespace anima;
using namespace anima::bake::latent;
namespace al = anima::latent;

namespace {

// The clip without the converter's T-pose frame 0, cut to `frames` source frames (0: all).
Clip cmu_clip(const bake::ImportedAsset& a, int frames) {
  const Clip& c = a.clips.at(0);
  const int j = c.joint_count();
  const int last = frames > 0 ? std::min(c.frame_count() - 1, frames) : c.frame_count() - 1;
  std::vector<Transform> f(c.frames().begin() + j, c.frames().begin() + (last + 1) * j);
  return std::move(Clip::create(c.name(), c.sample_rate(), j, std::move(f)).value());
}

}  // namespace

TEST_CASE("latent model trained on a CMU walk reproduces its poses and root speed") {
  ANIMA_REQUIRE_MOTIONDATA(dir);
  bake::ImportOptions io;
  io.unit_scale = 0.056444f;
  auto asset = bake::import_file(dir + "/cmu/cmu_02_01_walk.bvh", io);
  REQUIRE(asset.ok());
  EmbedOptions o;
  o.objective.latent_dim = 4;
  o.train.max_iterations = 60;
  o.sparse_points = 32;
  auto e = embed(asset->skeleton, "cmu", std::vector<Clip>{cmu_clip(*asset, 0)}, o);
  REQUIRE(e.ok());
  CHECK(e->dataset.frame_count == doctest::Approx(86).epsilon(0.03));  // 2.86 s at 30 Hz
  CHECK(e->train.final_terms.total() > e->train.initial_terms.total());
  for (size_t i = 1; i < e->train.history.size(); ++i) CHECK(e->train.history[i] >= e->train.history[i - 1]);

  auto m = al::LatentModel::create(e->model);
  REQUIRE(m.ok());
  al::LatentWorkspace ws(*m);
  const Dataset& d = e->dataset;
  const int q = m->latent_dim();
  std::vector<float> x(q), xd(q), y(m->pose_dim()), v(m->velocity_dim());
  double err = 0.0, speed_err = 0.0, speed = 0.0;
  int count = 0;
  for (int t = 2; t < d.frame_count; t += 4) {
    const auto p = m->latent_point(t), pp = m->latent_point(t - 1);
    for (int k = 0; k < q; ++k) {
      x[size_t(k)] = float(p[size_t(k)]);
      xd[size_t(k)] = float(p[size_t(k)] - pp[size_t(k)]);
    }
    REQUIRE(al::latent_pose_mean(*m, x, ws, y));
    // Joint rotations: mean absolute quaternion component error.
    for (int c = 1; c < 1 + 4 * d.joint_count; ++c) {
      err += std::abs(y[size_t(c)] - d.pose[size_t(t * d.pose_dim + c)]);
    }
    REQUIRE(al::latent_velocity(*m, x, xd, ws, v, al::kRootVelocityChannels) >= 0.0);
    const double* row = &d.velocity[size_t((t - 1) * d.velocity_dim)];
    const double s_data = std::hypot(row[al::kVelocityLocalX], row[al::kVelocityLocalZ]);
    const double s_model = std::hypot(v[al::kVelocityLocalX], v[al::kVelocityLocalZ]);
    speed_err += std::abs(s_model - s_data);
    speed += s_data;
    ++count;
  }
  CHECK(err / (count * 4.0 * d.joint_count) < 0.02);
  CHECK(speed / count > 0.5);            // a walk: around 1 m/s
  CHECK(speed_err < 0.15 * speed);       // root speed within 15% at the training pairs
}

TEST_CASE("latent model keeps two CMU punch pieces connected and encodes them") {
  ANIMA_REQUIRE_MOTIONDATA(dir);
  bake::ImportOptions io;
  io.unit_scale = 0.056444f;
  auto asset = bake::import_file(dir + "/cmu/cmu_02_05_punch_strike.bvh", io);
  REQUIRE(asset.ok());
  // Two 2.5 s pieces of the same punching session as two clips.
  const Clip whole = cmu_clip(*asset, 0);
  const int j = whole.joint_count();
  auto piece = [&](int from, int count, const char* name) {
    std::vector<Transform> f(whole.frames().begin() + from * j,
                             whole.frames().begin() + (from + count) * j);
    return std::move(Clip::create(name, whole.sample_rate(), j, std::move(f)).value());
  };
  const std::vector<Clip> clips = {piece(0, 300, "a"), piece(600, 300, "b")};
  EmbedOptions o;
  o.objective.latent_dim = 5;
  o.train.max_iterations = 40;
  auto with = embed(asset->skeleton, "cmu", clips, o);
  REQUIRE(with.ok());
  CHECK(with->dataset.frame_count == doctest::Approx(150).epsilon(0.03));
  // The connectivity prior keeps the two clips reachable from each other: between-clip K_d
  // within a factor of 20 of the overall mean.
  CHECK(with->connectivity.mean_between_segments > 0.05 * with->connectivity.mean);
  const auto bytes = encode_latent_model(with->model);
  PackSection s;
  s.tag = al::kSectionLatentModel;
  s.version = al::kLatentModelSectionVersion;
  s.name = "punch";
  s.data = bytes;
  CHECK(al::decode_latent_model(s).ok());
}
