// Clip construction, pose sampling and root-motion sampling (clip.h). The bake-time builders
// (resample, sign continuity, root extraction, mirroring) are in clip_ops_test.cpp.
#include "anima/core/clip.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "core_test_util.h"
#include "../../test_util.h"

using namespace anima;
using anima::test::angle;
using anima::test::distance;
using anima::test::make_clip;
using anima::test::make_transform;

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string create_error(float rate, int joints, std::vector<Transform> frames,
                         std::vector<RootSample> root = {}) {
  Result<Clip> c = Clip::create("walk", rate, joints, std::move(frames), std::move(root));
  return c.ok() ? std::string() : c.error().message;
}

// Two joints, 5 frames at 10 Hz; joint 0 translates along x and yaws, joint 1 pitches.
Clip two_joint_clip(bool looping) {
  std::vector<Transform> frames;
  for (int f = 0; f < 5; ++f) {
    const int g = looping && f == 4 ? 0 : f;  // a loop's last frame repeats the first
    frames.push_back(make_transform({0.1f * g, 1.0f, 0.0f}, quat_from_yaw(0.2f * g)));
    frames.push_back(make_transform({0.0f, 0.5f, 0.0f},
                                    glm::angleAxis(0.3f * g, glm::vec3(1, 0, 0)),
                                    glm::vec3(1.0f + 0.1f * g)));
  }
  return make_clip("two", 10.0f, 2, std::move(frames), {}, looping);
}

// A clip with only a root track (one joint at rest), rate 30 Hz, samples from `track`.
Clip root_clip(std::vector<RootSample> track, bool looping, float rate = 30.0f) {
  std::vector<Transform> frames(track.size(), Transform::identity());
  return make_clip("root", rate, 1, std::move(frames), std::move(track), looping);
}

// 31 samples over 1 s: travel `d` (world) and turn `dyaw` along a gentle curve, starting from
// `start`. The in-between samples wiggle sideways so interpolation inside a cycle matters.
std::vector<RootSample> curved_track(RootSample start, glm::vec2 d, float dyaw) {
  std::vector<RootSample> t(31);
  for (int f = 0; f <= 30; ++f) {
    const float u = f / 30.0f;
    const float wiggle = 0.1f * std::sin(2.0f * kPi * u);
    t[f].position = start.position + u * d + glm::vec2(wiggle, -0.5f * wiggle);
    t[f].yaw = start.yaw + u * dyaw + 0.05f * std::sin(2.0f * kPi * u);
  }
  return t;
}

// Ground rigid motion in double, for reference integration.
struct Frame2 {
  glm::dvec2 p{0.0};
  double yaw = 0.0;
};
glm::dvec2 rot(glm::dvec2 v, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * v.x + s * v.y, -s * v.x + c * v.y};
}
// What a character controller does: each cycle, step by the loop's displacement expressed in the
// heading frame it has reached.
Frame2 integrate_cycles(std::span<const RootSample> track, long cycles, double phase_frame) {
  const RootSample& a = track.front();
  const RootSample& b = track.back();
  const glm::dvec2 step_local = rot(glm::dvec2(b.position) - glm::dvec2(a.position), -a.yaw);
  const double step_yaw = double(b.yaw) - a.yaw;
  Frame2 h{glm::dvec2(a.position), a.yaw};
  for (long i = 0; i < cycles; ++i) {
    h.p += rot(step_local, h.yaw);
    h.yaw += step_yaw;
  }
  for (long i = 0; i > cycles; --i) {
    h.yaw -= step_yaw;
    h.p -= rot(step_local, h.yaw);
  }
  // The in-cycle part: interpolated sample relative to the first one, in the first one's frame.
  const int f0 = static_cast<int>(phase_frame);
  const int f1 = std::min<int>(f0 + 1, static_cast<int>(track.size()) - 1);
  const double w = phase_frame - f0;
  const glm::dvec2 pos =
      glm::mix(glm::dvec2(track[f0].position), glm::dvec2(track[f1].position), w);
  const double yaw = track[f0].yaw + (double(track[f1].yaw) - track[f0].yaw) * w;
  const glm::dvec2 rel_local = rot(pos - glm::dvec2(a.position), -a.yaw);
  Frame2 out;
  out.p = h.p + rot(rel_local, h.yaw);
  out.yaw = h.yaw + (yaw - a.yaw);
  return out;
}

}  // namespace

