// Runtime latent module on its own: pose vectors, model rules, variances against a brute-force
// GP reference, latent inversion from far away, and no heap allocation per call.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#define ANIMA_ALLOC_COUNTER_DEFINE
#include "../../alloc_counter.h"
#include "anima/latent/model.h"
#include "anima/latent/pose_vector.h"
#include "anima/latent/predict.h"
#include "latent_reference.h"

using namespace anima;
namespace al = anima::latent;
namespace ref = anima::test::latent_ref;
using anima::test::allocation_count;

namespace {

// A hand-built two-joint model over 6 frames on a circle (weights and K⁻¹ need not come from a
// real fit for these checks; K⁻¹ is the identity).
al::LatentModelDesc tiny_desc() {
  al::LatentModelDesc d;
  d.skeleton = "tiny";
  d.joint_count = 2;
  d.latent_dim = 2;
  const int n = 6;
  for (int i = 0; i < n; ++i) {
    d.x.push_back(std::cos(i * 1.0));
    d.x.push_back(std::sin(i * 1.0));
  }
  d.clips = {{"a", 0, 3, false}, {"b", 3, 3, true}};
  d.pose_mean = {1.0, 0, 0, 0, 1, 0, 0, 0, 1, 0.0, 0.5, 0.0};  // height, 2 quats, 1 translation
  d.pose_channels = {0, 5};
  d.pose_scale = {2.0, 4.0};
  for (int i = 0; i < n * 2; ++i) d.pose_weights.push_back(0.01 * i);
  d.pose_kinv.assign(n * n, 0.0);
  for (int i = 0; i < n; ++i) d.pose_kinv[size_t(i * n + i)] = 1.0;
  d.velocity_frames = {1, 2, 4, 5};
  d.velocity_channels = {1, 2};
  d.velocity_scale = {1.0, 1.0};
  d.velocity_weights.assign(4 * 2, 0.5);
  d.velocity_kinv.assign(16, 0.0);
  for (int i = 0; i < 4; ++i) d.velocity_kinv[size_t(i * 4 + i)] = 1.0;
  d.dynamics_frames = {2, 5};
  d.dynamics_weights.assign(2 * 2, 0.1);
  d.dynamics_kinv = {1.0, 0.0, 0.0, 1.0};
  d.sparse_points = {1.0, 0.0, 0.0, 1.0};
  d.sparse_weights.assign(2 * 2, 0.2);
  d.sparse_vinv = {0.5, 0.0, 0.0, 0.5};
  return d;
}

// Inverse of a symmetric positive definite matrix by Gauss-Jordan elimination (partial
// pivoting): the model's stored K⁻¹, computed differently from the reference's Cholesky solves.
std::vector<double> inverse(std::vector<double> a, int n) {
  std::vector<double> inv(size_t(n * n), 0.0);
  for (int i = 0; i < n; ++i) inv[size_t(i * n + i)] = 1.0;
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r) {
      if (std::abs(a[size_t(r * n + c)]) > std::abs(a[size_t(p * n + c)])) p = r;
    }
    for (int k = 0; k < n; ++k) {
      std::swap(a[size_t(c * n + k)], a[size_t(p * n + k)]);
      std::swap(inv[size_t(c * n + k)], inv[size_t(p * n + k)]);
    }
    const double d = a[size_t(c * n + c)];
    REQUIRE(std::abs(d) > 1e-14);
    for (int k = 0; k < n; ++k) {
      a[size_t(c * n + k)] /= d;
      inv[size_t(c * n + k)] /= d;
    }
    for (int r = 0; r < n; ++r) {
      if (r == c) continue;
      const double f = a[size_t(r * n + c)];
      if (f == 0.0) continue;
      for (int k = 0; k < n; ++k) {
        a[size_t(r * n + k)] -= f * a[size_t(c * n + k)];
        inv[size_t(r * n + k)] -= f * inv[size_t(c * n + k)];
      }
    }
  }
  return inv;
}

