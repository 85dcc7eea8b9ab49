// Foot-skate cleanup: contacts found without annotation, planted feet stay put on a pose stream
// (Character + clip playback), the knee stays inside its limits, the release does not pop,
// allocation-free and deterministic; the whole-clip cleanup on real capture.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

#include "../../alloc_counter.h"
#include "../../test_util.h"
#include "anima/bake/import.h"
#include "anima/character/character.h"
#include "anima/character/character_model.h"
#include "anima/constraints/foot_cleanup.h"
#include "anima/core/pack.h"
#include "anima/core/pose.h"

using namespace anima;
using namespace anima::constraints;

namespace {

// The authored humanoid (anima-bake author humanoid), built once per test process.
const CharacterModel& humanoid() {
  static CharacterModel model = [] {
    const auto dir = test::scratch_dir("constraints-humanoid");
    const auto r = test::run_bake("author humanoid -o " + (dir / "h.anpk").string(), dir);
    REQUIRE(r.status == 0);
    static std::vector<std::byte> bytes = read_file_bytes((dir / "h.anpk").string()).value();
    auto pack = Pack::open(bytes);
    REQUIRE(pack.ok());
    auto m = CharacterModel::from_pack(*pack);
    REQUIRE(m.ok());
    return std::move(m).value();
  }();
  return model;
}

glm::vec3 world_point(const Character& c, int joint) {
  const glm::vec4 p = c.world_matrix() * c.model_matrices()[joint] * glm::vec4(0, 0, 0, 1);
  return glm::vec3(p);
}

// Signed knee bend about the leg's configured hinge (positive = the allowed way).
float knee_bend(const Skeleton& s, std::span<const Transform> local, const FootLeg& leg) {
  std::vector<Transform> m(s.joint_count());
  fk_transforms(s, local, m);
  const glm::vec3 u = glm::normalize(m[leg.knee].translation - m[leg.hip].translation);
  const glm::vec3 l = glm::normalize(m[leg.ankle].translation - m[leg.knee].translation);
  const glm::vec3 h = m[leg.knee].rotation * leg.knee_axis;
  return std::atan2(glm::dot(glm::cross(u, l), h), glm::dot(u, l));
}

}  // namespace

TEST_CASE("foot cleanup: legs found by name on the humanoid; bad legs are refused") {
  const Skeleton& s = humanoid().skeleton();
  auto legs = FootCleanup::find_legs(s);
  REQUIRE(legs.ok());
  REQUIRE(legs->size() == 2);
  CHECK(s.names()[(*legs)[0].ankle] == "LeftFoot");
  CHECK(s.names()[(*legs)[0].knee] == "LeftLowerLeg");
  CHECK(s.names()[(*legs)[0].hip] == "LeftUpperLeg");
  CHECK(s.names()[(*legs)[0].toe] == "LeftToe");
  CHECK(s.names()[(*legs)[1].ankle] == "RightFoot");
  auto made = FootCleanup::create(s, *legs);
  REQUIRE(made.ok());
  // The ground-level root joint marks the sole: the toe joint is 2.5 cm above it, the ankle 8.
  CHECK(made->rest_lift(0, 1) == doctest::Approx(0.025f));
  CHECK(made->rest_lift(0, 0) == doctest::Approx(0.08f));

  std::vector<FootLeg> bad = *legs;
  bad[0].knee = bad[0].ankle;
  CHECK_FALSE(FootCleanup::create(s, bad).ok());
  bad = *legs;
  bad[1] = bad[0];
  CHECK(FootCleanup::create(s, bad).error().message.find("two legs") != std::string::npos);
  bad = *legs;
  bad[0].hip = 999;
  CHECK_FALSE(FootCleanup::create(s, bad).ok());
  bad = *legs;
  bad[0].knee_axis = glm::vec3(NAN);
  CHECK_FALSE(FootCleanup::create(s, bad).ok());
  CHECK_FALSE(FootCleanup::create(s, std::span<const FootLeg>{}).ok());
  const Skeleton none = Skeleton::create({"a", "b"}, {-1, 0}, {Transform{}, Transform{}}).value();
  CHECK_FALSE(FootCleanup::find_legs(none).ok());
}