TEST_CASE("Clip::create rejects each broken rule") {
  const std::vector<Transform> one(2, Transform::identity());
  CHECK(contains(create_error(0.0f, 2, one), "clip 'walk': sample rate 0"));
  CHECK(contains(create_error(-30.0f, 2, one), "outside (0, 1000]"));
  CHECK(contains(create_error(1000.5f, 2, one), "outside (0, 1000]"));
  CHECK(contains(create_error(std::numeric_limits<float>::quiet_NaN(), 2, one), "sample rate"));
  CHECK(contains(create_error(30.0f, 0, one), "joint count 0 is outside [1, 1024]"));
  CHECK(contains(create_error(30.0f, 1025, one), "joint count 1025"));
  CHECK(contains(create_error(30.0f, 2, {}), "0 transforms is not a whole number of frames"));
  CHECK(contains(create_error(30.0f, 2, std::vector<Transform>(3)), "3 transforms"));

  std::vector<Transform> bad(4, Transform::identity());
  bad[3].translation.y = std::numeric_limits<float>::infinity();
  CHECK(contains(create_error(30.0f, 2, bad), "frame 1 joint 1 has a non-finite value"));
  bad = std::vector<Transform>(4, Transform::identity());
  bad[2].scale.z = std::numeric_limits<float>::quiet_NaN();
  CHECK(contains(create_error(30.0f, 2, bad), "frame 1 joint 0"));
  bad = std::vector<Transform>(4, Transform::identity());
  bad[1].rotation = glm::quat(0.9f, 0, 0, 0);
  CHECK(contains(create_error(30.0f, 2, bad),
                 "frame 0 joint 1 has a non-finite value or a non-unit"));

  CHECK(contains(create_error(30.0f, 2, one, std::vector<RootSample>(2)),
                 "root track has 2 samples for 1 frames"));
  std::vector<RootSample> root(1);
  root[0].yaw = std::numeric_limits<float>::infinity();
  CHECK(contains(create_error(30.0f, 2, one, root), "root track has a non-finite sample"));
  root[0].yaw = 0.0f;
  root[0].position.y = std::numeric_limits<float>::quiet_NaN();
  CHECK(contains(create_error(30.0f, 2, one, root), "root track has a non-finite sample"));
}

TEST_CASE("Clip::create renormalizes nearly unit rotations and reports its shape") {
  std::vector<Transform> frames(6, Transform::identity());
  frames[4].rotation = glm::quat(1.0008f, 0, 0, 0);
  Result<Clip> c = Clip::create("c", 30.0f, 2, frames, {}, true);
  REQUIRE(c.ok());
  CHECK(glm::length(c->frames()[4].rotation) == doctest::Approx(1.0f).epsilon(1e-6));
  CHECK(c->frame_count() == 3);
  CHECK(c->joint_count() == 2);
  CHECK(c->duration() == doctest::Approx(2.0f / 30.0f));
  CHECK(c->looping());
  CHECK_FALSE(c->has_root_motion());
  CHECK(c->frame(2).size() == 2);
  CHECK(c->frame(2).data() == c->frames().data() + 4);
}