// Row-major product (r x n) * (n x c).
std::vector<double> multiply(const std::vector<double>& a, const std::vector<double>& b, int r,
                             int n, int c) {
  std::vector<double> out(size_t(r * c), 0.0);
  for (int i = 0; i < r; ++i) {
    for (int k = 0; k < n; ++k) {
      for (int j = 0; j < c; ++j) out[size_t(i * c + j)] += a[size_t(i * n + k)] * b[size_t(k * c + j)];
    }
  }
  return out;
}

// The modelled pose channels of the fitted model as functions of the latent point: root height,
// one quaternion component, and joint 1's x translation, which grows linearly along the path so
// that every pose on it belongs to one latent point.
constexpr int kFittedFrames = 12;
std::vector<double> fitted_pose(double x0, double x1) {
  return {0.9 + 0.08 * std::cos(0.9 * x0), 0.3 * std::sin(0.45 * x0 + 0.5 * x1), 0.1 * x0};
}

// A two-joint model whose three GPs are fitted exactly as the bake fits them (K⁻¹ and K⁻¹ Y from
// the kernel formulas, here by Gauss-Jordan) to 12 frames on a gentle curve in a 2-D latent
// space, spaced 1.2 kernel length scales apart (α2 = 1), in two clips of 6 frames.
al::LatentModelDesc fitted_desc() {
  al::LatentModelDesc d;
  d.skeleton = "fitted";
  d.joint_count = 2;
  d.latent_dim = 2;
  const int n = kFittedFrames, q = 2;
  for (int i = 0; i < n; ++i) {
    d.x.push_back(1.2 * i);
    d.x.push_back(0.4 * std::sin(0.8 * i));
  }
  d.clips = {{"a", 0, 6, false}, {"b", 6, 6, false}};
  d.alpha[0] = 1.0;
  d.alpha[1] = 1.0;
  d.alpha[2] = 1e4;
  d.pose_mean = {0.9, 0, 0, 0, 1, 0, 0, 0, 1, 0.0, 0.5, 0.0};
  d.pose_channels = {0, 2, 9};
  d.pose_scale = {5.0, 5.0, 5.0};
  std::vector<double> Yc(static_cast<size_t>(n * 3));
  for (int i = 0; i < n; ++i) {
    const auto y = fitted_pose(d.x[size_t(i * q)], d.x[size_t(i * q + 1)]);
    for (int c = 0; c < 3; ++c) Yc[size_t(i * 3 + c)] = y[size_t(c)] - d.pose_mean[size_t(d.pose_channels[size_t(c)])];
  }
  std::vector<double> K(static_cast<size_t>(n * n));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      K[size_t(i * n + j)] = d.alpha[0] * std::exp(-0.5 * d.alpha[1] *
                                                   ref::sq_dist(&d.x[size_t(i * q)], &d.x[size_t(j * q)], q)) +
                             (i == j ? 1.0 / d.alpha[2] : 0.0);
    }
  }
  d.pose_kinv = inverse(K, n);
  d.pose_weights = multiply(d.pose_kinv, Yc, n, n, 3);

  d.velocity_frames = {1, 2, 3, 4, 5, 7, 8, 9, 10, 11};
  d.velocity_channels = {1, 2};
  d.velocity_scale = {1.0, 1.0};
  d.beta[0] = 2.0;
  d.beta[1] = 0.5;
  d.beta[2] = 1.0;
  d.beta[3] = 1e3;
  d.dynamics_frames = {2, 3, 4, 5, 8, 9, 10, 11};
  d.gamma[0] = 1.5;
  d.gamma[1] = 0.3;
  d.gamma[2] = 1e-3;
  // Placeholders, so that LatentModel::create derives the velocity and dynamics inputs.
  const int mv = int(d.velocity_frames.size()), md = int(d.dynamics_frames.size());
  d.velocity_weights.assign(size_t(mv * 2), 0.0);
  d.velocity_kinv.assign(size_t(mv * mv), 0.0);
  d.dynamics_weights.assign(size_t(md * q), 0.0);
  d.dynamics_kinv.assign(size_t(md * md), 0.0);
  auto draft = al::LatentModel::create(d);
  REQUIRE_MESSAGE(draft.ok(), draft.error().message);
  const auto P = draft->velocity_positions(), S = draft->velocity_steps();
  std::vector<double> Kv(static_cast<size_t>(mv * mv)), Yv(static_cast<size_t>(mv * 2));
  for (int i = 0; i < mv; ++i) {
    for (int j = 0; j < mv; ++j) {
      Kv[size_t(i * mv + j)] = ref::velocity_kernel(*draft, &P[size_t(i * q)], &S[size_t(i * q)],
                                                    &P[size_t(j * q)], &S[size_t(j * q)]) +
                               (i == j ? 1.0 / d.beta[3] : 0.0);
    }
    Yv[size_t(i * 2)] = 0.5 + 0.1 * i;
    Yv[size_t(i * 2 + 1)] = -0.2 * std::cos(0.7 * i);
  }
  d.velocity_kinv = inverse(Kv, mv);
  d.velocity_weights = multiply(d.velocity_kinv, Yv, mv, mv, 2);
  const auto U = draft->dynamics_inputs();
  std::vector<double> Kx(static_cast<size_t>(md * md)), Xo(static_cast<size_t>(md * q));
  for (int i = 0; i < md; ++i) {
    for (int j = 0; j < md; ++j) {
      Kx[size_t(i * md + j)] = d.gamma[0] * std::exp(-0.5 * d.gamma[1] *
                                                     ref::sq_dist(&U[size_t(i * 2 * q)], &U[size_t(j * 2 * q)], 2 * q)) +
                               (i == j ? d.gamma[2] : 0.0);
    }
    for (int c = 0; c < q; ++c) Xo[size_t(i * q + c)] = d.x[size_t(d.dynamics_frames[size_t(i)] * q + c)];
  }
  d.dynamics_kinv = inverse(Kx, md);
  d.dynamics_weights = multiply(d.dynamics_kinv, Xo, md, md, q);

  // Sparse predictor over frames 0, 4, 8, 11 as the bake defines it: Σ = (K_mm + α3 K_mn K_nm)⁻¹,
  // weights α3 Σ K_mn Y, variance matrix K_mm⁻¹ - Σ (K_mm with 1e-6 α1 jitter).
  const int sm = 4;
  const int idx[sm] = {0, 4, 8, 11};
  for (int k : idx) {
    d.sparse_points.push_back(d.x[size_t(k * q)]);
    d.sparse_points.push_back(d.x[size_t(k * q + 1)]);
  }
  std::vector<double> Kmm(static_cast<size_t>(sm * sm)), Kmn(static_cast<size_t>(sm * n));
  for (int i = 0; i < sm; ++i) {
    for (int j = 0; j < sm; ++j) {
      Kmm[size_t(i * sm + j)] = K[size_t(idx[i] * n + idx[j])] - (idx[i] == idx[j] ? 1.0 / d.alpha[2] : 0.0) +
                                (i == j ? 1e-6 * d.alpha[0] : 0.0);
    }
    for (int t = 0; t < n; ++t) Kmn[size_t(i * n + t)] = K[size_t(idx[i] * n + t)] - (idx[i] == t ? 1.0 / d.alpha[2] : 0.0);
  }
  std::vector<double> A = Kmm;
  for (int i = 0; i < sm; ++i) {
    for (int j = 0; j < sm; ++j) {
      for (int t = 0; t < n; ++t) A[size_t(i * sm + j)] += d.alpha[2] * Kmn[size_t(i * n + t)] * Kmn[size_t(j * n + t)];
    }
  }
  const std::vector<double> sigma = inverse(A, sm), kmm_inv = inverse(Kmm, sm);
  const std::vector<double> kmny = multiply(Kmn, Yc, sm, n, 3);
  d.sparse_weights = multiply(sigma, kmny, sm, sm, 3);
  for (double& w : d.sparse_weights) w *= d.alpha[2];
  d.sparse_vinv.resize(static_cast<size_t>(sm * sm));
  for (int i = 0; i < sm * sm; ++i) d.sparse_vinv[size_t(i)] = kmm_inv[size_t(i)] - sigma[size_t(i)];
  return d;
}