TEST_CASE("foot cleanup: on clip playback a planted foot stays where it landed; knee inside limits") {
  const CharacterModel& model = humanoid();
  const Skeleton& s = model.skeleton();
  const auto legs = FootCleanup::find_legs(s).value();
  for (const char* clip_name : {"walk", "run", "walk_turn_left_sharp"}) {
    CAPTURE(std::string(clip_name));
    const int clip = model.find_clip(clip_name);
    REQUIRE(clip >= 0);
    FootCleanupParams params;
    params.ground_height = 0.0f;  // the authored floor
    auto cleanup = FootCleanup::create(s, legs, params).value();
    Character c(model, make_clip_playback(model, clip));
    Character plain(model, make_clip_playback(model, clip));  // the same stream, unconstrained
    c.set_constraint(&cleanup);
    const float dt = 1.0f / 60.0f;
    std::vector<glm::vec3> previous(2), previous_in(2);
    std::vector<bool> was_locked(2, false);
    int locked_frames = 0;
    float worst_slide = 0.0f, worst_extra_step = 0.0f, min_bend = 10.0f;
    double slide_sum = 0.0;
    int slide_count = 0;
    for (int f = 0; f < 600; ++f) {
      REQUIRE(c.update(dt, Task{}).ok());
      REQUIRE(plain.update(dt, Task{}).ok());
      for (int i = 0; i < 2; ++i) {
        const glm::vec3 toe = world_point(c, legs[i].toe), toe_in = world_point(plain, legs[i].toe);
        const bool locked = cleanup.contact(i, 1).locked;
        if (f > 0) {
          const glm::vec2 d(toe.x - previous[i].x, toe.z - previous[i].z);
          if (locked && was_locked[i]) {
            worst_slide = std::max(worst_slide, glm::length(d));
            slide_sum += glm::length(d);
            ++slide_count;
          }
          worst_extra_step = std::max(worst_extra_step, glm::length(toe - previous[i]) -
                                                            glm::length(toe_in - previous_in[i]));
        }
        locked_frames += locked;
        previous[i] = toe;
        previous_in[i] = toe_in;
        was_locked[i] = locked;
        min_bend = std::min(min_bend, knee_bend(s, c.local_pose(), cleanup.leg(i)));
      }
    }
    CHECK(locked_frames > 100);  // contacts were found
    // A locked toe moves under 0.2 mm per frame on average and never 1.5 mm (the rigid-foot
    // pivot while the heel rolls is not exact to the millimetre).
    REQUIRE(slide_count > 50);
    CHECK(slide_sum / slide_count < 2e-4);
    CHECK(worst_slide < 1.5e-3f);
    CHECK(min_bend >= -1e-3f);   // the knee never bends backwards
    // No pop: the cleaned toe never steps more than 1.5 cm per frame beyond the input's own step.
    CHECK(worst_extra_step < 0.015f);
  }
}

TEST_CASE("foot cleanup: a sliding planted foot is pinned and released without a pop") {
  // The walk with its root motion 10% faster: the planted feet slide forward (skate).
  const CharacterModel& model = humanoid();
  const Skeleton& s = model.skeleton();
  const Clip& walk = model.clips()[model.find_clip("walk")];
  std::vector<RootSample> track(walk.root_track().begin(), walk.root_track().end());
  for (RootSample& r : track) r.position *= 1.1f;
  const Clip sliding = Clip::create("sliding", walk.sample_rate(), walk.joint_count(),
                                    std::vector<Transform>(walk.frames().begin(), walk.frames().end()),
                                    track, true).value();
  const auto legs = FootCleanup::find_legs(s).value();
  auto cleanup = FootCleanup::create(s, legs).value();
  std::vector<Transform> pose(s.joint_count()), model_in(s.joint_count()), model_out(s.joint_count());
  double before = 0.0, after = 0.0;
  int counted = 0;
  glm::vec3 prev_in[2], prev_out[2];
  bool was_locked[2] = {false, false};
  float worst_extra_step = 0.0f;
  const float dt = 1.0f / sliding.sample_rate();
  for (int f = 0; f < 4 * (sliding.frame_count() - 1); ++f) {  // four cycles
    const RootSample r = clip_sample_root(sliding, f * dt);
    clip_sample(sliding, f * dt, pose);
    fk_transforms(s, pose, model_in);
    REQUIRE(cleanup.apply(f == 0 ? 0.0f : dt, Task{}, {r.position, r.yaw}, pose).ok());
    fk_transforms(s, pose, model_out);
    const glm::quat h = quat_from_yaw(r.yaw);
    const glm::vec3 o(r.position.x, 0.0f, r.position.y);
    for (int i = 0; i < 2; ++i) {
      const glm::vec3 in = h * model_in[legs[i].toe].translation + o;
      const glm::vec3 out = h * model_out[legs[i].toe].translation + o;
      if (f > 0) {
        if (cleanup.contact(i, 1).locked && was_locked[i]) {
          before += glm::length(glm::vec2(in.x - prev_in[i].x, in.z - prev_in[i].z));
          after += glm::length(glm::vec2(out.x - prev_out[i].x, out.z - prev_out[i].z));
          ++counted;
        }
        worst_extra_step = std::max(worst_extra_step,
                                    glm::length(out - prev_out[i]) - glm::length(in - prev_in[i]));
      }
      prev_in[i] = in;
      prev_out[i] = out;
      was_locked[i] = cleanup.contact(i, 1).locked;
    }
  }
  REQUIRE(counted > 40);
  CHECK(before / counted > 0.003);  // the input slides over 3 mm per contact frame
  CHECK(after / counted < 0.0005);  // cleaned: under 0.5 mm
  // The release eases the offset (several cm after a sliding stance) out over blend_out: at most
  // 3 cm per 30 Hz frame beyond the input's own step.
  CHECK(worst_extra_step < 0.03f);
}

