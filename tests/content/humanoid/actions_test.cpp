// Authored actions (idle, strikes, jump) and properties every clip shares: hinge joints that
// never hyperextend and motion without pops.
#include <algorithm>
#include <cmath>

#include "author_test_util.h"

namespace anima {
namespace {

using test::humanoid;

constexpr int kFoot[2] = {content::kLeftFoot, content::kRightFoot};
constexpr int kToe[2] = {content::kLeftToe, content::kRightToe};

float max_drift(const test::WorldClip& w, int side) {
  float worst = 0.0f;
  for (const auto& c : test::contacts(test::heel_path(w, kFoot[side]), 0.0f)) worst = std::max(worst, c.drift);
  for (const auto& c : test::contacts(test::joint_path(w, kToe[side]), content::kBallHeight)) {
    worst = std::max(worst, c.drift);
  }
  return worst;
}

TEST_CASE("knees and elbows are hinges that never bend past straight") {
  for (const Clip& clip : humanoid().clips) {
    CAPTURE(clip.name());
    float min_knee = 10.0f, max_knee = -10.0f, min_elbow = 10.0f;
    for (int f = 0; f < clip.frame_count(); ++f) {
      const auto pose = clip.frame(f);
      for (int knee : {content::kLeftLowerLeg, content::kRightLowerLeg}) {
        glm::quat q = pose[knee].rotation;
        if (q.w < 0.0f) q = -q;
        REQUIRE(std::fabs(q.y) < 1e-3f);  // flexion about the thigh's +X only
        REQUIRE(std::fabs(q.z) < 1e-3f);
        const float flexion = 2.0f * std::atan2(q.x, q.w);
        min_knee = std::min(min_knee, flexion);
        max_knee = std::max(max_knee, flexion);
      }
      for (int side = 0; side < 2; ++side) {
        glm::quat q = pose[side == 0 ? content::kLeftLowerArm : content::kRightLowerArm].rotation;
        if (q.w < 0.0f) q = -q;
        REQUIRE(std::fabs(q.x) < 1e-3f);  // flexion about the upper arm's +Y only
        REQUIRE(std::fabs(q.z) < 1e-3f);
        // The left elbow flexes about -Y, the right about +Y (mirror images).
        const float flexion = (side == 0 ? -2.0f : 2.0f) * std::atan2(q.y, q.w);
        min_elbow = std::min(min_elbow, flexion);
      }
    }
    MESSAGE(clip.name() << ": knee flexion " << min_knee * 57.2958f << ".." << max_knee * 57.2958f
                        << " deg, elbow min " << min_elbow * 57.2958f << " deg");
    CHECK(min_knee > 0.0f);  // the soft IK keeps a trace of bend: never straight, never past
    CHECK(max_knee < 2.6f);
    CHECK(min_elbow >= 0.0f);
  }
}

TEST_CASE("every clip moves without pops") {
  // A pop is a frame step much larger than both neighbouring steps: a jump the motion around it
  // does not explain. Fast but smooth motion (a punch, a heel strike) passes; a discontinuity of
  // 3 degrees or 2 cm in otherwise slow motion does not.
  for (const Clip& clip : humanoid().clips) {
    CAPTURE(clip.name());
    for (int j = 1; j < clip.joint_count(); ++j) {
      CAPTURE(humanoid().skeleton.names()[j]);
      for (int f = 1; f + 2 < clip.frame_count(); ++f) {
        const float prev = quat_angle_between(clip.frame(f - 1)[j].rotation, clip.frame(f)[j].rotation);
        const float step = quat_angle_between(clip.frame(f)[j].rotation, clip.frame(f + 1)[j].rotation);
        const float next = quat_angle_between(clip.frame(f + 1)[j].rotation, clip.frame(f + 2)[j].rotation);
        INFO("frame " << f);
        REQUIRE(step <= 3.0f * std::max(prev, next) + 0.05f);
      }
    }
    const test::WorldClip w = test::world_clip(clip);
    for (int j = 0; j < w.joints; ++j) {
      CAPTURE(humanoid().skeleton.names()[j]);
      for (int f = 1; f + 2 < w.frames; ++f) {
        INFO("frame " << f);
        const float prev = glm::length(w.pos(f, j) - w.pos(f - 1, j));
        const float step = glm::length(w.pos(f + 1, j) - w.pos(f, j));
        const float next = glm::length(w.pos(f + 2, j) - w.pos(f + 1, j));
        REQUIRE(step <= 3.0f * std::max(prev, next) + 0.02f);
        REQUIRE(step < 0.4f);  // 12 m/s: nothing in the library moves that fast
      }
    }
  }
}

TEST_CASE("idle: feet stay planted while the weight shifts and the chest breathes") {
  const Clip& clip = test::humanoid_clip("idle");
  const test::WorldClip w = test::world_clip(clip);
  for (int s = 0; s < 2; ++s) CHECK(max_drift(w, s) < 0.002f);
  float lo = 1e9f, hi = -1e9f, chest_lo = 1e9f, chest_hi = -1e9f;
  for (int f = 0; f < w.frames; ++f) {
    lo = std::min(lo, w.pos(f, content::kHips).x);
    hi = std::max(hi, w.pos(f, content::kHips).x);
    const glm::vec3 up = w.at(f, content::kUpperChest).rotation * glm::vec3(0, 0, 1);
    chest_lo = std::min(chest_lo, up.y);
    chest_hi = std::max(chest_hi, up.y);
  }
  CHECK(hi - lo > 0.04f);               // weight shift from foot to foot
  CHECK(chest_hi - chest_lo > 0.02f);   // the chest lifts with each breath
  const auto first = clip.frame(0), last = clip.frame(clip.frame_count() - 1);
  for (int j = 0; j < clip.joint_count(); ++j) CHECK(quat_angle_between(first[j].rotation, last[j].rotation) < 1e-3f);
}

TEST_CASE("strikes: the fist or foot reaches its target within 5 cm at the apex") {
  REQUIRE(humanoid().strikes.size() == 6);
  for (const content::StrikeSpec& s : humanoid().strikes) {
    CAPTURE(s.clip);
    const Clip& clip = test::humanoid_clip(s.clip);
    const test::WorldClip w = test::world_clip(clip);
    float best = 1e9f;
    int best_frame = 0;
    for (int f = 0; f < w.frames; ++f) {
      const float d = glm::length(transform_point(w.at(f, s.joint), s.offset) - s.target);
      if (d < best) {
        best = d;
        best_frame = f;
      }
    }
    const int apex = static_cast<int>(std::lround(s.apex_time * clip.sample_rate()));
    const float at_apex = glm::length(transform_point(w.at(apex, s.joint), s.offset) - s.target);
    MESSAGE(s.clip << ": " << at_apex * 100.0f << " cm from the target at the apex, closest "
                   << best * 100.0f << " cm at frame " << best_frame);
    CHECK(at_apex < 0.05f);
    CHECK(std::abs(best_frame - apex) <= 3);
    // The strike travels: the point starts at least 25 cm away from its target.
    CHECK(glm::length(transform_point(w.at(0, s.joint), s.offset) - s.target) > 0.25f);
    // Both feet keep their ground contacts where they have them.
    for (int side = 0; side < 2; ++side) CHECK(max_drift(w, side) < 0.01f);
  }
}

TEST_CASE("jump: crouch, a ballistic flight with both feet off the ground, planted landing") {
  const Clip& clip = test::humanoid_clip("jump");
  const test::WorldClip w = test::world_clip(clip);
  float stand = w.pos(0, content::kHips).y, low = stand, high = stand;
  int airborne = 0;
  for (int f = 0; f < w.frames; ++f) {
    const float y = w.pos(f, content::kHips).y;
    low = std::min(low, y);
    high = std::max(high, y);
    bool any = false;
    for (int s = 0; s < 2; ++s) {
      any |= test::heel_path(w, kFoot[s])[f].y <= test::kContactHeight;
      any |= w.pos(f, kToe[s]).y <= content::kBallHeight + test::kContactHeight;
    }
    airborne += !any;
  }
  MESSAGE("jump: hips " << low << ".." << high << " m, " << airborne << " airborne frames");
  CHECK(stand - low > 0.15f);  // anticipation crouch
  CHECK(high - stand > 0.25f);
  CHECK(airborne >= 10);
  for (int s = 0; s < 2; ++s) CHECK(max_drift(w, s) < 0.01f);
  // It travels forward and ends standing where it landed.
  CHECK(w.pos(w.frames - 1, kFoot[0]).z - w.pos(0, kFoot[0]).z == doctest::Approx(0.35).epsilon(0.05));
  CHECK(w.pos(w.frames - 1, content::kHips).y == doctest::Approx(stand).epsilon(0.01));
}

}  // namespace
}  // namespace anima
