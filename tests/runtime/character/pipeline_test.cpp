// The frame pipeline's stages, the Task, JointMap and the batch update: checked inputs in every
// build, outputs in engine joint order, and bit-identical batches for any split over threads.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "anima/character/batch.h"
#include "anima/character/character.h"
#include "anima/character/frame.h"
#include "anima/core/pose.h"
#include "../../alloc_counter.h"
#include "character_fixtures.h"

using namespace anima;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

using anima::test::three_joint_skeleton;

// A looping clip moving forward at `speed` m/s while the spine bends back and forth.
Clip swing_clip(const char* name, float speed) {
  constexpr int kFrames = 31;
  std::vector<Transform> data;
  std::vector<RootSample> root;
  for (int f = 0; f < kFrames; ++f) {
    const float t = f / 30.0f;
    Transform hips, spine, head;
    hips.translation = {0.0f, 1.0f, 0.0f};
    spine.translation = {0.0f, 0.5f, 0.0f};
    spine.rotation = glm::angleAxis(0.4f * std::sin(6.2831853f * t), glm::vec3(1, 0, 0));
    head.translation = {0.0f, 0.3f, 0.0f};
    data.insert(data.end(), {hips, spine, head});
    root.push_back({glm::vec2(0.0f, speed * t), 0.0f});
  }
  auto c = Clip::create(name, 30.0f, 3, data, root, true);
  REQUIRE(c.ok());
  return std::move(c).value();
}

CharacterModel model_with(std::vector<Clip> clips) {
  const auto roles = roles_named_like_clips(clips);
  auto m = CharacterModel::create("fixture", three_joint_skeleton(), std::move(clips), roles);
  REQUIRE(m.ok());
  return std::move(m).value();
}

CharacterModel playback_model() {
  std::vector<Clip> clips;
  clips.push_back(swing_clip("walk", 1.5f));
  clips.push_back(swing_clip("run", 3.0f));
  return model_with(std::move(clips));
}

// A method whose output can be made non-finite on request.
class Poisoned final : public MotionMethod {
 public:
  explicit Poisoned(const CharacterModel& m) : m_(m) {}
  const char* name() const override { return "poisoned"; }
  void reset() override {}
  bool advance(float, const Task&, const RootState&, std::span<Transform> pose, RootDelta& delta) override {
    const auto rest = m_.skeleton().rest_pose();
    std::copy(rest.begin(), rest.end(), pose.begin());
    delta.translation = {0.0f, 0.1f};
    if (poison_pose) pose[1].rotation.x = kNaN;
    if (poison_delta) delta.yaw = kNaN;
    return !refuse;
  }
  MethodStatus status() const override { return {}; }
  bool poison_pose = false, poison_delta = false, refuse = false;

 private:
  const CharacterModel& m_;
};

// A constraint that fixes the spine's rotation: shows the stage runs after the method and
// before forward kinematics.
class HoldSpine final : public PoseConstraint {
 public:
  const char* name() const override { return "hold spine"; }
  void reset() override {}
  FrameStatus apply(float, const Task&, const RootState&, std::span<Transform> pose) override {
    pose[1].rotation = glm::angleAxis(1.0f, glm::vec3(0, 0, 1));
    ++calls;
    return {};
  }
  int calls = 0;
};

}  // namespace

TEST_CASE("a task holds one part per type, borrowed, and methods read only what they know") {
  const HeadingTask heading{1.0f, 2.0f};
  const StrikeTask strike{Action::kKick, {1, 2, 3}, true};
  Task task(heading);
  CHECK(task.size() == 1);
  REQUIRE(task.get<HeadingTask>() == &heading);
  CHECK(task.get<StrikeTask>() == nullptr);
  CHECK(task.get<GoalTask>() == nullptr);
  CHECK(task.set(strike));
  CHECK(task.get<StrikeTask>()->action == Action::kKick);
  const HeadingTask other{-1.0f, 0.5f};
  CHECK(task.set(other));  // replaces, does not add
  CHECK(task.size() == 2);
  CHECK(task.get<HeadingTask>()->heading == -1.0f);

  // A part type no runtime module knows: a method of a future module could read it.
  struct Custom {
    int value = 7;
  };
  const Custom custom;
  CHECK(task.set(custom));
  CHECK(task.get<Custom>()->value == 7);
  task.clear();
  CHECK(task.get<Custom>() == nullptr);

  // Capacity: at most kMaxParts distinct types.
  struct P0 {}; struct P1 {}; struct P2 {}; struct P3 {}; struct P4 {}; struct P5 {}; struct P6 {}; struct P7 {}; struct P8 {};
  const P0 p0; const P1 p1; const P2 p2; const P3 p3; const P4 p4; const P5 p5; const P6 p6; const P7 p7; const P8 p8;
  Task full(p0, p1, p2, p3, p4, p5, p6, p7);
  CHECK(full.size() == Task::kMaxParts);
  CHECK_FALSE(full.set(p8));
  CHECK(full.get<P8>() == nullptr);
  CHECK(full.get<P7>() == &p7);
}