TEST_CASE("foot cleanup: allocation-free, deterministic, bad input rejected") {
  const CharacterModel& model = humanoid();
  const Skeleton& s = model.skeleton();
  const auto legs = FootCleanup::find_legs(s).value();
  auto a = FootCleanup::create(s, legs).value();
  auto b = FootCleanup::create(s, legs).value();
  Character ca(model, make_clip_playback(model, model.find_clip("walk")));
  Character cb(model, make_clip_playback(model, model.find_clip("walk")));
  ca.set_constraint(&a);
  cb.set_constraint(&b);
  for (int f = 0; f < 30; ++f) REQUIRE(ca.update(1.0f / 60.0f, Task{}).ok());
  const long before = test::allocation_count();
  for (int f = 0; f < 120; ++f) REQUIRE(ca.update(1.0f / 60.0f, Task{}).ok());
  const long after = test::allocation_count();
  CHECK(test::allocation_counter_works());
  CHECK(after == before);
  for (int f = 0; f < 150; ++f) REQUIRE(cb.update(1.0f / 60.0f, Task{}).ok());
  CHECK(std::memcmp(ca.local_pose().data(), cb.local_pose().data(),
                    sizeof(Transform) * ca.local_pose().size()) == 0);

  std::vector<Transform> pose(s.rest_pose().begin(), s.rest_pose().end());
  CHECK(a.apply(1.0f / 60.0f, Task{}, {}, std::span<Transform>(pose).first(3)).error == FrameError::kSpanSize);
  CHECK(a.apply(NAN, Task{}, {}, pose).error == FrameError::kNonFiniteInput);
  RootState bad_root;
  bad_root.yaw = INFINITY;
  CHECK(a.apply(0.01f, Task{}, bad_root, pose).error == FrameError::kNonFiniteInput);
  CHECK(pose_is_finite(pose));
}

TEST_CASE("foot cleanup: CMU walk and run captures, held out from tuning, skate under 0.2 cm per contact frame") {
  ANIMA_REQUIRE_MOTIONDATA(dir);
  for (const char* name : {"cmu_07_01_walk.bvh", "cmu_09_05_run.bvh"}) {
    CAPTURE(std::string(name));
    bake::ImportOptions io;
    io.unit_scale = 0.056444f;
    auto asset = bake::import_file((std::filesystem::path(dir) / "cmu" / name).string(), io);
    REQUIRE(asset.ok());
    const Skeleton& s = asset->skeleton;
    const Clip clip = clip_resample(asset->clips.at(0), 30.0f);
    const auto legs = FootCleanup::find_legs(s).value();
    REQUIRE(legs.size() == 2);
    ClipCleanupStats stats;
    const Clip cleaned = foot_cleanup_clip(s, clip, legs, {}, true, &stats).value();
    // Toe slide over frames where the input toe is slow and low (the evaluator's contact rule:
    // under 0.25 m/s and within 3.4 cm of the fitted floor), before and after.
    std::vector<Transform> m0(s.joint_count()), m1(s.joint_count());
    double before = 0, after = 0;
    int n = 0;
    glm::vec3 p0[2], p1[2];
    for (int f = 0; f < clip.frame_count(); ++f) {
      fk_transforms(s, clip.frame(f), m0);
      fk_transforms(s, cleaned.frame(f), m1);
      for (int i = 0; i < 2; ++i) {
        const glm::vec3 a = m0[legs[i].toe].translation, b = m1[legs[i].toe].translation;
        if (f > 0) {
          const float floor = stats.ground_height + glm::dot(stats.ground_slope, glm::vec2(a.x, a.z));
          const float slide0 = glm::length(glm::vec2(a.x - p0[i].x, a.z - p0[i].z));
          if (a.y - floor < 0.034f && slide0 * 30.0f < 0.25f) {
            before += slide0;
            after += glm::length(glm::vec2(b.x - p1[i].x, b.z - p1[i].z));
            ++n;
          }
        }
        p0[i] = a;
        p1[i] = b;
      }
    }
    REQUIRE(n > 10);
    MESSAGE(std::string(name) << ": toe slide " << 100.0 * before / n << " -> " << 100.0 * after / n
                 << " cm per contact frame over " << n << " frames");
    CHECK(100.0 * after / n < 0.2);
    CHECK(after < 0.5 * before);
  }
}