TEST_CASE("clip_sample is exact at frames, slerps on the short arc and clamps") {
  const Clip clip = two_joint_clip(false);
  std::vector<Transform> out(2);
  for (int f = 0; f < 5; ++f) {
    clip_sample(clip, f / 10.0f, out);
    for (int j = 0; j < 2; ++j) {
      CHECK(distance(out[j].translation, clip.frame(f)[j].translation) < 1e-6f);
      CHECK(angle(out[j].rotation, clip.frame(f)[j].rotation) < 1e-5f);
      CHECK(distance(out[j].scale, clip.frame(f)[j].scale) < 1e-6f);
    }
  }
  clip_sample(clip, 0.125f, out);  // a quarter of the way from frame 1 to frame 2
  CHECK(distance(out[0].translation, {0.125f, 1.0f, 0.0f}) < 1e-6f);
  CHECK(angle(out[0].rotation, quat_from_yaw(0.25f)) < 1e-5f);
  CHECK(angle(out[1].rotation, glm::angleAxis(0.375f, glm::vec3(1, 0, 0))) < 1e-5f);
  CHECK(distance(out[1].scale, glm::vec3(1.125f)) < 1e-6f);

  // Before the start and after the end: the end poses.
  for (float t : {-5.0f, -0.01f, -std::numeric_limits<float>::infinity(),
                  std::numeric_limits<float>::quiet_NaN()}) {
    clip_sample(clip, t, out);
    CHECK(distance(out[0].translation, clip.frame(0)[0].translation) < 1e-7f);
  }
  for (float t : {0.41f, 7.0f, 1e30f}) {
    clip_sample(clip, t, out);
    CHECK(distance(out[0].translation, clip.frame(4)[0].translation) < 1e-7f);
    CHECK(angle(out[1].rotation, clip.frame(4)[1].rotation) < 1e-6f);
  }
}

TEST_CASE("clip_sample takes the shortest arc when stored signs disagree") {
  std::vector<Transform> frames = {make_transform({}, quat_from_yaw(0.1f)),
                                   make_transform({}, -quat_from_yaw(0.9f))};
  const Clip clip = make_clip("flip", 1.0f, 1, frames);
  std::vector<Transform> out(1);
  clip_sample(clip, 0.5f, out);
  CHECK(angle(out[0].rotation, quat_from_yaw(0.5f)) < 1e-5f);
  CHECK(glm::length(out[0].rotation) == doctest::Approx(1.0f).epsilon(1e-6));
  // The long way round would pass through yaw 0.5 + pi.
  CHECK(angle(out[0].rotation, quat_from_yaw(0.5f + kPi)) > 3.0f);
}

TEST_CASE("clip_sample wraps a looping clip") {
  const Clip clip = two_joint_clip(true);
  REQUIRE(clip.duration() == doctest::Approx(0.4f));
  std::vector<Transform> a(2), b(2);
  for (float t : {0.0f, 0.05f, 0.17f, 0.33f, 0.39f}) {
    clip_sample(clip, t, a);
    for (int k : {1, 2, 5, -1, -3}) {
      clip_sample(clip, t + k * clip.duration(), b);
      for (int j = 0; j < 2; ++j) {
        CHECK(distance(a[j].translation, b[j].translation) < 1e-5f);
        CHECK(angle(a[j].rotation, b[j].rotation) < 1e-4f);
      }
    }
  }
  // Just before the end it approaches the last frame, which equals the first: continuous wrap.
  clip_sample(clip, clip.duration() - 1e-4f, a);
  clip_sample(clip, clip.duration() + 1e-4f, b);
  CHECK(distance(a[0].translation, b[0].translation) < 1e-3f);
  // A non-looping clip does not wrap.
  const Clip once = two_joint_clip(false);
  clip_sample(once, 0.45f, a);
  CHECK(distance(a[0].translation, once.frame(4)[0].translation) < 1e-7f);
}

TEST_CASE("clip_sample_root and clip_root_delta are zero without a root track") {
  const Clip clip = two_joint_clip(false);
  const RootSample r = clip_sample_root(clip, 0.2f);
  CHECK(r.position == glm::vec2(0.0f));
  CHECK(r.yaw == 0.0f);
  const RootDelta d = clip_root_delta(clip, 0.0f, 0.4f);
  CHECK(d.translation == glm::vec2(0.0f));
  CHECK(d.yaw == 0.0f);
}