const al::LatentModel& fitted() {
  static const al::LatentModel m = std::move(al::LatentModel::create(fitted_desc()).value());
  return m;
}

std::vector<float> fitted_point(int frame) {
  const auto p = fitted().latent_point(frame);
  return std::vector<float>(p.begin(), p.end());
}

// |a - b| <= abs + rel |b|.
bool close(double a, double b, double abs, double rel) {
  return std::abs(a - b) <= abs + rel * std::abs(b);
}

}  // namespace

TEST_CASE("pose vectors round-trip rotations and drop the root's yaw") {
  std::vector<Transform> rest(3), pose(3), back(3);
  rest[1].translation = {0.0f, 0.5f, 0.0f};
  rest[2].translation = {0.0f, 0.4f, 0.0f};
  pose = rest;
  pose[0].translation = {3.0f, 0.9f, -2.0f};
  pose[0].rotation = quat_from_yaw(1.2f) * glm::angleAxis(0.2f, glm::vec3(1, 0, 0));
  pose[1].rotation = -glm::angleAxis(0.7f, glm::normalize(glm::vec3(1, 2, 3)));
  pose[2].rotation = glm::angleAxis(-0.4f, glm::vec3(0, 0, 1));
  std::vector<float> y(static_cast<size_t>(al::pose_vector_size(3)));
  std::vector<float> ref(y.size(), 0.0f);
  for (int j = 0; j < 3; ++j) ref[size_t(4 + 4 * j)] = 1.0f;  // identity w = 1 references
  al::pose_to_vector(pose, ref, y);
  CHECK(y[0] == doctest::Approx(0.9f));
  for (int j = 0; j < 3; ++j) CHECK(y[size_t(4 + 4 * j)] >= 0.0f);  // hemisphere of the reference
  al::vector_to_pose(y, rest, back);
  CHECK(back[0].translation.x == 0.0f);
  CHECK(back[0].translation.y == doctest::Approx(0.9f));
  CHECK(std::abs(quat_heading(back[0].rotation)) < 1e-5f);
  CHECK(quat_angle_between(back[0].rotation, glm::angleAxis(0.2f, glm::vec3(1, 0, 0))) < 1e-5f);
  CHECK(quat_angle_between(back[1].rotation, pose[1].rotation) < 1e-5f);
  CHECK(back[2].translation.y == doctest::Approx(0.4f));
}

