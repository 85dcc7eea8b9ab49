// The motion-matching method on the authored humanoid (anima-bake author + match-db): heading
// following, search modes, inertialized transitions, foot locking, determinism, no allocation.
#define ANIMA_ALLOC_COUNTER_DEFINE
#include "anima/matching/motion_matching.h"

#include <doctest/doctest.h>

#include <cmath>
#include <memory>

#include "../../alloc_counter.h"
#include "../../test_util.h"
#include "anima/character/frame.h"
#include "anima/core/pose.h"
#include "anima/registry/registry.h"

using namespace anima;
using namespace anima::matching;

namespace {

constexpr const char* kClips =
    "idle,walk,walk_turn_left_gentle,walk_turn_right_gentle,walk_turn_left_sharp,"
    "walk_turn_right_sharp,run,run_turn_left,run_turn_right";

struct Baked {
  PackBuffer buffer;
  std::unique_ptr<MatchingAsset> asset;
};

// The humanoid pack with its MTCH section, baked by the command line tools into this case's
// scratch folder.
std::unique_ptr<Baked> bake_humanoid() {
  const auto dir = test::scratch_dir("matching_runtime");
  const auto author = test::run_bake("author humanoid -o " + (dir / "h.anpk").string(), dir);
  REQUIRE_MESSAGE(author.status == 0, author.err);
  const auto db = test::run_bake("match-db " + (dir / "h.anpk").string() + " -o " +
                                     (dir / "hm.anpk").string() + " --clips " + kClips,
                                 dir);
  REQUIRE_MESSAGE(db.status == 0, db.err);
  auto b = std::make_unique<Baked>();
  auto buf = PackBuffer::read_file((dir / "hm.anpk").string());
  REQUIRE(buf.ok());
  b->buffer = std::move(*buf);
  auto pack = b->buffer.open(&default_section_registry());
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto asset = MatchingAsset::from_pack(*pack);
  REQUIRE_MESSAGE(asset.ok(), asset.error().message);
  b->asset = std::move(*asset);
  return b;
}

struct Frame {
  RootState root;
  std::vector<Transform> pose;
};

// Runs `steps` frames at 30 Hz: heading h0 until `change_at`, then h1.
std::vector<Frame> run(MotionMatching& m, const CharacterModel& model, int steps, float h0,
                       float h1, float change_at, float speed = 1.3f) {
  std::vector<Frame> out;
  RootState root;
  root.yaw = h0;
  HeadingTask heading{h0, speed};
  const Task task(heading);
  std::vector<Transform> pose(static_cast<size_t>(model.skeleton().joint_count()));
  m.reset();
  for (int f = 0; f < steps; ++f) {
    heading.heading = f / 30.0f >= change_at ? h1 : h0;
    RootDelta delta;
    REQUIRE(stage_advance(m, 1.0f / 30.0f, task, root, pose, delta).error == FrameError::kNone);
    float speed_out = 0.0f;
    (void)stage_integrate_root(delta, 1.0f / 30.0f, root, speed_out);
    out.push_back({root, pose});
  }
  return out;
}

// World position of joint j of frame fr.
glm::vec3 world_joint(const Skeleton& sk, const Frame& fr, int j) {
  std::vector<Transform> model(static_cast<size_t>(sk.joint_count()));
  fk_transforms(sk, fr.pose, model);
  const glm::vec3 p = model[static_cast<size_t>(j)].translation;
  const float c = std::cos(fr.root.yaw), s = std::sin(fr.root.yaw);
  return {fr.root.position.x + c * p.x + s * p.z, p.y, fr.root.position.y - s * p.x + c * p.z};
}

}  // namespace

