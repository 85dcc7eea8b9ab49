// The LATM section and the runtime predictor on a model trained from synthetic gait clips.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

#include "anima/bake/latent/embed.h"
#include "anima/bake/pack_writer.h"
#include "anima/latent/model.h"
#include "anima/latent/pose_vector.h"
#include "anima/latent/predict.h"
#include "latent_fixtures.h"

using namespace anima;
using namespace anima::bake::latent;
namespace al = anima::latent;

namespace {

// One trained model shared by the cases below (training costs about a second).
const Embedding& trained() {
  static const Embedding e = [] {
    const Skeleton s = test::latent_test_skeleton();
    const std::vector<Clip> clips = {test::latent_test_clip(s, "walk", 45, 0.0f),
                                     test::latent_test_clip(s, "turn", 35, 2.0f, 1.0f, 0.7f)};
    EmbedOptions o;
    o.objective.latent_dim = 3;
    o.train.max_iterations = 80;
    o.sparse_points = 40;
    return std::move(embed(s, "test", clips, o).value());
  }();
  return e;
}

const al::LatentModel& model() {
  static const al::LatentModel m = std::move(al::LatentModel::create(trained().model).value());
  return m;
}

std::vector<float> point(int frame) {
  const auto p = model().latent_point(frame);
  return std::vector<float>(p.begin(), p.end());
}

std::vector<float> data_pose(int frame) {
  const Dataset& d = trained().dataset;
  return std::vector<float>(d.pose.begin() + frame * d.pose_dim,
                            d.pose.begin() + (frame + 1) * d.pose_dim);
}

PackSection section_of(const std::vector<std::byte>& bytes, uint16_t version = 1) {
  PackSection s;
  s.tag = al::kSectionLatentModel;
  s.version = version;
  s.name = "test";
  s.data = bytes;
  return s;
}

}  // namespace

TEST_CASE("LATM round-trips every field through encode and decode") {
  const auto bytes = encode_latent_model(trained().model);
  CHECK(bytes.size() % 16 == 0);
  auto m = al::decode_latent_model(section_of(bytes));
  REQUIRE(m.ok());
  const al::LatentModelDesc& a = trained().model;
  const al::LatentModelDesc& b = m->desc();
  CHECK(a.x == b.x);
  CHECK(a.pose_kinv == b.pose_kinv);
  CHECK(a.pose_weights == b.pose_weights);
  CHECK(a.velocity_weights == b.velocity_weights);
  CHECK(a.dynamics_kinv == b.dynamics_kinv);
  CHECK(a.sparse_vinv == b.sparse_vinv);
  CHECK(a.pose_channels == b.pose_channels);
  CHECK(a.velocity_frames == b.velocity_frames);
  CHECK(a.mu_sigma == b.mu_sigma);
  CHECK(a.beta[3] == b.beta[3]);
  REQUIRE(b.clips.size() == 2);
  CHECK(b.clips[1].name == "turn");
  CHECK(b.clips[1].start == 45);
  CHECK(b.skeleton == "test");
  // Through a real pack as well.
  bake::PackWriter w;
  REQUIRE(add_latent_model(w, "gait", a).ok());
  const auto pack_bytes = w.bytes();
  auto pack = Pack::open(pack_bytes);
  REQUIRE(pack.ok());
  CHECK(al::read_latent_model(*pack, "gait").ok());
  CHECK_FALSE(al::read_latent_model(*pack, "other").ok());
}

TEST_CASE("LATM decoder rejects truncation, corruption and unknown versions with a message") {
  const auto bytes = encode_latent_model(trained().model);
  auto v2 = al::decode_latent_model(section_of(bytes, 2));
  REQUIRE_FALSE(v2.ok());
  CHECK(v2.error().message.find("unknown section version 2") != std::string::npos);
  // Truncated at many offsets: always an error naming the section, never a crash.
  for (size_t cut = 0; cut < bytes.size(); cut += 1 + cut / 7) {
    const std::vector<std::byte> part(bytes.begin(), bytes.begin() + cut);
    auto r = al::decode_latent_model(section_of(part));
    CAPTURE(cut);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message.rfind("section LATM 'test': ", 0) == 0);
  }
  // A huge frame count is refused before anything is allocated for it.
  auto big = bytes;
  big[8] = std::byte{0xff};
  big[9] = std::byte{0xff};
  CHECK_FALSE(al::decode_latent_model(section_of(big)).ok());
  // An out-of-range pose channel index is caught by the model rules.
  auto bad = bytes;
  const size_t channels_at = [&] {
    // Offset of the pose channel table: header 160 bytes, skeleton name, X, pose mean.
    const auto& d = trained().model;
    auto align = [](size_t v) { return (v + 15) / 16 * 16; };
    size_t at = align(160 + 4 + d.skeleton.size());
    at = align(at + 8 * d.x.size());
    at = align(at + 8 * d.pose_mean.size());
    return at;
  }();
  bad[channels_at] = std::byte{0x7f};
  bad[channels_at + 1] = std::byte{0x7f};
  auto r = al::decode_latent_model(section_of(bad));
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("pose_channels") != std::string::npos);
}