TEST_CASE("clip_root_delta is expressed in the heading-local frame at t0") {
  // Heading-local to world: x' = c*x + s*z, z' = -s*x + c*z. A character facing world +X
  // (yaw +pi/2) that walks along world +X moves straight forward (+Z local).
  auto straight = [](float yaw, glm::vec2 world_velocity) {
    std::vector<RootSample> track(31);
    for (int f = 0; f <= 30; ++f) {
      track[f].position = glm::vec2(3.0f, -2.0f) + world_velocity * (f / 30.0f);
      track[f].yaw = yaw;
    }
    return root_clip(track, false);
  };
  SUBCASE("facing +Z, walking +Z") {
    const RootDelta d = clip_root_delta(straight(0.0f, {0.0f, 1.5f}), 0.2f, 0.6f);
    CHECK(distance(d.translation, {0.0f, 0.6f}) < 1e-5f);
    CHECK(d.yaw == 0.0f);
  }
  SUBCASE("facing +X, walking +X: forward") {
    const RootDelta d = clip_root_delta(straight(kPi / 2, {1.5f, 0.0f}), 0.2f, 0.6f);
    CHECK(distance(d.translation, {0.0f, 0.6f}) < 1e-5f);
  }
  SUBCASE("facing +Z, walking +X: sidestep to the character's left (+X local)") {
    const RootDelta d = clip_root_delta(straight(0.0f, {1.0f, 0.0f}), 0.0f, 1.0f);
    CHECK(distance(d.translation, {1.0f, 0.0f}) < 1e-5f);
  }
  SUBCASE("facing +X, walking -Z: local +X is world -Z") {
    const RootDelta d = clip_root_delta(straight(kPi / 2, {0.0f, -1.0f}), 0.0f, 1.0f);
    CHECK(distance(d.translation, {1.0f, 0.0f}) < 1e-5f);
  }
  SUBCASE("facing -Z (yaw pi), walking -Z: forward") {
    const RootDelta d = clip_root_delta(straight(kPi, {0.0f, -2.0f}), 0.0f, 0.5f);
    CHECK(distance(d.translation, {0.0f, 1.0f}) < 1e-5f);
  }
  SUBCASE("backwards in time gives the reverse step") {
    const RootDelta d = clip_root_delta(straight(kPi / 2, {1.5f, 0.0f}), 0.6f, 0.2f);
    CHECK(distance(d.translation, {0.0f, -0.6f}) < 1e-5f);
  }
  SUBCASE("turning in place") {
    std::vector<RootSample> track(31);
    for (int f = 0; f <= 30; ++f) track[f].yaw = 3.0f + f / 30.0f;  // crosses pi unwrapped
    const RootDelta d = clip_root_delta(root_clip(track, false), 0.0f, 1.0f);
    CHECK(d.yaw == doctest::Approx(1.0f).epsilon(1e-5));
    CHECK(glm::length(d.translation) < 1e-6f);
  }
}

TEST_CASE("clip_sample_root interpolates position and unwrapped yaw between samples") {
  std::vector<RootSample> track = {{{0.0f, 0.0f}, 3.0f}, {{1.0f, 2.0f}, 3.5f}};
  const Clip clip = root_clip(track, false, 1.0f);
  const RootSample r = clip_sample_root(clip, 0.25f);
  CHECK(distance(r.position, {0.25f, 0.5f}) < 1e-6f);
  CHECK(r.yaw == doctest::Approx(3.125f));
  CHECK(clip_sample_root(clip, 5.0f).yaw == doctest::Approx(3.5f));
  CHECK(clip_sample_root(clip, -5.0f).yaw == doctest::Approx(3.0f));
}

