// Latent dataset: pose/velocity vectors, clip boundaries, mirroring, sign continuity.
#include <doctest/doctest.h>

#include <cmath>

#include "anima/bake/latent/dataset.h"
#include "anima/latent/pose_vector.h"
#include "latent_fixtures.h"

using namespace anima;
using namespace anima::bake::latent;

TEST_CASE("dataset holds one velocity row per frame pair inside each clip") {
  const Skeleton s = test::latent_test_skeleton();
  const std::vector<Clip> clips = {test::latent_test_clip(s, "a", 20, 0.0f),
                                   test::latent_test_clip(s, "b", 15, 1.0f, 2.0f, 0.6f)};
  auto d = build_dataset(s, clips);
  REQUIRE(d.ok());
  CHECK(d->frame_count == 35);
  CHECK(d->pose_dim == latent::pose_vector_size(6));
  CHECK(d->velocity_dim == latent::velocity_vector_size(6));
  CHECK(d->velocity.size() == size_t((35 - 2) * d->velocity_dim));
  REQUIRE(d->clips.size() == 2);
  CHECK(d->clips[1].start == 20);
  CHECK(d->clips[1].count == 15);
  // Root motion lands in the velocity rows: clip a walks 1.2 m/s straight, clip b 2 m/s while
  // turning at 0.6 rad/s (velocity in the heading frame of the earlier frame).
  const int vd = d->velocity_dim;
  for (int r = 0; r < 19; ++r) {
    CHECK(d->velocity[size_t(r * vd + latent::kVelocityLocalZ)] == doctest::Approx(1.2).epsilon(1e-3));
    CHECK(std::abs(d->velocity[size_t(r * vd + latent::kVelocityLocalX)]) < 1e-3);
    CHECK(std::abs(d->velocity[size_t(r * vd + latent::kVelocityYawRate)]) < 1e-3);
  }
  for (int r = 19; r < 33; ++r) {
    CHECK(d->velocity[size_t(r * vd + latent::kVelocityLocalZ)] == doctest::Approx(2.0).epsilon(1e-3));
    CHECK(d->velocity[size_t(r * vd + latent::kVelocityYawRate)] == doctest::Approx(0.6).epsilon(1e-3));
  }
  // Root height is channel 0 and bobs around 1 m; yaw never reaches Y (tilt is small).
  for (int f = 0; f < 35; ++f) {
    CHECK(d->pose[size_t(f * d->pose_dim)] == doctest::Approx(1.0).epsilon(0.05));
    CHECK(std::abs(d->pose[size_t(f * d->pose_dim + 2)]) < 0.05);  // root tilt y component
  }
}

TEST_CASE("mirroring adds a copy per clip with the turn reversed") {
  const Skeleton s = test::latent_test_skeleton();
  const std::vector<Clip> clips = {test::latent_test_clip(s, "turn", 12, 0.0f, 1.0f, 0.5f)};
  DatasetOptions o;
  o.mirror = true;
  auto d = build_dataset(s, clips, o);
  REQUIRE(d.ok());
  REQUIRE(d->clips.size() == 2);
  CHECK(d->clips[1].mirrored);
  CHECK(d->clips[1].name == "turn~mirror");
  const int vd = d->velocity_dim;
  const int rows_per_clip = 11;
  CHECK(d->velocity[size_t(latent::kVelocityYawRate)] == doctest::Approx(0.5).epsilon(1e-3));
  CHECK(d->velocity[size_t(rows_per_clip * vd + latent::kVelocityYawRate)] ==
        doctest::Approx(-0.5).epsilon(1e-3));
}

TEST_CASE("quaternions are sign-continuous within a clip and on the rest hemisphere") {
  const Skeleton s = test::latent_test_skeleton();
  Clip c = test::latent_test_clip(s, "flip", 10, 0.0f);
  // Negate joint 2's quaternion on odd frames: the same rotations, alternating signs.
  std::vector<Transform> frames(c.frames().begin(), c.frames().end());
  for (int f = 1; f < 10; f += 2) frames[size_t(f * 6 + 2)].rotation *= -1.0f;
  auto flipped = Clip::create("flip", 30.0f, 6, frames);
  REQUIRE(flipped.ok());
  auto d = build_dataset(s, std::vector<Clip>{*flipped});
  REQUIRE(d.ok());
  const int at = 1 + 4 * 2 + 3;  // joint 2's w
  for (int f = 0; f < 10; ++f) CHECK(d->pose[size_t(f * d->pose_dim + at)] > 0.9);
}

TEST_CASE("dataset rejects bad input with a message") {
  const Skeleton s = test::latent_test_skeleton();
  CHECK_FALSE(build_dataset(s, std::vector<Clip>{}).ok());
  DatasetOptions o;
  o.max_frames = 10;
  auto d = build_dataset(s, std::vector<Clip>{test::latent_test_clip(s, "long", 20, 0.0f)}, o);
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().message.find("max_frames") != std::string::npos);
  const Skeleton small = std::move(Skeleton::create({"a", "b"}, {-1, 0}, std::vector<Transform>(2)).value());
  CHECK_FALSE(build_dataset(small, std::vector<Clip>{test::latent_test_clip(s, "x", 5, 0.0f)}).ok());
}