TEST_CASE("stages report wrong span sizes and non-finite inputs as errors and write nothing") {
  const Skeleton skeleton = three_joint_skeleton();
  std::vector<Transform> local(skeleton.rest_pose().begin(), skeleton.rest_pose().end());
  std::vector<glm::mat4> model(3, glm::mat4(7.0f)), two(2, glm::mat4(7.0f));

  FrameStatus s = stage_forward_kinematics(skeleton, local, two);
  CHECK(s.error == FrameError::kSpanSize);
  CHECK(std::string(s.stage) == "forward kinematics");
  CHECK(two[0] == glm::mat4(7.0f));
  local[2].translation.y = std::numeric_limits<float>::infinity();
  s = stage_forward_kinematics(skeleton, local, model);
  CHECK(s.error == FrameError::kNonFiniteInput);
  CHECK(model[0] == glm::mat4(7.0f));
  local[2].translation.y = 0.3f;
  CHECK(stage_forward_kinematics(skeleton, local, model).ok());
  CHECK(model[2][3].y == doctest::Approx(1.8f));

  std::vector<glm::mat4> out(3);
  CHECK(stage_skinning(model, two, out).error == FrameError::kSpanSize);
  CHECK(stage_skinning(model, model, two).error == FrameError::kSpanSize);

  RootState root;
  float speed = -1.0f;
  CHECK(stage_integrate_root({{kNaN, 0.0f}, 0.0f}, 0.1f, root, speed).error == FrameError::kNonFiniteInput);
  CHECK(stage_integrate_root({{0.0f, 1.0f}, 0.0f}, kNaN, root, speed).error == FrameError::kNonFiniteInput);
  CHECK(root.position == glm::vec2(0.0f));
  CHECK(speed == -1.0f);
  root.yaw = 3.14159265f * 0.5f;  // facing +X: a forward delta moves along +X
  REQUIRE(stage_integrate_root({{0.0f, 1.0f}, 0.25f}, 0.5f, root, speed).ok());
  CHECK(root.position.x == doctest::Approx(1.0f));
  CHECK(std::fabs(root.position.y) < 1e-6f);
  CHECK(root.yaw == doctest::Approx(3.14159265f * 0.5f + 0.25f));
  CHECK(speed == doctest::Approx(2.0f));
}

TEST_CASE("a character refuses bad input and bad method output, keeping its last good state") {
  const CharacterModel model = playback_model();
  auto poisoned = std::make_unique<Poisoned>(model);
  Poisoned* method = poisoned.get();
  Character c(model, std::move(poisoned));
  REQUIRE(c.update(0.1f, Task()).ok());
  const glm::vec2 position = c.position();
  const std::vector<glm::mat4> matrices(c.model_matrices().begin(), c.model_matrices().end());
  const auto unchanged = [&] {
    return c.position() == position &&
           std::memcmp(matrices.data(), c.model_matrices().data(), matrices.size() * sizeof(glm::mat4)) == 0;
  };

  FrameStatus s = c.update(kNaN, Task());
  CHECK(s.error == FrameError::kNonFiniteInput);
  CHECK(std::string(s.stage) == "advance");
  CHECK(unchanged());
  method->poison_pose = true;
  s = c.update(0.1f, Task());
  CHECK(s.error == FrameError::kNonFiniteOutput);
  CHECK(std::string(s.what).find("pose") != std::string::npos);
  CHECK(unchanged());
  method->poison_pose = false;
  method->poison_delta = true;
  CHECK(c.update(0.1f, Task()).error == FrameError::kNonFiniteOutput);
  CHECK(unchanged());
  method->poison_delta = false;
  method->refuse = true;
  CHECK(c.update(0.1f, Task()).error == FrameError::kMethodFailed);
  CHECK(unchanged());
  method->refuse = false;
  CHECK(c.update(0.1f, Task()).ok());
  CHECK(c.position().y == doctest::Approx(position.y + 0.1f));

  // A hitch is clamped: a 10 s step integrates at most kMaxFrameStep of root motion.
  Character walker(model, make_clip_playback(model, 0));
  REQUIRE(walker.update(10.0f, Task()).ok());
  CHECK(walker.position().y == doctest::Approx(1.5f * kMaxFrameStep).epsilon(1e-3));

  std::vector<glm::mat4> wrong(2), binds(3, glm::mat4(1.0f));
  CHECK(c.skinning_matrices(binds, wrong).error == FrameError::kSpanSize);
  std::vector<glm::mat4> skin(3);
  CHECK(c.skinning_matrices(binds, skin).ok());
  CHECK(skin[2] == c.model_matrices()[2]);
}