TEST_CASE("pose mean reproduces the training poses and the variance grows away from the data") {
  const al::LatentModel& m = model();
  al::LatentWorkspace ws(m);
  std::vector<float> y(static_cast<size_t>(m.pose_dim()));
  double worst = 0.0, spread = 0.0;
  for (int f = 0; f < m.frame_count(); f += 3) {
    REQUIRE(al::latent_pose_mean(m, point(f), ws, y));
    const auto truth = data_pose(f);
    for (size_t c = 0; c < y.size(); ++c) {
      worst = std::max(worst, double(std::abs(y[c] - truth[c])));
      spread = std::max(spread, double(std::abs(truth[c] - m.desc().pose_mean[c])));
    }
  }
  CHECK(worst < 0.1 * spread);
  const double at_data = al::latent_pose_variance(m, point(10), ws);
  std::vector<float> far = point(10);
  for (float& v : far) v += 100.0f;
  const double away = al::latent_pose_variance(m, far, ws);
  CHECK(at_data >= 0.0);
  CHECK(at_data < 0.2 * m.desc().alpha[0]);
  CHECK(away == doctest::Approx(m.desc().alpha[0]).epsilon(1e-6));
  CHECK(m.desc().mu_sigma > 0.0);
  CHECK(m.desc().mu_sigma < 0.2 * m.desc().alpha[0]);
  // Wrong sizes are refused.
  CHECK_FALSE(al::latent_pose_mean(m, std::vector<float>(2), ws, y));
  CHECK(al::latent_pose_variance(m, std::vector<float>(5), ws) < 0.0);
}

TEST_CASE("velocity GP: zero latent motion gives zero velocity; training pairs reproduce root motion") {
  const al::LatentModel& m = model();
  al::LatentWorkspace ws(m);
  std::vector<float> v(static_cast<size_t>(m.velocity_dim()));
  const std::vector<float> zero(3, 0.0f);
  CHECK(al::latent_velocity(m, point(20), zero, ws, v, -1, true) >= 0.0);
  for (float c : v) CHECK(c == 0.0f);
  // Frame 20 of the straight walk (1.2 m/s forward), frame 60 of the turn (0.7 rad/s).
  for (int f : {20, 60}) {
    const auto a = point(f - 1), b = point(f);
    std::vector<float> xd(3);
    for (int k = 0; k < 3; ++k) xd[size_t(k)] = b[size_t(k)] - a[size_t(k)];
    REQUIRE(al::latent_velocity(m, b, xd, ws, v, al::kRootVelocityChannels) >= 0.0);
    const Dataset& d = trained().dataset;
    const int row = f - (f >= 45 ? 2 : 1);
    const double vz = d.velocity[size_t(row * d.velocity_dim + al::kVelocityLocalZ)];
    const double yaw = d.velocity[size_t(row * d.velocity_dim + al::kVelocityYawRate)];
    CAPTURE(f);
    CHECK(v[al::kVelocityLocalZ] == doctest::Approx(vz).epsilon(0.1));
    CHECK(std::abs(v[al::kVelocityYawRate] - yaw) < 0.15);
  }
}

TEST_CASE("dynamics predicts the next training frame") {
  const al::LatentModel& m = model();
  al::LatentWorkspace ws(m);
  std::vector<float> next(3);
  double err = 0.0, step = 0.0;
  for (int t = 5; t < 40; ++t) {
    const double var = al::latent_dynamics(m, point(t - 1), point(t - 2), ws, next);
    REQUIRE(var >= 0.0);
    const auto truth = point(t), prev = point(t - 1);
    for (int k = 0; k < 3; ++k) {
      err += std::abs(next[size_t(k)] - truth[size_t(k)]);
      step += std::abs(truth[size_t(k)] - prev[size_t(k)]);
    }
  }
  CHECK(err < 0.5 * step);  // better than standing still
}