TEST_CASE("velocity vectors hold root motion per second and joint angular velocity") {
  std::vector<Transform> a(2), b(2);
  b[1].rotation = glm::angleAxis(0.1f, glm::vec3(0, 1, 0));
  b[0].translation.y = 0.02f;
  std::vector<float> v(static_cast<size_t>(al::velocity_vector_size(2)));
  al::velocity_between(a, b, glm::vec2(0.01f, 0.05f), 0.02f, 0.1f, v);
  CHECK(v[al::kVelocityLocalX] == doctest::Approx(0.1f));
  CHECK(v[al::kVelocityLocalZ] == doctest::Approx(0.5f));
  CHECK(v[al::kVelocityYawRate] == doctest::Approx(0.2f));
  CHECK(v[al::kVelocityHeight] == doctest::Approx(0.2f));
  CHECK(v[al::kVelocityAngular + 3 + 1] == doctest::Approx(1.0f).epsilon(1e-4));
}

TEST_CASE("predictions allocate nothing once the workspace exists") {
  // Every per-call function of predict.h, on the hand-built model and on the fitted one (where
  // the inversion starts away from its answer, so BFGS and its line search run many steps).
  REQUIRE(anima::test::allocation_counter_works());
  auto tiny = al::LatentModel::create(tiny_desc());
  REQUIRE(tiny.ok());
  for (const al::LatentModel* m : std::vector<const al::LatentModel*>{&*tiny, &fitted()}) {
    al::LatentWorkspace ws(*m);
    std::vector<float> x = {0.3f, 0.2f}, xp = {0.25f, 0.1f}, xd = {0.05f, 0.1f};
    std::vector<float> y(12), y_prev(12, 0.5f), target(12), v(13), xn(2), out(2);
    {
      al::LatentWorkspace wf(fitted());
      REQUIRE(al::latent_pose_mean(fitted(), std::vector<float>{4.2f, 0.9f}, wf, target));
    }
    int iterations = 0;
    // Results are checked after the loop: the test framework may allocate while checking.
    bool ok = true;
    const long before = allocation_count();
    for (int i = 0; i < 10; ++i) {
      ok = al::latent_pose_mean(*m, x, ws, y) && ok;
      ok = al::latent_pose_variance(*m, x, ws) >= 0.0 && ok;
      ok = al::latent_velocity(*m, x, xd, ws, v, -1, true) >= 0.0 && ok;
      ok = al::latent_velocity(*m, x, xd, ws, v, al::kRootVelocityChannels, false) >= 0.0 && ok;
      ok = al::latent_dynamics(*m, x, xp, ws, xn) >= 0.0 && ok;
      ok = al::latent_pose_conditional(*m, x, xp, y_prev, ws, y) >= 0.0 && ok;
      ok = al::latent_pose_sparse(*m, x, ws, y) >= 0.0 && ok;
      ok = al::latent_pose_sparse(*m, x, ws, y, false) >= 0.0 && ok;
      const al::InversionResult r = al::latent_invert(*m, m == &fitted() ? target : y_prev, ws, out);
      ok = r.ok && ok;
      iterations += r.iterations;
    }
    const long after = allocation_count();
    CHECK(ok);
    CHECK(after == before);
    if (m == &fitted()) CHECK(iterations >= 30);  // the inversion really iterated
  }
  // Pose and velocity vectors convert without allocating too.
  std::vector<Transform> a(3), b(3), back(3);
  b[1].rotation = glm::angleAxis(0.3f, glm::vec3(1, 0, 0));
  std::vector<float> y(size_t(al::pose_vector_size(3))), ydot(size_t(al::velocity_vector_size(3)));
  const long before = allocation_count();
  for (int i = 0; i < 10; ++i) {
    al::pose_to_vector(b, {}, y);
    al::vector_to_pose(y, a, back);
    al::velocity_between(a, b, glm::vec2(0.01f, 0.02f), 0.01f, 1.0f / 30.0f, ydot);
  }
  const long after = allocation_count();
  CHECK(after == before);
  CHECK(quat_angle_between(back[1].rotation, b[1].rotation) < 1e-5f);
}