TEST_CASE("motion matching: follows a 90 degree heading change and keeps walking at speed") {
  auto b = bake_humanoid();
  auto m = b->asset->make_method();
  const auto frames = run(*m, b->asset->model, 240, 0.0f, 1.5708f, 2.0f);
  // Reaches within 10 degrees of the new heading within 2 s of the change and stays there.
  int reached = -1;
  for (int f = 60; f < 240; ++f) {
    if (std::abs(wrap_angle(frames[static_cast<size_t>(f)].root.yaw - 1.5708f)) < 0.1745f) {
      reached = f;
      break;
    }
  }
  REQUIRE(reached > 0);
  CHECK((reached - 60) / 30.0f < 2.0f);
  CHECK(std::abs(wrap_angle(frames.back().root.yaw - 1.5708f)) < 0.1745f);
  // Ground speed of the last second is the walk's (1.3 m/s asked for; the walk clip is 1.3).
  const glm::vec2 d = frames[239].root.position - frames[209].root.position;
  CHECK(glm::length(d) == doctest::Approx(1.3f).epsilon(0.2));
  CHECK(m->searches() >= 240 / 3);  // every 0.1 s
  CHECK(m->transitions() > 0);
}

TEST_CASE("motion matching: standing still without a task, running at 3.5 m/s") {
  auto b = bake_humanoid();
  auto m = b->asset->make_method();
  const auto idle = run(*m, b->asset->model, 60, 0.0f, 0.0f, 100.0f, 0.0f);
  CHECK(glm::length(idle.back().root.position) < 0.15f);
  CHECK(std::string(m->status().state) == "match idle");
  const auto runf = run(*m, b->asset->model, 120, 0.0f, 0.0f, 100.0f, 3.5f);
  const glm::vec2 d = runf[119].root.position - runf[89].root.position;
  CHECK(glm::length(d) > 2.8f);  // the run clip (3.5 m/s), not the walk (1.3)
  CHECK(b->asset->model.clips()[static_cast<size_t>(m->status().clip)].name().rfind("run", 0) == 0);
}

TEST_CASE(
    "motion matching: brute force and the acceleration structure give the same rollout; "
    "reruns are bit-identical") {
  auto b = bake_humanoid();
  MatchingParams brute;
  brute.search_mode = SearchMode::kBruteForce;
  auto a = b->asset->make_method();
  auto c = b->asset->make_method(brute);
  const auto fa = run(*a, b->asset->model, 300, 0.3f, -2.5f, 3.0f);
  const auto fc = run(*c, b->asset->model, 300, 0.3f, -2.5f, 3.0f);
  const auto fa2 = run(*a, b->asset->model, 300, 0.3f, -2.5f, 3.0f);
  for (size_t f = 0; f < fa.size(); ++f) {
    REQUIRE(fa[f].root.position == fc[f].root.position);
    REQUIRE(fa[f].root.position == fa2[f].root.position);
    for (size_t j = 0; j < fa[f].pose.size(); ++j) {
      REQUIRE(fa[f].pose[j].rotation == fc[f].pose[j].rotation);
      REQUIRE(fa[f].pose[j].rotation == fa2[f].pose[j].rotation);
    }
  }
}

TEST_CASE("motion matching: inertialized transitions are smoother than cuts") {
  auto b = bake_humanoid();
  MatchingParams cut;
  cut.inertialize = false;
  cut.foot_locking = false;
  MatchingParams smooth;
  smooth.foot_locking = false;
  auto mc = b->asset->make_method(cut);
  auto ms = b->asset->make_method(smooth);
  const Skeleton& sk = b->asset->model.skeleton();
  // Largest frame-to-frame jump of any joint (model space) over a run with sharp turns.
  auto worst_jump = [&](MotionMatching& m) {
    const auto fr = run(m, b->asset->model, 300, 0.0f, 3.0f, 3.0f);
    std::vector<Transform> p0(static_cast<size_t>(sk.joint_count())), p1 = p0;
    float worst = 0.0f;
    for (size_t f = 1; f < fr.size(); ++f) {
      fk_transforms(sk, fr[f - 1].pose, p0);
      fk_transforms(sk, fr[f].pose, p1);
      for (size_t j = 0; j < p0.size(); ++j)
        worst = std::max(worst, glm::length(p1[j].translation - p0[j].translation));
    }
    return worst;
  };
  const float jc = worst_jump(*mc), js = worst_jump(*ms);
  MESSAGE("worst joint step per frame: cut " << jc << " m, inertialized " << js << " m");
  CHECK(mc->transitions() > 3);
  CHECK(js < 0.8f * jc);
}

