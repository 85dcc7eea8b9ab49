// The bake-time clip builders of clip.h: clip_resample, clip_make_sign_continuous,
// clip_extract_root_motion and clip_mirror.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/pose.h"
#include "core_test_util.h"

using namespace anima;
using anima::test::angle;
using anima::test::distance;
using anima::test::make_clip;
using anima::test::make_transform;
using anima::test::reflect_x;

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Turns `total_turn` radians while travelling a curve with a bobbing, pitching and rolling root.
// The root (joint 0) is in world space; yaw(theta) * pitch * roll keeps the root's heading at
// exactly theta, since pitch about X and roll about Z leave the forward axis in the YZ plane.
struct WorldClip {
  Clip clip;
  std::vector<float> theta;  // the heading each frame was built with
};
WorldClip world_clip(const Skeleton& s, int frames, float rate, float total_turn,
                     bool looping = false) {
  anima::test::Rng rng(42);
  std::vector<glm::quat> joint_offset(s.joint_count());
  for (auto& q : joint_offset) q = rng.small_quat(0.6f);
  WorldClip w;
  std::vector<Transform> data;
  for (int f = 0; f < frames; ++f) {
    const float u = static_cast<float>(f) / static_cast<float>(frames - 1);
    const float theta = 0.3f + total_turn * u;
    w.theta.push_back(theta);
    const glm::quat tilt = glm::angleAxis(0.2f * std::sin(5.0f * u), glm::vec3(1, 0, 0)) *
                           glm::angleAxis(0.15f * std::cos(3.0f * u), glm::vec3(0, 0, 1));
    const glm::vec3 pos(1.5f + 2.0f * std::sin(1.7f * u), 1.0f + 0.05f * std::sin(8 * kPi * u),
                        -1.0f + 3.0f * u);
    data.push_back(make_transform(pos, quat_from_yaw(theta) * tilt));
    for (int j = 1; j < s.joint_count(); ++j) {
      const glm::quat wave = glm::angleAxis(0.5f * std::sin(6.0f * u + j), glm::vec3(0, 0, 1));
      data.push_back(
          make_transform(s.rest_pose()[j].translation,
                         glm::normalize(s.rest_pose()[j].rotation * joint_offset[j] * wave)));
    }
  }
  w.clip = make_clip("walk", rate, s.joint_count(), std::move(data), {}, looping);
  return w;
}

// World-space model pose of frame f: the root track's heading frame (when present) times the
// clip's root, then FK.
std::vector<Transform> world_pose(const Skeleton& s, const Clip& clip, int f) {
  std::vector<Transform> local(clip.frame(f).begin(), clip.frame(f).end());
  if (clip.has_root_motion()) {
    const RootSample r = clip.root_track()[f];
    const Transform heading =
        make_transform({r.position.x, 0.0f, r.position.y}, quat_from_yaw(r.yaw));
    local[0] = transform_mul(heading, local[0]);
  }
  std::vector<Transform> model(s.joint_count());
  fk_transforms(s, local, model);
  return model;
}

void check_frames_equal(const Clip& a, const Clip& b) {
  REQUIRE(a.frames().size() == b.frames().size());
  for (size_t i = 0; i < a.frames().size(); ++i) {
    CAPTURE(i);
    CHECK(a.frames()[i].translation == b.frames()[i].translation);
    CHECK(a.frames()[i].rotation == b.frames()[i].rotation);
    CHECK(a.frames()[i].scale == b.frames()[i].scale);
  }
}

