// Runtime latent module on its own: pose vectors, model rules, and no heap allocation per call.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "anima/latent/model.h"
#include "anima/latent/pose_vector.h"
#include "anima/latent/predict.h"

using namespace anima;
namespace al = anima::latent;

// Counts global allocations so the per-call functions can be shown allocation-free.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpragmas"
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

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
  auto m = al::LatentModel::create(tiny_desc());
  REQUIRE(m.ok());
  al::LatentWorkspace ws(*m);
  std::vector<float> x = {0.3f, 0.2f}, xp = {0.25f, 0.1f}, xd = {0.05f, 0.1f};
  std::vector<float> y(12), y_prev(12, 0.5f), v(13), xn(2), out(2);
  // Results are checked after the loop: the test framework may allocate while checking.
  bool ok = true;
  const long before = g_allocations.load();
  for (int i = 0; i < 10; ++i) {
    ok = al::latent_pose_mean(*m, x, ws, y) && ok;
    ok = al::latent_pose_variance(*m, x, ws) >= 0.0 && ok;
    ok = al::latent_velocity(*m, x, xd, ws, v, -1, true) >= 0.0 && ok;
    ok = al::latent_dynamics(*m, x, xp, ws, xn) >= 0.0 && ok;
    ok = al::latent_pose_conditional(*m, x, xp, y_prev, ws, y) >= 0.0 && ok;
    ok = al::latent_pose_sparse(*m, x, ws, y) >= 0.0 && ok;
    ok = al::latent_invert(*m, y_prev, ws, out).ok && ok;
  }
  const long after = g_allocations.load();
  CHECK(ok);
  CHECK(after == before);
  // Constant channels stay at the mean; modelled ones move.
  CHECK(y[1] == doctest::Approx(0.0f));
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