TEST_CASE("the constraints stage runs after the method and before forward kinematics") {
  const CharacterModel model = playback_model();
  Character c(model, make_clip_playback(model, 0));
  HoldSpine hold;
  c.set_constraint(&hold);
  REQUIRE(c.update(0.2f, Task()).ok());
  CHECK(hold.calls == 1);
  const glm::quat held = glm::angleAxis(1.0f, glm::vec3(0, 0, 1));
  CHECK(std::fabs(glm::dot(c.local_pose()[1].rotation, held)) == doctest::Approx(1.0f));
  // The head sits 0.3 m along the spine's rotated +Y: x = -0.3 sin(1), y = 1.5 + 0.3 cos(1).
  CHECK(c.model_matrices()[2][3].x == doctest::Approx(-0.3f * std::sin(1.0f)).epsilon(1e-4));
  CHECK(c.model_matrices()[2][3].y == doctest::Approx(1.5f + 0.3f * std::cos(1.0f)).epsilon(1e-4));
  c.set_constraint(nullptr);
  REQUIRE(c.update(0.2f, Task()).ok());
  CHECK(hold.calls == 1);
  CHECK(std::fabs(glm::dot(c.local_pose()[1].rotation, held)) < 0.99f);
}

TEST_CASE("clip playback carries the clip's root motion and loops") {
  const CharacterModel model = playback_model();
  Character c(model, make_clip_playback(model, 1));
  for (int i = 0; i < 150; ++i) REQUIRE(c.update(1.0f / 60.0f, Task()).ok());
  CHECK(c.position().y == doctest::Approx(3.0f * 2.5f).epsilon(1e-3));  // 2.5 s at 3 m/s
  CHECK(c.speed() == doctest::Approx(3.0f).epsilon(1e-3));
  CHECK(c.method().status().clip == 1);
  CHECK(c.method().status().clip_time == doctest::Approx(0.5f).epsilon(1e-3));
  std::vector<Transform> expected(3);
  clip_sample(model.clips()[1], c.method().status().clip_time, expected);
  CHECK(std::fabs(glm::dot(expected[1].rotation, c.local_pose()[1].rotation)) == doctest::Approx(1.0f));
  // Out-of-range clip indices play clip 0.
  Character fallback(model, make_clip_playback(model, 99));
  CHECK(fallback.method().status().clip == 0);
}

TEST_CASE("a joint map writes outputs in the engine's order and leaves unknown joints alone") {
  const CharacterModel model = playback_model();
  Character c(model, make_clip_playback(model, 0));
  REQUIRE(c.update(0.3f, Task()).ok());
  const std::vector<std::string> engine = {"rig:head", "rig:tail", "rig:hips"};
  auto map = JointMap::create(model.skeleton(), engine, "rig:");
  REQUIRE(map.ok());
  CHECK(map->engine_joint_count() == 3);
  CHECK(map->source()[0] == 2);
  CHECK(map->source()[1] == -1);
  CHECK(map->source()[2] == 0);
  REQUIRE(map->missing().size() == 1);
  CHECK(map->missing()[0] == 1);

  std::vector<glm::mat4> out(3, glm::mat4(5.0f));
  REQUIRE(c.model_matrices_to(*map, out).ok());
  CHECK(out[0] == c.model_matrices()[2]);
  CHECK(out[1] == glm::mat4(5.0f));
  CHECK(out[2] == c.model_matrices()[0]);
  std::vector<Transform> pose(3);
  REQUIRE(c.local_pose_to(*map, pose).ok());
  CHECK(pose[0].translation == c.local_pose()[2].translation);
  std::vector<glm::mat4> binds = {glm::translate(glm::mat4(1.0f), glm::vec3(0, -1.8f, 0)), glm::mat4(1.0f),
                                  glm::mat4(1.0f)};
  std::vector<glm::mat4> skin(3, glm::mat4(5.0f));
  REQUIRE(c.skinning_matrices_to(*map, binds, skin).ok());
  CHECK(skin[0] == c.model_matrices()[2] * binds[0]);
  CHECK(skin[1] == glm::mat4(5.0f));
  std::vector<glm::mat4> short_out(2);
  CHECK(c.model_matrices_to(*map, short_out).error == FrameError::kSpanSize);

  const std::vector<std::string> twice = {"hips", "rig:hips"};
  auto dup = JointMap::create(model.skeleton(), twice, "rig:");
  REQUIRE_FALSE(dup.ok());
  CHECK(dup.error().message == "joint map: engine joint name 'hips' appears twice");
  const std::vector<std::string> none = {"a", "b"};
  CHECK_FALSE(JointMap::create(model.skeleton(), none).ok());
  const std::vector<std::string> empty_name = {"hips", ""};
  CHECK_FALSE(JointMap::create(model.skeleton(), empty_name).ok());
}