// 121 frames at 120 Hz (1 s), a two-joint clip with a root track that walks and turns.
Clip fast_clip(int frames = 121, float rate = 120.0f) {
  std::vector<Transform> data;
  std::vector<RootSample> root;
  for (int f = 0; f < frames; ++f) {
    const float t = f / rate;
    data.push_back(make_transform({0.0f, 1.0f + 0.1f * std::sin(9.0f * t), 0.0f},
                                  glm::angleAxis(1.3f * std::sin(4.0f * t), glm::vec3(1, 0, 0))));
    data.push_back(make_transform({0.1f * t, 0.5f, 0.0f},
                                  glm::angleAxis(3.0f * t, glm::normalize(glm::vec3(1, 2, 3))),
                                  glm::vec3(1.0f + t)));
    root.push_back({{std::sin(t), 1.4f * t}, 2.5f + 1.5f * t});
  }
  return make_clip("fast", rate, 2, std::move(data), std::move(root), true);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// clip_resample

TEST_CASE("clip_resample 120 -> 30 Hz keeps the duration and the poses at common times") {
  const Clip src = fast_clip();
  const Clip dst = clip_resample(src);  // default 30 Hz
  CHECK(dst.name() == "fast");
  CHECK(dst.looping());
  CHECK(dst.sample_rate() == 30.0f);
  CHECK(dst.frame_count() == 31);
  CHECK(dst.duration() == src.duration());
  REQUIRE(dst.has_root_motion());
  for (int i = 0; i < dst.frame_count(); ++i) {
    CAPTURE(i);
    for (int j = 0; j < 2; ++j) {
      CHECK(dst.frame(i)[j].translation == src.frame(4 * i)[j].translation);
      CHECK(dst.frame(i)[j].rotation == src.frame(4 * i)[j].rotation);
      CHECK(dst.frame(i)[j].scale == src.frame(4 * i)[j].scale);
    }
    CHECK(dst.root_track()[i].position == src.root_track()[4 * i].position);
    CHECK(dst.root_track()[i].yaw == src.root_track()[4 * i].yaw);
  }
}

TEST_CASE("clip_resample 30 -> 120 Hz interpolates like clip_sample") {
  const Clip src = clip_resample(fast_clip(), 30.0f);
  const Clip dst = clip_resample(src, 120.0f);
  CHECK(dst.frame_count() == 121);
  CHECK(dst.sample_rate() == 120.0f);
  CHECK(dst.duration() == doctest::Approx(src.duration()).epsilon(1e-6));
  std::vector<Transform> expected(2);
  for (int i = 0; i < dst.frame_count(); ++i) {
    // Sample the non-looping view so the end time does not wrap.
    const float t = i / 120.0f;
    clip_sample(src, std::fmin(t, src.duration() - 1e-6f), expected);
    for (int j = 0; j < 2; ++j) {
      CHECK(distance(dst.frame(i)[j].translation, expected[j].translation) < 1e-5f);
      CHECK(angle(dst.frame(i)[j].rotation, expected[j].rotation) < 1e-4f);
      CHECK(distance(dst.frame(i)[j].scale, expected[j].scale) < 1e-5f);
    }
    const RootSample r = clip_sample_root(src, std::fmin(t, src.duration() - 1e-6f));
    CHECK(distance(dst.root_track()[i].position, r.position) < 1e-5f);
    CHECK(dst.root_track()[i].yaw == doctest::Approx(r.yaw).epsilon(1e-5));
  }
}

TEST_CASE("clip_resample keeps the duration when duration * rate is not whole") {
  const Clip src = fast_clip(92, 120.0f);  // 91 / 120 s: 22.75 frames at 30 Hz
  const Clip dst = clip_resample(src, 30.0f);
  CHECK(dst.frame_count() == 24);
  CHECK(dst.duration() == doctest::Approx(src.duration()).epsilon(1e-6));
  CHECK(dst.sample_rate() == doctest::Approx(23.0f * 120.0f / 91.0f).epsilon(1e-6));
  // The first and last poses survive exactly.
  CHECK(dst.frame(0)[1].rotation == src.frame(0)[1].rotation);
  CHECK(dst.frame(23)[1].rotation == src.frame(91)[1].rotation);
  CHECK(dst.root_track()[23].yaw == src.root_track()[91].yaw);

  // A clip shorter than one output period still keeps both ends.
  const Clip tiny =
      make_clip("tiny", 1000.0f, 1, {make_transform({0, 0, 0}), make_transform({1, 0, 0})});
  const Clip t2 = clip_resample(tiny, 30.0f);
  CHECK(t2.frame_count() == 2);
  CHECK(t2.duration() == doctest::Approx(tiny.duration()));
  CHECK(t2.frame(1)[0].translation.x == 1.0f);
}

TEST_CASE("clip_resample slerps on the short arc and lerps the unwrapped yaw") {
  // Stored signs alternate; the resampled midpoints must still take the short way.
  std::vector<Transform> data;
  std::vector<RootSample> root;
  for (int f = 0; f < 3; ++f) {
    const glm::quat q = quat_from_yaw(0.4f * f);
    data.push_back(make_transform({}, f % 2 ? -q : q));
    root.push_back({{0.0f, 0.0f}, 3.0f + 0.4f * f});  // crosses pi without wrapping
  }
  const Clip src = make_clip("flip", 1.0f, 1, data, root);
  const Clip dst = clip_resample(src, 2.0f);
  REQUIRE(dst.frame_count() == 5);
  for (int i = 0; i < 5; ++i) {
    CHECK(angle(dst.frame(i)[0].rotation, quat_from_yaw(0.2f * i)) < 1e-5f);
    CHECK(dst.root_track()[i].yaw == doctest::Approx(3.0f + 0.2f * i));
  }
}

TEST_CASE("clip_resample handles single frames and bad rates") {
  const Clip one = make_clip("one", 24.0f, 1, {make_transform({1, 2, 3})});
  const Clip r = clip_resample(one, 60.0f);
  CHECK(r.frame_count() == 1);
  CHECK(r.sample_rate() == 60.0f);
  CHECK(r.frame(0)[0].translation == glm::vec3(1, 2, 3));
  for (float bad : {0.0f, -5.0f, 5000.0f, std::nanf("")}) {
    const Clip d = clip_resample(fast_clip(), bad);
    CHECK(d.sample_rate() == Clip::kDefaultSampleRate);
    CHECK(d.frame_count() == 31);
  }
  CHECK(clip_resample(Clip{}).frame_count() == 0);
}

// ---------------------------------------------------------------------------------------------
// clip_make_sign_continuous

TEST_CASE("clip_make_sign_continuous flips signs against the previous frame only") {
  anima::test::Rng rng(5);
  const glm::vec3 axis = glm::normalize(glm::vec3(0.3f, 1.0f, -0.2f));
  std::vector<Transform> data;
  for (int f = 0; f < 80; ++f) {
    for (int j = 0; j < 3; ++j) {
      // Several full turns, each sample stored with a random sign.
      glm::quat q = glm::angleAxis(0.3f * f * (j + 1), axis);
      if (rng.uniform(0, 1) < 0.5f) q = -q;
      data.push_back(make_transform({float(f), float(j), 0.0f}, q));
    }
  }
  const Clip src = make_clip("spin", 30.0f, 3, data);
  const Clip dst = clip_make_sign_continuous(src);
  REQUIRE(dst.frame_count() == 80);
  for (int j = 0; j < 3; ++j) CHECK(dst.frame(0)[j].rotation == src.frame(0)[j].rotation);
  int flips = 0;
  for (int f = 0; f < 80; ++f) {
    for (int j = 0; j < 3; ++j) {
      const glm::quat q = dst.frame(f)[j].rotation;
      CHECK(angle(q, src.frame(f)[j].rotation) < 1e-6f);  // same rotation
      CHECK(dst.frame(f)[j].translation == src.frame(f)[j].translation);
      if (q != src.frame(f)[j].rotation) ++flips;
      if (f > 0) CHECK(glm::dot(q, dst.frame(f - 1)[j].rotation) >= 0.0f);
    }
  }
  CHECK(flips > 20);  // the input really was discontinuous
  // Idempotent.
  check_frames_equal(clip_make_sign_continuous(dst), dst);
}

// ---------------------------------------------------------------------------------------------
// clip_extract_root_motion

TEST_CASE("clip_extract_root_motion moves travel and heading into the track, losslessly") {
  const Skeleton s = anima::test::symmetric_skeleton();
  const WorldClip w = world_clip(s, 61, 30.0f, 7.0f);  // more than a full turn
  const Clip out = clip_extract_root_motion(w.clip);
  REQUIRE(out.has_root_motion());
  CHECK(out.name() == "walk");
  CHECK(out.sample_rate() == 30.0f);
  CHECK(out.frame_count() == 61);
  for (int f = 0; f < out.frame_count(); ++f) {
    CAPTURE(f);
    const Transform& src_root = w.clip.frame(f)[0];
    const Transform& root = out.frame(f)[0];
    const RootSample& r = out.root_track()[f];
    // Track: ground position and unwrapped heading.
    CHECK(r.position.x == src_root.translation.x);
    CHECK(r.position.y == src_root.translation.z);
    CHECK(r.yaw == doctest::Approx(w.theta[f]).epsilon(1e-5));
    if (f > 0) CHECK(std::fabs(r.yaw - out.root_track()[f - 1].yaw) < kPi);
    // Root in the heading frame: height only, no heading left, tilt kept.
    CHECK(root.translation == glm::vec3(0.0f, src_root.translation.y, 0.0f));
    CHECK(std::fabs(quat_heading(root.rotation)) < 1e-5f);
    CHECK(angle(quat_from_yaw(r.yaw) * root.rotation, src_root.rotation) < 1e-5f);
    // Every other joint is untouched.
    for (int j = 1; j < s.joint_count(); ++j) {
      CHECK(out.frame(f)[j].translation == w.clip.frame(f)[j].translation);
      CHECK(out.frame(f)[j].rotation == w.clip.frame(f)[j].rotation);
    }
    // FK of (heading frame * root-local pose) reproduces the original world pose.
    const auto a = world_pose(s, w.clip, f);
    const auto b = world_pose(s, out, f);
    for (int j = 0; j < s.joint_count(); ++j) {
      CHECK(distance(a[j].translation, b[j].translation) < 1e-5f);
      CHECK(angle(a[j].rotation, b[j].rotation) < 1e-5f);
    }
  }
  // The track turned the full 7 rad, which the controller sees as the clip's root delta.
  const RootDelta d = clip_root_delta(out, 0.0f, out.duration());
  CHECK(d.yaw == doctest::Approx(7.0f).epsilon(1e-5));
}

TEST_CASE("clip_extract_root_motion leaves a clip with root motion unchanged") {
  const Skeleton s = anima::test::symmetric_skeleton();
  const Clip once = clip_extract_root_motion(world_clip(s, 20, 30.0f, 1.0f).clip);
  const Clip twice = clip_extract_root_motion(once);
  check_frames_equal(once, twice);
  REQUIRE(twice.root_track().size() == once.root_track().size());
  for (size_t i = 0; i < once.root_track().size(); ++i) {
    CHECK(twice.root_track()[i].position == once.root_track()[i].position);
    CHECK(twice.root_track()[i].yaw == once.root_track()[i].yaw);
  }
}

TEST_CASE("clip_extract_root_motion keeps the last heading while the root faces straight up") {
  const glm::quat up = quat_from_yaw(1.0f) * glm::angleAxis(-kPi / 2, glm::vec3(1, 0, 0));
  REQUIRE(std::fabs((up * glm::vec3(0, 0, 1)).y - 1.0f) < 1e-6f);
  const Clip src =
      make_clip("flip", 30.0f, 1,
                {make_transform({1, 1, 1}, quat_from_yaw(1.0f)), make_transform({2, 1, 1}, up),
                 make_transform({3, 1, 1}, quat_from_yaw(1.2f))});
  const Clip out = clip_extract_root_motion(src);
  CHECK(out.root_track()[1].yaw == doctest::Approx(1.0f));
  CHECK(out.root_track()[2].yaw == doctest::Approx(1.2f));
  for (int f = 0; f < 3; ++f) {
    const RootSample r = out.root_track()[f];
    const Transform h = make_transform({r.position.x, 0, r.position.y}, quat_from_yaw(r.yaw));
    const Transform back = transform_mul(h, out.frame(f)[0]);
    CHECK(distance(back.translation, src.frame(f)[0].translation) < 1e-6f);
    CHECK(angle(back.rotation, src.frame(f)[0].rotation) < 1e-5f);
  }
}

TEST_CASE("Extracted root motion keeps a looping clip's cycles accumulating") {
  // A world-space loop that walks 1 m forward (+Z) per cycle: after extraction the local poses
  // of the first and last frame agree, and time 3 * duration is 3 m along.
  const Skeleton s = anima::test::symmetric_skeleton();
  std::vector<Transform> data;
  for (int f = 0; f <= 30; ++f) {
    const float u = f / 30.0f;
    const float sway = 0.1f * std::sin(2 * kPi * u);
    data.push_back(make_transform({sway, 1.0f, u}, quat_from_yaw(0.5f * sway)));
    for (int j = 1; j < s.joint_count(); ++j) data.push_back(s.rest_pose()[j]);
  }
  const Clip out =
      clip_extract_root_motion(make_clip("loop", 30.0f, s.joint_count(), data, {}, true));
  CHECK(angle(out.frame(0)[0].rotation, out.frame(30)[0].rotation) < 1e-6f);
  CHECK(distance(out.frame(0)[0].translation, out.frame(30)[0].translation) < 1e-6f);
  const RootSample r = clip_sample_root(out, 3.0f * out.duration());
  CHECK(distance(r.position, {0.0f, 3.0f}) < 1e-5f);
  CHECK(std::fabs(r.yaw) < 1e-6f);
}

// ---------------------------------------------------------------------------------------------
// clip_mirror

TEST_CASE("clip_mirror twice gives the original") {
  const Skeleton s = anima::test::symmetric_skeleton();
  const Clip src = clip_extract_root_motion(world_clip(s, 25, 30.0f, 2.0f, true).clip);
  const Clip once = clip_mirror(src, s, "walk_mirrored");
  CHECK(once.name() == "walk_mirrored");
  CHECK(once.looping());
  const Clip twice = clip_mirror(once, s, "walk");
  check_frames_equal(src, twice);
  for (int f = 0; f < src.frame_count(); ++f) {
    CHECK(twice.root_track()[f].position == src.root_track()[f].position);
    CHECK(twice.root_track()[f].yaw == src.root_track()[f].yaw);
  }
}

TEST_CASE("clip_mirror reflects model-space joints across YZ and swaps left and right") {
  const Skeleton s = anima::test::symmetric_skeleton();
  const auto mirror = s.mirror();
  const WorldClip w = world_clip(s, 12, 30.0f, 1.5f);
  for (bool extracted : {false, true}) {
    CAPTURE(extracted);
    const Clip src = extracted ? clip_extract_root_motion(w.clip) : w.clip;
    const Clip dst = clip_mirror(src, s, "m");
    REQUIRE(dst.has_root_motion() == extracted);
    for (int f = 0; f < src.frame_count(); ++f) {
      const auto a = world_pose(s, src, f);
      const auto b = world_pose(s, dst, f);
      for (int j = 0; j < s.joint_count(); ++j) {
        CAPTURE(j);
        CHECK(distance(b[mirror[j]].translation, reflect_x(a[j].translation)) < 1e-5f);
        CHECK(angle(b[mirror[j]].rotation, reflect_x(a[j].rotation)) < 1e-5f);
      }
      // The swap is real: the left hand of the mirror is where the reflected right hand was.
      const int left_hand = s.find("LeftHand"), right_hand = s.find("RightHand");
      CHECK(distance(b[left_hand].translation, reflect_x(a[right_hand].translation)) < 1e-5f);
      CHECK(distance(b[left_hand].translation, reflect_x(a[left_hand].translation)) > 1e-2f);
    }
  }
}

TEST_CASE("clip_mirror of a symmetric rest pose is the rest pose") {
  const Skeleton s = anima::test::symmetric_skeleton();
  const Clip rest = clip_from_rest_pose(s, "rest", 2, 30.0f);
  const Clip m = clip_mirror(rest, s, "rest");
  for (int j = 0; j < s.joint_count(); ++j) {
    CHECK(distance(m.frame(1)[j].translation, rest.frame(1)[j].translation) < 1e-7f);
    CHECK(angle(m.frame(1)[j].rotation, rest.frame(1)[j].rotation) < 1e-6f);
  }
}

TEST_CASE("clip_mirror turns a left turn into a right turn") {
  const Skeleton s = anima::test::symmetric_skeleton();
  const Clip src = clip_extract_root_motion(world_clip(s, 31, 30.0f, 1.2f).clip);
  const Clip dst = clip_mirror(src, s, "m");
  for (int f = 0; f < src.frame_count(); ++f) {
    CHECK(dst.root_track()[f].position.x == -src.root_track()[f].position.x);
    CHECK(dst.root_track()[f].position.y == src.root_track()[f].position.y);
    CHECK(dst.root_track()[f].yaw == -src.root_track()[f].yaw);
  }
  const RootDelta a = clip_root_delta(src, 0.1f, 0.9f);
  const RootDelta b = clip_root_delta(dst, 0.1f, 0.9f);
  CHECK(a.yaw > 0.5f);
  CHECK(b.yaw == doctest::Approx(-a.yaw).epsilon(1e-5));
  CHECK(b.translation.x == doctest::Approx(-a.translation.x).epsilon(1e-5));
  CHECK(b.translation.y == doctest::Approx(a.translation.y).epsilon(1e-5));
}

TEST_CASE("Mirroring commutes with root-motion extraction") {
  const Skeleton s = anima::test::symmetric_skeleton();
  const Clip world = world_clip(s, 40, 30.0f, 5.0f).clip;
  const Clip a = clip_extract_root_motion(clip_mirror(world, s, "m"));
  const Clip b = clip_mirror(clip_extract_root_motion(world), s, "m");
  for (int f = 0; f < world.frame_count(); ++f) {
    CHECK(distance(a.root_track()[f].position, b.root_track()[f].position) < 1e-6f);
    CHECK(a.root_track()[f].yaw == doctest::Approx(b.root_track()[f].yaw).epsilon(1e-5));
    CHECK(distance(a.frame(f)[0].translation, b.frame(f)[0].translation) < 1e-6f);
    CHECK(angle(a.frame(f)[0].rotation, b.frame(f)[0].rotation) < 1e-5f);
  }
}

TEST_CASE("clip_mirror with a skeleton of another size reflects joints in place") {
  const Skeleton s = anima::test::symmetric_skeleton();
  const glm::quat q = glm::angleAxis(0.7f, glm::normalize(glm::vec3(1, 2, 3)));
  const Clip src =
      make_clip("two", 30.0f, 2, {make_transform({1, 2, 3}, q), make_transform({4, 5, 6})});
  const Clip dst = clip_mirror(src, s, "m");
  CHECK(dst.frame(0)[0].translation == glm::vec3(-1, 2, 3));
  CHECK(dst.frame(0)[0].rotation == reflect_x(q));
  CHECK(dst.frame(0)[1].translation == glm::vec3(-4, 5, 6));
}