TEST_CASE("variances equal k(x,x) - kᵀK⁻¹k computed from the model's data in double") {
  // The reference (latent_reference.h) builds each K from the model's inputs and kernel formula
  // and solves by Cholesky; the model's K⁻¹ came from Gauss-Jordan. On the data, between frames,
  // off the path and far away (where s² -> k(x,x)).
  const al::LatentModel& m = fitted();
  al::LatentWorkspace ws(m);
  const std::vector<double> L = ref::pose_factor(m);
  std::vector<std::vector<float>> queries = {fitted_point(0), fitted_point(5), fitted_point(11)};
  for (const auto [a, b] : {std::pair{2, 3}, std::pair{6, 7}, std::pair{9, 10}}) {
    std::vector<float> mid(2);
    for (int c = 0; c < 2; ++c) mid[size_t(c)] = 0.5f * (fitted_point(a)[size_t(c)] + fitted_point(b)[size_t(c)]);
    queries.push_back(mid);
  }
  queries.push_back({4.1f, 1.3f});
  queries.push_back({-2.0f, -0.7f});
  queries.push_back({40.0f, 40.0f});
  std::vector<float> y(12), yc(12), mu(12), v(13), xn(2);
  double largest = 0.0, smallest = 1e300;
  for (size_t i = 0; i < queries.size(); ++i) {
    CAPTURE(i);
    const std::vector<float>& x = queries[i];
    const std::vector<double> xd = ref::to_double(x);
    // Pose GP.
    const double s2 = al::latent_pose_variance(m, x, ws);
    const double s2_ref = ref::pose_variance(m, L, xd);
    CHECK(close(s2, s2_ref, 1e-10, 1e-7));
    largest = std::max(largest, s2_ref);
    smallest = std::min(smallest, s2_ref);
    // Sparse predictor.
    const double sp = al::latent_pose_sparse(m, x, ws, y);
    CHECK(close(sp, ref::sparse_variance(m, xd), 1e-9, 1e-6));
    // Velocity GP, at a step like the data's and at one unlike it.
    for (const std::vector<float>& step : {std::vector<float>{1.2f, 0.1f}, std::vector<float>{-0.3f, 0.8f}}) {
      const double vv = al::latent_velocity(m, x, step, ws, v, -1, true);
      CHECK(close(vv, ref::velocity_variance(m, xd, ref::to_double(step)), 1e-10, 1e-7));
    }
    // Dynamics GP from (x, x - one step back along the path).
    const std::vector<float> prev = {x[0] - 1.2f, x[1] - 0.1f};
    const double dv = al::latent_dynamics(m, x, prev, ws, xn);
    CHECK(close(dv, ref::dynamics_variance(m, xd, ref::to_double(prev)), 1e-10, 1e-7));
    // §6.2 conditional: σ = Σ11 - Σ12²/Σ22 and μ = g(x_t) + Σ12/Σ22 (y_prev - g(x_prev)).
    const std::vector<float> xp = {x[0] - 0.6f, x[1] + 0.2f};
    std::vector<float> y_prev(12);
    REQUIRE(al::latent_pose_mean(m, xp, ws, y_prev));
    y_prev[0] += 0.05f;
    y_prev[9] -= 0.04f;
    const double s11 = ref::pose_covariance(m, L, xd, xd);
    const double s12 = ref::pose_covariance(m, L, xd, ref::to_double(xp));
    const double s22 = ref::pose_covariance(m, L, ref::to_double(xp), ref::to_double(xp));
    const double cs = al::latent_pose_conditional(m, x, xp, y_prev, ws, mu);
    CHECK(close(cs, s11 - s12 * s12 / s22, 1e-9, 1e-6));
    REQUIRE(al::latent_pose_mean(m, x, ws, yc));
    CHECK(mu[0] == doctest::Approx(yc[0] + s12 / s22 * 0.05).epsilon(1e-4));
    CHECK(mu[9] == doctest::Approx(yc[9] - s12 / s22 * 0.04).epsilon(1e-4));
  }
  // The queries span the range: near zero on the data, the prior variance far away.
  CHECK(smallest < 1e-3);
  CHECK(largest == doctest::Approx(m.desc().alpha[0]).epsilon(1e-9));
}