namespace {

std::vector<Character> crowd(const CharacterModel& model, int n) {
  std::vector<Character> out;
  for (int i = 0; i < n; ++i) {
    out.emplace_back(model);
    out.back().set_root({float(i), 0.0f}, 0.1f * float(i));
  }
  return out;
}

// Per-character tasks that change over time (headings, speeds and strikes vary by character).
struct Inputs {
  std::vector<HeadingTask> heading;
  std::vector<Task> tasks;
  explicit Inputs(int n) : heading(size_t(n)), tasks(size_t(n)) {
    for (int i = 0; i < n; ++i) tasks[size_t(i)] = Task(heading[size_t(i)]);
  }
  void at_frame(int f) {
    for (size_t i = 0; i < heading.size(); ++i) {
      heading[i] = {0.7f * std::sin(0.05f * float(f) + float(i)), (f / 40 + i) % 3 == 0 ? 0.0f : 1.5f};
    }
  }
};

}  // namespace

TEST_CASE("a batch gives bit-identical results for any split over any number of threads") {
  std::vector<Clip> clips;
  clips.push_back(swing_clip("idle", 0.0f));
  clips.push_back(swing_clip("walk", 1.4f));
  clips.push_back(swing_clip("walk_turn_left_gentle", 1.3f));
  const CharacterModel model = model_with(std::move(clips));
  constexpr int kCount = 37;
  const auto serial = [](size_t n, auto&& body) { body(0, n); };
  // Reverse order, uneven chunks of 1..5.
  const auto shuffled = [](size_t n, auto&& body) {
    size_t end = n, k = 1;
    while (end > 0) {
      const size_t begin = end > k ? end - k : 0;
      body(begin, end);
      end = begin;
      k = k % 5 + 1;
    }
  };
  // Two real threads.
  const auto threaded = [](size_t n, auto&& body) {
    std::thread other([&] { body(n / 2, n); });
    body(0, n / 2);
    other.join();
  };

  std::vector<Character> a = crowd(model, kCount), b = crowd(model, kCount), c = crowd(model, kCount);
  Inputs in(kCount);
  std::vector<FrameStatus> sa(kCount), sb(kCount), sc(kCount);
  std::vector<glm::mat4> out_a(kCount * 3), out_c(kCount * 3);
  const BatchOutput oa{MatrixOutput::kModel, nullptr, {}, out_a};
  const BatchOutput oc{MatrixOutput::kModel, nullptr, {}, out_c};
  for (int f = 0; f < 240; ++f) {
    in.at_frame(f);
    REQUIRE(update_batch(a, 1.0f / 60.0f, in.tasks, sa, serial, &oa).ok());
    REQUIRE(update_batch(b, 1.0f / 60.0f, in.tasks, sb, shuffled).ok());
    REQUIRE(update_batch(c, 1.0f / 60.0f, in.tasks, sc, threaded, &oc).ok());
  }
  for (int i = 0; i < kCount; ++i) {
    CAPTURE(i);
    CHECK(a[size_t(i)].position() == b[size_t(i)].position());
    CHECK(a[size_t(i)].position() == c[size_t(i)].position());
    CHECK(std::memcmp(a[size_t(i)].model_matrices().data(), c[size_t(i)].model_matrices().data(),
                      3 * sizeof(glm::mat4)) == 0);
    CHECK(std::memcmp(&out_a[size_t(i) * 3], a[size_t(i)].model_matrices().data(), 3 * sizeof(glm::mat4)) == 0);
  }
  CHECK(std::memcmp(out_a.data(), out_c.data(), out_a.size() * sizeof(glm::mat4)) == 0);
  // The crowd did move, differently per character.
  CHECK(glm::length(a[1].position() - glm::vec2(1.0f, 0.0f)) > 1.0f);
  CHECK(a[1].position() != a[2].position() - glm::vec2(1.0f, 0.0f));

  // The same as stepping each character on its own.
  std::vector<Character> alone = crowd(model, kCount);
  Inputs in2(kCount);
  for (int f = 0; f < 240; ++f) {
    in2.at_frame(f);
    for (int i = 0; i < kCount; ++i) REQUIRE(alone[size_t(i)].update(1.0f / 60.0f, in2.tasks[size_t(i)]).ok());
  }
  for (int i = 0; i < kCount; ++i) CHECK(alone[size_t(i)].position() == a[size_t(i)].position());
}