TEST_CASE("A looping root track accumulates whole cycles like repeated integration") {
  struct Case {
    const char* name;
    RootSample start;
    glm::vec2 d;
    float dyaw;
  };
  const Case cases[] = {
      {"straight", {{1.0f, 2.0f}, 0.3f}, {0.0f, 1.2f}, 0.0f},
      {"gentle turn", {{1.0f, 2.0f}, 0.3f}, {0.4f, 0.9f}, 0.5f},
      {"sharp turn right", {{-3.0f, 0.5f}, -2.0f}, {-0.7f, 0.2f}, -2.5f},
      {"full spin per loop", {{0.0f, 0.0f}, 0.0f}, {0.3f, 0.0f}, 2.0f * kPi},
      {"tiny turn", {{5.0f, -1.0f}, 1.0f}, {0.5f, 0.5f}, 1e-6f},
  };
  const long cycle_counts[] = {1, 2, 3, 7, 50, 1000, 20000, -1, -2, -5, -1000};
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const Clip clip = root_clip(curved_track(c.start, c.d, c.dyaw), true);
    REQUIRE(clip.duration() == 1.0f);
    for (long k : cycle_counts) {
      for (float phase : {0.0f, 0.25f, 0.5f, 0.8125f}) {
        CAPTURE(k);
        CAPTURE(phase);
        const Frame2 ref = integrate_cycles(clip.root_track(), k, phase * 30.0);
        const RootSample r = clip_sample_root(clip, static_cast<float>(k) + phase);
        // Float storage of positions and yaws far from the origin sets the tolerance.
        const double pos_tol = 2e-4 + 2e-6 * glm::length(ref.p);
        const double yaw_tol = 1e-5 + 2e-7 * std::fabs(ref.yaw);
        CHECK(glm::length(glm::dvec2(r.position) - ref.p) < pos_tol);
        CHECK(std::fabs(r.yaw - ref.yaw) < yaw_tol);
      }
    }
    // Continuous across a wrap: the last sample of cycle k meets the first of cycle k + 1.
    for (int k : {1, 2, 9, -4}) {
      const RootSample before = clip_sample_root(clip, k - 1e-4f);
      const RootSample after = clip_sample_root(clip, k + 1e-4f);
      CHECK(distance(before.position, after.position) < 2e-3f);
      CHECK(std::fabs(before.yaw - after.yaw) < 2e-3f);
    }
  }
}

TEST_CASE("clip_root_delta across loop cycles depends only on the phase") {
  const float dyaw = 0.4f;
  const Clip clip = root_clip(curved_track({{2.0f, 1.0f}, 0.7f}, {0.3f, 1.0f}, dyaw), true);
  for (float phase : {0.0f, 0.25f, 0.5f}) {
    CAPTURE(phase);
    // One whole cycle from a given phase: the same local step and the loop's turn, in any cycle.
    const RootDelta base = clip_root_delta(clip, phase, phase + 1.0f);
    CHECK(base.yaw == doctest::Approx(dyaw).epsilon(1e-5));
    for (float k : {3.0f, 100.0f, -8.0f}) {
      const RootDelta d = clip_root_delta(clip, k + phase, k + phase + 1.0f);
      CHECK(distance(d.translation, base.translation) < 1e-4f);
      CHECK(d.yaw == doctest::Approx(base.yaw).epsilon(1e-4));
      // And a short step inside a cycle repeats too.
      const RootDelta s0 = clip_root_delta(clip, phase, phase + 0.1f);
      const RootDelta s1 = clip_root_delta(clip, k + phase, k + phase + 0.1f);
      CHECK(distance(s0.translation, s1.translation) < 1e-4f);
      CHECK(s1.yaw == doctest::Approx(s0.yaw).epsilon(1e-3));
    }
  }
  // From phase 0 the step is the loop's own displacement, in the first sample's heading frame.
  const RootSample a = clip.root_track().front(), b = clip.root_track().back();
  const glm::vec2 d = b.position - a.position;
  const float c = std::cos(a.yaw), s = std::sin(a.yaw);
  const RootDelta one = clip_root_delta(clip, 0.0f, 1.0f);
  CHECK(distance(one.translation, {c * d.x - s * d.y, s * d.x + c * d.y}) < 1e-5f);
}