TEST_CASE("latent inversion travels from its start frame to the brute-force optimum") {
  // Targets whose closest example frame is far (in kernel length scales, here latent units) from
  // the point that best explains them. The answer is found by brute force: a grid over the whole
  // data region of the reference objective E(x), refined three times.
  const al::LatentModel& m = fitted();
  al::LatentWorkspace ws(m);
  const std::vector<double> L = ref::pose_factor(m);
  struct Target {
    const char* name;
    std::vector<float> y;
  };
  std::vector<Target> targets;
  {
    // Frame 2's pose with joint 1's translation of frame 5: the channels pull apart, and the best
    // compromise lies between frames 4 and 5, 0.6 from the start frame (4).
    std::vector<float> y(12);
    REQUIRE(al::latent_pose_mean(m, fitted_point(2), ws, y));
    y[9] = 0.1f * 6.0f;
    targets.push_back({"frame 2 with frame 5's translation", y});
    // Frame 8's pose with joint 1's translation (which grows along the path) set to frame 6's and
    // its height raised: a pose no frame has; the optimum is 0.7 from the start frame (7).
    REQUIRE(al::latent_pose_mean(m, fitted_point(8), ws, y));
    y[9] = 0.1f * 7.2f;
    y[0] += 0.05f;
    targets.push_back({"perturbed frame 8", y});
  }
  for (const Target& t : targets) {
    CAPTURE(std::string(t.name));
    // Brute force.
    double best = 1e300;
    std::vector<double> xb = {0.0, 0.0};
    double step = 0.05;
    double lo0 = -2.0, hi0 = 15.0, lo1 = -2.5, hi1 = 2.5;
    for (int round = 0; round < 4; ++round) {
      for (double a = lo0; a <= hi0 + 1e-12; a += step) {
        for (double b = lo1; b <= hi1 + 1e-12; b += step) {
          const double e = ref::inversion_objective(m, L, t.y, {a, b});
          if (e < best) best = e, xb = {a, b};
        }
      }
      lo0 = xb[0] - 2 * step, hi0 = xb[0] + 2 * step, lo1 = xb[1] - 2 * step, hi1 = xb[1] + 2 * step;
      step /= 10.0;
    }
    std::vector<float> x(2);
    const al::InversionResult r = al::latent_invert(m, t.y, ws, x);
    REQUIRE(r.ok);
    REQUIRE(r.start_frame >= 0);
    const std::vector<double> xs = ref::to_double(fitted_point(r.start_frame));
    const std::vector<double> xa = ref::to_double(x);
    const double travel = std::hypot(xs[0] - xb[0], xs[1] - xb[1]);
    MESSAGE(std::string(t.name) << ": start frame " << r.start_frame << ", " << r.iterations << " iterations, start "
                   << travel << " from the optimum (" << xb[0] << ", " << xb[1] << "), answer ("
                   << xa[0] << ", " << xa[1] << ")");
    CHECK(travel > 0.5);  // the test starts far: half a length scale or more
    // It arrives at the optimum: within 1% of a length scale, at the optimum's objective.
    CHECK(std::hypot(xa[0] - xb[0], xa[1] - xb[1]) < 0.01);
    CHECK(r.objective == doctest::Approx(ref::inversion_objective(m, L, t.y, xa)).epsilon(1e-6));
    CHECK(r.objective <= best + 1e-6 * std::abs(best) + 1e-9);
    // The runtime's analytic gradient led BFGS to a true stationary point of E: the central
    // difference gradient there is a thousandth of the one at the start frame.
    const double g_start = ref::norm(ref::inversion_gradient_fd(m, L, t.y, xs, 1e-5));
    const double g_end = ref::norm(ref::inversion_gradient_fd(m, L, t.y, xa, 1e-5));
    MESSAGE("|dE/dx| at the start " << g_start << ", at the answer " << g_end);
    CHECK(g_start > 1.0);
    CHECK(g_end < 1e-3 * g_start);
    // And its pose matches the target's channels as well as the optimum's does.
    std::vector<float> ya(12), yb(12);
    REQUIRE(al::latent_pose_mean(m, x, ws, ya));
    REQUIRE(al::latent_pose_mean(m, std::vector<float>{float(xb[0]), float(xb[1])}, ws, yb));
    for (int c : m.desc().pose_channels) CHECK(std::abs(ya[size_t(c)] - yb[size_t(c)]) < 2e-3);
  }
}