TEST_CASE("motion matching: foot locking holds planted feet still") {
  auto b = bake_humanoid();
  const Skeleton& sk = b->asset->model.skeleton();
  const int feet[2] = {sk.find("LeftFoot"), sk.find("RightFoot")};
  MatchingParams nolock;
  nolock.foot_locking = false;
  auto ml = b->asset->make_method();
  auto mn = b->asset->make_method(nolock);
  // Horizontal slide of each foot over frames where the lock holds it (same frames for both runs:
  // locking does not change the search, which reads the database's features).
  const auto fl = run(*ml, b->asset->model, 300, 0.0f, 2.0f, 3.0f);
  std::vector<std::array<bool, 2>> locked;
  {
    auto probe = b->asset->make_method();
    RootState root;
    HeadingTask h{0.0f, 1.3f};
    const Task task(h);
    std::vector<Transform> pose(static_cast<size_t>(sk.joint_count()));
    for (int f = 0; f < 300; ++f) {
      h.heading = f / 30.0f >= 3.0f ? 2.0f : 0.0f;
      RootDelta d;
      REQUIRE(probe->advance(1.0f / 30.0f, task, root, pose, d));
      float s = 0.0f;
      (void)stage_integrate_root(d, 1.0f / 30.0f, root, s);
      locked.push_back({probe->foot_locked(0), probe->foot_locked(1)});
    }
  }
  const auto fn = run(*mn, b->asset->model, 300, 0.0f, 2.0f, 3.0f);
  double slide_locked = 0.0, slide_free = 0.0;
  int frames = 0;
  for (size_t f = 1; f < 300; ++f) {
    for (int s = 0; s < 2; ++s) {
      if (!locked[f][static_cast<size_t>(s)] || !locked[f - 1][static_cast<size_t>(s)]) continue;
      auto slide = [&](const std::vector<Frame>& fr) {
        const glm::vec3 a = world_joint(sk, fr[f - 1], feet[s]),
                        c = world_joint(sk, fr[f], feet[s]);
        return std::hypot(c.x - a.x, c.z - a.z);
      };
      slide_locked += slide(fl);
      slide_free += slide(fn);
      ++frames;
    }
  }
  REQUIRE(frames > 50);
  MESSAGE("foot slide per locked frame: locked " << 100 * slide_locked / frames << " cm, free "
                                                 << 100 * slide_free / frames << " cm");
  CHECK(slide_locked / frames < 0.002);  // under 2 mm per frame
  CHECK(slide_locked < 0.5 * slide_free);
}

TEST_CASE("motion matching: advance allocates nothing; bad bindings are refused") {
  auto b = bake_humanoid();
  auto m = b->asset->make_method();
  std::vector<Transform> pose(static_cast<size_t>(b->asset->model.skeleton().joint_count()));
  RootState root;
  HeadingTask h{0.0f, 1.3f};
  const Task task(h);
  RootDelta d;
  REQUIRE(m->advance(1.0f / 30.0f, task, root, pose, d));
  const long before = test::allocation_count();
  for (int f = 0; f < 200; ++f) {
    h.heading = (f / 40) % 2 ? 2.5f : -1.0f;
    m->advance(1.0f / 30.0f, task, root, pose, d);
  }
  const long after = test::allocation_count();
  CHECK(test::allocation_counter_works());
  CHECK(after == before);
  // A wrong-sized pose is refused.
  std::vector<Transform> small(3);
  CHECK_FALSE(m->advance(1.0f / 30.0f, task, root, small, d));
  // A database whose clip the model lacks, or whose foot joint the skeleton lacks.
  auto desc = b->asset->database.desc();
  desc.ranges[0].clip = "nope";
  auto db = MatchDatabase::create(desc);
  REQUIRE(db.ok());
  auto bad = make_motion_matching(b->asset->model, *db);
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message.find("no clip 'nope'") != std::string::npos);
  desc = b->asset->database.desc();
  desc.left_foot = "Tail";
  db = MatchDatabase::create(desc);
  REQUIRE(db.ok());
  bad = make_motion_matching(b->asset->model, *db);
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message.find("no joint 'Tail'") != std::string::npos);
}
