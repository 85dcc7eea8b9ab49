// The LATM section and the runtime predictor on a model trained from synthetic gait clips.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

#include "anima/bake/latent/embed.h"
#include "anima/bake/pack_writer.h"
#include "anima/latent/model.h"
#include "anima/latent/pose_vector.h"
#include "anima/latent/predict.h"
#include "../../runtime/latent/latent_reference.h"
#include "latent_fixtures.h"

using namespace anima;
using namespace anima::bake::latent;
namespace al = anima::latent;
namespace ref = anima::test::latent_ref;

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

TEST_CASE("trained model: every variance equals k(x,x) - kᵀK⁻¹k computed from its data") {
  // The reference (tests/runtime/latent/latent_reference.h) rebuilds each K from the trained
  // latent points and hyperparameters and solves by Cholesky, independently of the K⁻¹ the bake
  // stored. Queries: training frames, midpoints of consecutive frames, points between the two
  // clips and off the data, and one far away.
  const al::LatentModel& m = model();
  al::LatentWorkspace ws(m);
  const std::vector<double> L = ref::pose_factor(m);
  const double a1 = m.desc().alpha[0];
  std::vector<std::vector<float>> queries;
  for (int f : {0, 10, 44, 45, 60, 79}) queries.push_back(point(f));
  for (int f : {12, 30, 50, 70}) {
    std::vector<float> mid(3);
    for (int k = 0; k < 3; ++k) mid[size_t(k)] = 0.5f * (point(f)[size_t(k)] + point(f + 1)[size_t(k)]);
    queries.push_back(mid);
  }
  {
    std::vector<float> between(3), off = point(20);
    for (int k = 0; k < 3; ++k) between[size_t(k)] = 0.5f * (point(20)[size_t(k)] + point(60)[size_t(k)]);
    for (float& v : off) v += 0.7f / std::sqrt(float(m.desc().alpha[1]));  // 1.2 length scales
    queries.push_back(between);
    queries.push_back(off);
    queries.push_back({50.0f, -50.0f, 50.0f});
  }
  std::vector<float> y(static_cast<size_t>(m.pose_dim())), v(static_cast<size_t>(m.velocity_dim())), xn(3);
  double smallest = 1e300, largest = 0.0;
  for (size_t i = 0; i < queries.size(); ++i) {
    CAPTURE(i);
    const std::vector<float>& x = queries[i];
    const std::vector<double> xd = ref::to_double(x);
    const double s2_ref = ref::pose_variance(m, L, xd);
    smallest = std::min(smallest, s2_ref);
    largest = std::max(largest, s2_ref);
    // The variance at a training point is a small difference of O(α1) numbers: absolute
    // tolerance a millionth of α1 (K⁻¹'s conditioning), relative 1e-6 elsewhere.
    CHECK(std::abs(al::latent_pose_variance(m, x, ws) - s2_ref) <= 1e-6 * a1 + 1e-6 * s2_ref);
    CHECK(std::abs(al::latent_pose_sparse(m, x, ws, y) - ref::sparse_variance(m, xd)) <=
          1e-6 * a1 + 1e-6 * s2_ref);
    // Velocity at the step the data takes at frame 20 and at its reverse.
    std::vector<float> step(3);
    for (int k = 0; k < 3; ++k) step[size_t(k)] = point(21)[size_t(k)] - point(20)[size_t(k)];
    for (int sign : {1, -1}) {
      std::vector<float> s = step;
      for (float& e : s) e *= float(sign);
      const double vv = al::latent_velocity(m, x, s, ws, v, -1, true);
      const double vr = ref::velocity_variance(m, xd, ref::to_double(s));
      CHECK(std::abs(vv - vr) <= 1e-6 * m.desc().beta[0] * ref::norm(ref::to_double(s)) + 1e-6 * vr);
    }
    std::vector<float> prev = x;
    for (int k = 0; k < 3; ++k) prev[size_t(k)] -= step[size_t(k)];
    const double dv = al::latent_dynamics(m, x, prev, ws, xn);
    const double dr = ref::dynamics_variance(m, xd, ref::to_double(prev));
    CHECK(std::abs(dv - dr) <= 1e-6 * m.desc().gamma[0] + 1e-6 * dr);
  }
  CHECK(smallest < 0.05 * a1);
  CHECK(largest == doctest::Approx(a1).epsilon(1e-9));
  // The stored μσ is the mean reference variance over the training frames.
  double mean = 0.0;
  for (int f = 0; f < m.frame_count(); ++f) mean += ref::pose_variance(m, L, ref::to_double(point(f)));
  mean /= m.frame_count();
  CHECK(m.desc().mu_sigma == doctest::Approx(mean).epsilon(1e-5));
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

TEST_CASE("latent inversion from a distant start frame reaches a stationary point of p(y | x)") {
  // Targets: the model's pose midway between walk frames 12 and 16 (the start frame is about two
  // frames from it), and the data pose of turn frame 60 with its root height raised 5 cm (a pose
  // no frame has). For each: the objective is the documented E(x) (reference), the answer is a
  // stationary point of it by central differences, and the objective fell from the start. For the
  // first target, which the model can reproduce, the pose also matches far better than the start
  // frame's. (The second cannot be reproduced: p(y | x) then prefers a point of higher variance
  // over a closer pose, as the objective says, so its pose error is not asserted.)
  const al::LatentModel& m = model();
  al::LatentWorkspace ws(m);
  const std::vector<double> L = ref::pose_factor(m);
  const size_t d = static_cast<size_t>(m.pose_dim());
  std::vector<std::vector<float>> targets;
  {
    std::vector<float> mid(3), t(d);
    for (int k = 0; k < 3; ++k) mid[size_t(k)] = 0.5f * (point(12)[size_t(k)] + point(16)[size_t(k)]);
    REQUIRE(al::latent_pose_mean(m, mid, ws, t));
    targets.push_back(t);
    t = data_pose(60);
    t[0] += 0.05f;
    targets.push_back(t);
  }
  const double ls = 1.0 / std::sqrt(m.desc().alpha[1]);  // kernel length scale
  for (size_t i = 0; i < targets.size(); ++i) {
    CAPTURE(i);
    const std::vector<float>& target = targets[i];
    std::vector<float> x(3), y(d), ys(d);
    const al::InversionResult r = al::latent_invert(m, target, ws, x);
    REQUIRE(r.ok);
    REQUIRE(r.start_frame >= 0);
    const std::vector<double> xs = ref::to_double(point(r.start_frame)), xa = ref::to_double(x);
    double travel = 0.0;
    for (int k = 0; k < 3; ++k) travel += (xa[size_t(k)] - xs[size_t(k)]) * (xa[size_t(k)] - xs[size_t(k)]);
    travel = std::sqrt(travel) / ls;
    const double g_start = ref::norm(ref::inversion_gradient_fd(m, L, target, xs, 1e-5 * ls));
    const double g_end = ref::norm(ref::inversion_gradient_fd(m, L, target, xa, 1e-5 * ls));
    MESSAGE("start frame " << r.start_frame << ", " << r.iterations << " iterations, moved " << travel
                           << " length scales; |dE/dx| " << g_start << " -> " << g_end);
    CHECK(travel > 0.05);
    CHECK(r.objective == doctest::Approx(ref::inversion_objective(m, L, target, xa)).epsilon(1e-5));
    CHECK(r.objective < ref::inversion_objective(m, L, target, xs));
    // Measured 6e-6 and 5e-9 of the start; halving the variance term of the runtime gradient
    // (a deliberate bug) leaves 1e-4 and 5e-4.
    CHECK(g_end < 3e-5 * g_start);
    al::latent_pose_mean(m, x, ws, y);
    al::latent_pose_mean(m, point(r.start_frame), ws, ys);
    double err = 0.0, err_start = 0.0;
    for (size_t j = 0; j < m.desc().pose_channels.size(); ++j) {
      const size_t c = static_cast<size_t>(m.desc().pose_channels[j]);
      const double w = m.desc().pose_scale[j];
      err += w * w * (y[c] - target[c]) * (y[c] - target[c]);
      err_start += w * w * (ys[c] - target[c]) * (ys[c] - target[c]);
    }
    if (i == 0) CHECK(err < 0.01 * err_start);
  }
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