TEST_CASE("clip_sample_root stays finite and well-defined for hostile times") {
  const Clip clip = root_clip(curved_track({{2.0f, 1.0f}, 0.7f}, {0.3f, 1.0f}, 0.4f), true);
  const float inf = std::numeric_limits<float>::infinity();
  for (float t :
       {1e30f, -1e30f, std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(), inf,
        -inf, std::numeric_limits<float>::quiet_NaN()}) {
    const RootSample r = clip_sample_root(clip, t);
    CHECK(std::isfinite(r.position.x));
    CHECK(std::isfinite(r.position.y));
    CHECK(std::isfinite(r.yaw));
    std::vector<Transform> out(1);
    clip_sample(clip, t, out);
    CHECK(std::isfinite(out[0].translation.x));
  }
  // Non-finite time reads as time 0.
  const RootSample r = clip_sample_root(clip, std::numeric_limits<float>::quiet_NaN());
  CHECK(distance(r.position, clip.root_track()[0].position) < 1e-7f);
}

TEST_CASE("clip_from_rest_pose repeats the rest pose") {
  const Skeleton s = anima::test::symmetric_skeleton();
  const Clip c = clip_from_rest_pose(s, "rest", 4, 60.0f);
  CHECK(c.name() == "rest");
  CHECK(c.frame_count() == 4);
  CHECK(c.sample_rate() == 60.0f);
  CHECK(c.joint_count() == s.joint_count());
  for (int f = 0; f < 4; ++f) {
    for (int j = 0; j < s.joint_count(); ++j) {
      CHECK(c.frame(f)[j].translation == s.rest_pose()[j].translation);
    }
  }
  // Out-of-range arguments clamp instead of failing.
  const Clip d = clip_from_rest_pose(s, "d", 0, -1.0f);
  CHECK(d.frame_count() == 1);
  CHECK(d.sample_rate() == Clip::kDefaultSampleRate);
}

// ---- Fast sampling path (clip.h: SoA stream, corrected nlerp) ----------------------------------

namespace {

// One clip of `joints` joints and two frames 1 s apart, key pairs `angle_lo`..`angle_hi` radians
// apart (rotation angle), random signs, random translations and (optionally) scales.
Clip random_pair_clip(test::Rng& rng, int joints, float angle_lo, float angle_hi, bool scaled) {
  std::vector<Transform> frames(2 * static_cast<size_t>(joints));
  for (int j = 0; j < joints; ++j) {
    const glm::quat a = rng.quat();
    const glm::vec3 axis = glm::normalize(rng.vec3(1.0f) + glm::vec3(1e-3f, 0, 0));
    glm::quat b = glm::normalize(a * glm::angleAxis(rng.uniform(angle_lo, angle_hi), axis));
    if (rng.uniform(0, 1) < 0.5f) b = -b;
    const glm::vec3 s0 = scaled ? glm::vec3(rng.uniform(0.5f, 2.0f)) : glm::vec3(1.0f);
    const glm::vec3 s1 = scaled ? glm::vec3(rng.uniform(0.5f, 2.0f), 1.0f, 0.7f) : glm::vec3(1.0f);
    frames[j] = make_transform(rng.vec3(2.0f), a, s0);
    frames[joints + j] = make_transform(rng.vec3(2.0f), b, s1);
  }
  return make_clip("pair", 1.0f, joints, std::move(frames));
}

// The worst rotation error of clip_sample against the exact slerp over `times` in each frame
// interval, and check translations and scales against the plain lerp.
float worst_against_slerp(const Clip& clip, std::span<const float> phases) {
  std::vector<Transform> out(clip.joint_count());
  float worst = 0.0f;
  for (int f = 0; f + 1 < clip.frame_count(); ++f) {
    for (float phase : phases) {
      const double x = f + static_cast<double>(phase);
      const float time = static_cast<float>(x / clip.sample_rate());
      // The frame pair and weight clip_sample uses for this time, as clip.h defines it.
      const double xs = static_cast<double>(time) * clip.sample_rate();
      const int f0 = std::min(static_cast<int>(xs), clip.frame_count() - 1);
      const int f1 = std::min(f0 + 1, clip.frame_count() - 1);
      const float w = static_cast<float>(std::clamp(xs - f0, 0.0, 1.0));
      clip_sample(clip, time, out);
      for (int j = 0; j < clip.joint_count(); ++j) {
        const Transform& a = clip.frame(f0)[j];
        const Transform& b = clip.frame(f1)[j];
        worst = std::max(worst, angle(out[j].rotation, quat_slerp(a.rotation, b.rotation, w)));
        CHECK(std::fabs(glm::length(out[j].rotation) - 1.0f) < 1e-6f);
        const glm::vec3 t = glm::mix(a.translation, b.translation, w);
        const glm::vec3 s = glm::mix(a.scale, b.scale, w);
        CHECK(distance(out[j].translation, t) <= 1e-6f * (1.0f + glm::length(t)));
        CHECK(distance(out[j].scale, s) <= 1e-6f * (1.0f + glm::length(s)));
      }
    }
  }
  return worst;
}

constexpr float kPhases[] = {0.0f, 0.05f, 0.2f, 0.25f, 0.33f, 0.5f, 0.62f, 0.75f, 0.9f, 0.99f};

}  // namespace