TEST_CASE("a batch checks its spans once and reports each character's failure") {
  const CharacterModel model = playback_model();
  std::vector<Character> chars = crowd(model, 4);
  for (Character& c : chars) c.set_method(make_clip_playback(model, 0));
  const auto serial = [](size_t n, auto&& body) { body(0, n); };
  const Task task;
  std::vector<FrameStatus> status(4);
  std::vector<Task> three(3);
  CHECK(update_batch(chars, 0.1f, three, status, serial).error == FrameError::kSpanSize);
  std::vector<FrameStatus> short_status(3);
  CHECK(update_batch(chars, 0.1f, std::span(&task, 1), short_status, serial).error == FrameError::kSpanSize);
  std::vector<glm::mat4> matrices(4 * 3 - 1);
  const BatchOutput bad{MatrixOutput::kModel, nullptr, {}, matrices};
  CHECK(update_batch(chars, 0.1f, std::span(&task, 1), status, serial, &bad).error == FrameError::kSpanSize);
  std::vector<glm::mat4> enough(4 * 3), binds(2);
  const BatchOutput skin{MatrixOutput::kSkinning, nullptr, binds, enough};
  CHECK(update_batch(chars, 0.1f, std::span(&task, 1), status, serial, &skin).error == FrameError::kSpanSize);
  CHECK(chars[0].position() == glm::vec2(0.0f));  // nothing ran
  CHECK(chars[3].position() == glm::vec2(3.0f, 0.0f));

  auto poisoned = std::make_unique<Poisoned>(model);
  poisoned->poison_pose = true;
  chars[2].set_method(std::move(poisoned));
  const FrameStatus s = update_batch(chars, 0.1f, std::span(&task, 1), status, serial);
  CHECK(s.error == FrameError::kNonFiniteOutput);
  CHECK(status[0].ok());
  CHECK(status[1].ok());
  CHECK(status[2].error == FrameError::kNonFiniteOutput);
  CHECK(status[3].ok());
  CHECK(chars[3].position().y > 0.0f);
}

TEST_CASE("batch updates, clip playback, joint-mapped outputs and the stages allocate nothing") {
  std::vector<Clip> clips;
  clips.push_back(swing_clip("idle", 0.0f));
  clips.push_back(swing_clip("walk", 1.4f));
  const CharacterModel model = model_with(std::move(clips));
  std::vector<Character> chars = crowd(model, 8);
  chars[5].set_method(make_clip_playback(model, 1));
  Inputs in(8);
  std::vector<FrameStatus> status(8);
  const std::vector<std::string> engine = {"head", "extra", "hips", "spine"};
  auto map = JointMap::create(model.skeleton(), engine);
  REQUIRE(map.ok());
  std::vector<glm::mat4> binds(4, glm::mat4(1.0f)), skin(8 * 4), engine_model(4);
  std::vector<Transform> engine_pose(4);
  const BatchOutput out{MatrixOutput::kSkinning, &*map, binds, skin};
  const auto serial = [](size_t n, auto&& body) { body(0, n); };
  bool all_ok = true;
  const long before = anima::test::allocation_count();
  for (int f = 0; f < 300; ++f) {
    in.at_frame(f);
    all_ok = update_batch(chars, 1.0f / 60.0f, in.tasks, status, serial, &out).ok() && all_ok;
    all_ok = chars[3].model_matrices_to(*map, engine_model).ok() && all_ok;
    all_ok = chars[3].local_pose_to(*map, engine_pose).ok() && all_ok;
  }
  const long after = anima::test::allocation_count();
  CHECK(anima::test::allocation_counter_works());
  CHECK(all_ok);
  CHECK(after == before);
  CHECK(chars[5].position().y > 5.0f);  // the playback character walked 5 s at 1.4 m/s
}