TEST_CASE("conditional mean blends a deviation back toward g_y (§6.2)") {
  const al::LatentModel& m = model();
  al::LatentWorkspace ws(m);
  const size_t d = static_cast<size_t>(m.pose_dim());
  std::vector<float> g_t(d), g_prev(d), mu(d);
  const auto xt = point(31), xp = point(30);
  REQUIRE(al::latent_pose_mean(m, xt, ws, g_t));
  REQUIRE(al::latent_pose_mean(m, xp, ws, g_prev));
  // No deviation: exactly g_y(x_t).
  const double s0 = al::latent_pose_conditional(m, xt, xp, g_prev, ws, mu);
  REQUIRE(s0 >= 0.0);
  for (size_t c = 0; c < d; ++c) CHECK(mu[c] == doctest::Approx(g_t[c]).epsilon(1e-5));
  CHECK(s0 <= al::latent_pose_variance(m, xt, ws) + 1e-12);
  // A deviation of the previous pose carries over scaled by Σ12/Σ22 in (0, 1].
  std::vector<float> y_prev = g_prev;
  y_prev[0] += 0.1f;
  al::latent_pose_conditional(m, xt, xp, y_prev, ws, mu);
  const double gain = (mu[0] - g_t[0]) / 0.1;
  CHECK(gain > 0.0);
  CHECK(gain <= 1.0 + 1e-3);
  for (size_t c = 1; c < d; ++c) CHECK(mu[c] == doctest::Approx(g_t[c]).epsilon(1e-5));
  // At the same latent point the deviation carries over whole, with zero variance left.
  const double same = al::latent_pose_conditional(m, xp, xp, y_prev, ws, mu);
  CHECK(mu[0] - g_prev[0] == doctest::Approx(0.1).epsilon(1e-3));
  CHECK(same == doctest::Approx(0.0).epsilon(1e-9));
  // Far from the previous point the correction fades.
  std::vector<float> x_far = xt;
  for (float& v : x_far) v += 10.0f;
  std::vector<float> g_far(d);
  al::latent_pose_mean(m, x_far, ws, g_far);
  al::latent_pose_conditional(m, x_far, xp, y_prev, ws, mu);
  CHECK(std::abs(mu[0] - g_far[0]) < 1e-4);
}

TEST_CASE("latent inversion finds a point whose pose matches the target") {
  const al::LatentModel& m = model();
  al::LatentWorkspace ws(m);
  const size_t d = static_cast<size_t>(m.pose_dim());
  std::vector<float> target(d), x(3), y(d);
  // The pose between frames 12 and 13 of the walk.
  const auto a = point(12), b = point(13);
  std::vector<float> mid(3);
  for (int k = 0; k < 3; ++k) mid[size_t(k)] = 0.5f * (a[size_t(k)] + b[size_t(k)]);
  REQUIRE(al::latent_pose_mean(m, mid, ws, target));
  const al::InversionResult r = al::latent_invert(m, target, ws, x);
  REQUIRE(r.ok);
  REQUIRE(r.start_frame >= 0);
  CHECK(r.iterations >= 1);
  al::latent_pose_mean(m, x, ws, y);
  double err = 0.0, err_start = 0.0;
  std::vector<float> ys(d);
  al::latent_pose_mean(m, point(r.start_frame), ws, ys);
  for (size_t c = 0; c < d; ++c) {
    err += std::abs(y[c] - target[c]);
    err_start += std::abs(ys[c] - target[c]);
  }
  CHECK(err <= err_start);
  CHECK(err < 0.05 * double(d));  // mean absolute channel error below 0.05
}

TEST_CASE("sparse predictor approximates the exact one") {
  const al::LatentModel& m = model();
  REQUIRE(m.sparse_count() == 40);
  al::LatentWorkspace ws(m);
  const size_t d = static_cast<size_t>(m.pose_dim());
  std::vector<float> exact(d), sparse(d);
  double err = 0.0, spread = 0.0;
  for (int f = 0; f < m.frame_count(); f += 2) {
    al::latent_pose_mean(m, point(f), ws, exact);
    REQUIRE(al::latent_pose_sparse(m, point(f), ws, sparse) >= 0.0);
    for (size_t c = 0; c < d; ++c) {
      err = std::max(err, double(std::abs(exact[c] - sparse[c])));
      spread = std::max(spread, double(std::abs(exact[c] - m.desc().pose_mean[c])));
    }
  }
  CHECK(err < 0.25 * spread);
}

TEST_CASE("model rules reject inconsistent descriptions") {
  al::LatentModelDesc d = trained().model;
  CHECK(al::LatentModel::create(d).ok());
  {
    auto b = d;
    b.pose_kinv.pop_back();
    CHECK_FALSE(al::LatentModel::create(b).ok());
  }
  {
    auto b = d;
    b.velocity_frames[0] = 45;  // first frame of the second clip: its pair would cross clips
    auto r = al::LatentModel::create(b);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message.find("velocity frame 45") != std::string::npos);
  }
  {
    auto b = d;
    b.alpha[1] = -1.0;
    CHECK_FALSE(al::LatentModel::create(b).ok());
  }
  {
    auto b = d;
    b.x[3] = std::nan("");
    CHECK_FALSE(al::LatentModel::create(b).ok());
  }
  {
    auto b = d;
    b.clips[1].start = 44;
    CHECK_FALSE(al::LatentModel::create(b).ok());
  }
}