TEST_CASE("clip_sample's corrected nlerp stays within 2.5e-6 rad of slerp up to 30 degrees") {
  test::Rng rng(7);
  constexpr float kDeg = kPi / 180.0f;
  float worst = 0.0f;
  // 1..9 joints cover a partial block, one full block and a full block plus a tail.
  for (int joints = 1; joints <= 9; ++joints) {
    for (int k = 0; k < 40; ++k) {
      const Clip clip = random_pair_clip(rng, joints, 0.0f, 30.0f * kDeg, k % 2 == 1);
      worst = std::max(worst, worst_against_slerp(clip, kPhases));
    }
  }
  MESSAGE("worst rotation error against slerp, keys <= 30 deg apart: " << worst << " rad");
  // 2.45e-6 rad analytic bound at 30 degrees, plus float rounding.
  CHECK(worst < 3e-6f);
}

TEST_CASE("clip_sample takes the exact slerp for keys over 30 degrees apart") {
  test::Rng rng(8);
  constexpr float kDeg = kPi / 180.0f;
  float worst = 0.0f;
  for (int joints : {1, 4, 7}) {
    for (int k = 0; k < 40; ++k) {
      const Clip clip = random_pair_clip(rng, joints, 31.0f * kDeg, 179.0f * kDeg, k % 2 == 0);
      worst = std::max(worst, worst_against_slerp(clip, kPhases));
    }
  }
  MESSAGE("worst rotation error against slerp, keys 31..179 deg apart: " << worst << " rad");
  CHECK(worst < 1e-6f);
}

TEST_CASE("clip_sample matches slerp on real clips within the corrected-nlerp bound") {
  // The golden pack always; the baked default content (build/packs) when it has been built.
  std::vector<std::pair<std::string, std::vector<std::byte>>> packs;
  {
    std::vector<std::byte> golden;
    const std::string path = test::source_dir() + "/tests/golden/pack_v1.anpk.hex";
    if (test::read_hex_file(path, golden)) packs.emplace_back("golden pack_v1", std::move(golden));
  }
  for (const char* name : {"humanoid.anpk", "cmu_walk.anpk"}) {
    const std::string path = test::bin_dir() + "/../packs/" + name;
    auto bytes = read_file_bytes(path);
    if (bytes.ok()) packs.emplace_back(path, std::move(bytes).value());
  }
  REQUIRE(!packs.empty());
  for (auto& [path, bytes] : packs) {
    auto pack = Pack::open(bytes);
    REQUIRE_MESSAGE(pack.ok(), path);
    auto clips = read_clip_set(*pack);
    REQUIRE_MESSAGE(clips.ok(), path);
    float worst = 0.0f;
    for (const Clip& clip : clips->clips) worst = std::max(worst, worst_against_slerp(clip, kPhases));
    MESSAGE(path << ": " << clips->clips.size() << " clips, worst rotation error against slerp "
                 << worst << " rad");
    CHECK(worst < 3e-6f);
  }
}