TEST_CASE("a workspace for a smaller model is refused") {
  auto big = al::LatentModel::create(tiny_desc());
  al::LatentModelDesc sd = tiny_desc();
  sd.x.resize(8);
  sd.clips = {{"a", 0, 4, false}};
  sd.pose_weights.resize(8);
  sd.pose_kinv.assign(16, 0.0);
  sd.velocity_frames = {1};
  sd.velocity_weights.resize(2);
  sd.velocity_kinv = {1.0};
  sd.dynamics_frames = {2};
  sd.dynamics_weights.resize(2);
  sd.dynamics_kinv = {1.0};
  auto small = al::LatentModel::create(sd);
  REQUIRE(big.ok());
  REQUIRE(small.ok());
  al::LatentWorkspace ws(*small);
  CHECK(ws.fits(*small));
  CHECK_FALSE(ws.fits(*big));
  std::vector<float> x = {0.1f, 0.1f}, y(12);
  CHECK_FALSE(al::latent_pose_mean(*big, x, ws, y));
}

TEST_CASE("model rules: sizes, tiling, ranges") {
  CHECK(al::LatentModel::create(tiny_desc()).ok());
  auto d = tiny_desc();
  d.latent_dim = 0;
  CHECK_FALSE(al::LatentModel::create(d).ok());
  d = tiny_desc();
  d.pose_channels = {5, 0};
  CHECK_FALSE(al::LatentModel::create(d).ok());
  d = tiny_desc();
  d.dynamics_frames = {3};  // only one predecessor inside clip b
  d.dynamics_weights.resize(2);
  d.dynamics_kinv = {1.0};
  CHECK_FALSE(al::LatentModel::create(d).ok());
  d = tiny_desc();
  d.dynamics_input = static_cast<al::DynamicsInput>(7);
  CHECK_FALSE(al::LatentModel::create(d).ok());
}