TEST_CASE("clip_sample wraps a looping clip at floor(time / duration) exactly") {
  const Clip clip = two_joint_clip(true);
  const double duration = clip.duration();
  test::Rng rng(3);
  std::vector<float> times = {0.0f, clip.duration(), 2.0f * clip.duration(), -clip.duration()};
  for (int k = -50; k <= 50; ++k) times.push_back(static_cast<float>(k * duration));
  for (int i = 0; i < 2000; ++i) times.push_back(rng.uniform(-100.0f, 100.0f));
  std::vector<Transform> out(2);
  for (float t : times) {
    // Reference: the division the header describes, in double.
    const double c = std::floor(double(t) / duration);
    const double r = std::clamp(double(t) - c * duration, 0.0, duration);
    const double x = r * clip.sample_rate();
    const int f0 = std::min(static_cast<int>(x), clip.frame_count() - 1);
    const int f1 = std::min(f0 + 1, clip.frame_count() - 1);
    const float w = static_cast<float>(std::clamp(x - f0, 0.0, 1.0));
    clip_sample(clip, t, out);
    const glm::vec3 expected =
        glm::mix(clip.frame(f0)[0].translation, clip.frame(f1)[0].translation, w);
    CHECK_MESSAGE(distance(out[0].translation, expected) < 1e-6f, "time " << t);
  }
}

TEST_CASE("Clip keeps a unit-scale flag and a frame-major SoA sampling stream") {
  const Clip scaled = two_joint_clip(false);
  CHECK_FALSE(scaled.unit_scale());
  CHECK(scaled.sample_block_floats() == 40);
  CHECK(scaled.sample_stream().size() == size_t(scaled.frame_count()) * 40);
  std::vector<Transform> frames(3 * 6, Transform::identity());
  frames[7].translation = {1.0f, 2.0f, 3.0f};  // frame 1, joint 1
  const Clip unit = make_clip("unit", 30.0f, 6, frames);
  CHECK(unit.unit_scale());
  CHECK(unit.sample_block_floats() == 28);
  CHECK(unit.sample_frame_stride() == 2 * 28);  // two blocks for six joints
  REQUIRE(unit.sample_stream().size() == 3 * 56);
  // Frame 1, block 0, row ty, lane 1; and a padding lane holds the identity (qw = 1).
  CHECK(unit.sample_stream()[56 + 4 * 1 + 1] == 2.0f);
  CHECK(unit.sample_stream()[56 + 28 + 4 * 6 + 3] == 1.0f);
  CHECK(unit.duration() == doctest::Approx(2.0f / 30.0f));
  CHECK(unit.inverse_duration() == doctest::Approx(15.0));
}

#ifdef NDEBUG
TEST_CASE("clip_sample with a wrong span size stays in bounds (release builds)") {
  const Clip clip = two_joint_clip(false);
  std::vector<Transform> out(5, make_transform({9.0f, 9.0f, 9.0f}));
  clip_sample(clip, 0.1f, out);
  CHECK(distance(out[0].translation, clip.frame(1)[0].translation) < 1e-6f);
  CHECK(distance(out[1].translation, clip.frame(1)[1].translation) < 1e-6f);
  for (int j = 2; j < 5; ++j) CHECK(distance(out[j].translation, glm::vec3(0.0f)) == 0.0f);
  std::vector<Transform> one(1);
  clip_sample(clip, 0.1f, one);
  CHECK(distance(one[0].translation, clip.frame(1)[0].translation) < 1e-6f);
  clip_sample(clip, 0.1f, std::span<Transform>());
  clip_sample(Clip{}, 0.1f, one);  // an empty clip: identity
  CHECK(distance(one[0].translation, glm::vec3(0.0f)) == 0.0f);
}
#endif
