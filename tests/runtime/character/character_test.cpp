// Character + clip-selection locomotion on a synthetic model whose clips have known root motion
// (speeds and turn rates), so every expectation below is exact up to integration error.
#include "anima/character/character.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <vector>

#define ANIMA_ALLOC_COUNTER_DEFINE
#include "../../alloc_counter.h"
#include "anima/core/skeleton.h"
#include "character_fixtures.h"

using namespace anima;

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kRate = 30.0f;

Skeleton make_skeleton() { return anima::test::three_joint_skeleton(); }

// A clip of `seconds` whose root moves at `speed` m/s while turning at `turn` rad/s, with a spine
// swing so that poses differ over time (and a blend between clips is visible).
Clip make_clip(const char* name, float seconds, float speed, float turn, bool looping,
               bool root_motion = true) {
  const int frames = static_cast<int>(std::lround(seconds * kRate)) + 1;
  std::vector<Transform> data;
  std::vector<RootSample> root;
  glm::dvec2 p(0.0);
  double yaw = 0.0;
  for (int f = 0; f < frames; ++f) {
    const float t = f / kRate;
    Transform hips;
    hips.translation = {0.0f, 1.0f, 0.0f};
    Transform spine;
    spine.translation = {0.0f, 0.5f, 0.0f};
    spine.rotation = glm::angleAxis(0.3f * std::sin(2.0f * kPi * t / seconds) + 0.1f * speed,
                                    glm::vec3(1.0f, 0.0f, 0.0f));
    Transform head;
    head.translation = {0.0f, 0.3f, 0.0f};
    data.insert(data.end(), {hips, spine, head});
    root.push_back({glm::vec2(p), static_cast<float>(yaw)});
    // Integrate the next sample in small steps along the arc.
    for (int k = 0; k < 16; ++k) {
      const double h = 1.0 / (kRate * 16.0);
      const double mid = yaw + 0.5 * turn * h;
      p += glm::dvec2(std::sin(mid), std::cos(mid)) * (speed * h);
      yaw += turn * h;
    }
  }
  auto c =
      Clip::create(name, kRate, 3, data, root_motion ? root : std::vector<RootSample>{}, looping);
  REQUIRE(c.ok());
  return std::move(c).value();
}

CharacterModel make_model() {
  std::vector<Clip> clips;
  clips.push_back(make_clip("idle", 2.0f, 0.0f, 0.0f, true));
  clips.push_back(make_clip("walk", 1.2f, 1.4f, 0.0f, true));
  clips.push_back(make_clip("walk_turn_left_gentle", 1.2f, 1.3f, 0.5f, true));
  clips.push_back(make_clip("walk_turn_right_gentle", 1.2f, 1.3f, -0.5f, true));
  clips.push_back(make_clip("walk_turn_left_sharp", 1.2f, 1.1f, 1.6f, true));
  clips.push_back(make_clip("walk_turn_right_sharp", 1.2f, 1.1f, -1.6f, true));
  clips.push_back(make_clip("run", 0.8f, 3.6f, 0.0f, true));
  clips.push_back(make_clip("run_turn_left", 0.8f, 3.4f, 0.9f, true));
  clips.push_back(make_clip("run_turn_right", 0.8f, 3.4f, -0.9f, true));
  clips.push_back(make_clip("punch_forward", 0.9f, 0.0f, 0.0f, false));
  clips.push_back(make_clip("punch_left", 0.9f, 0.0f, 0.0f, false));
  clips.push_back(make_clip("punch_right", 0.9f, 0.0f, 0.0f, false));
  clips.push_back(make_clip("kick", 1.1f, 0.0f, 0.0f, false));
  const std::vector<ClipRoleEntry> roles = roles_named_like_clips(clips);
  auto m = CharacterModel::create("test", make_skeleton(), std::move(clips), roles);
  REQUIRE(m.ok());
  return std::move(m).value();
}

void run(Character& c, const Steering& s, float seconds, float dt = 1.0f / 60.0f) {
  const int steps = static_cast<int>(std::lround(seconds / dt));
  for (int i = 0; i < steps; ++i) c.update(dt, s);
}

const char* clip_name(const Character& c) {
  const int clip = c.method().status().clip;
  return clip < 0 ? "" : c.model().clips()[static_cast<size_t>(clip)].name().c_str();
}

}  // namespace

TEST_CASE("CharacterModel rejects clips that do not fit the skeleton, and finds roles") {
  CHECK_FALSE(CharacterModel::create("x", make_skeleton(), {}).ok());
  std::vector<Transform> two(2);
  auto bad = Clip::create("walk", 30.0f, 2, two);
  REQUIRE(bad.ok());
  std::vector<Clip> clips;
  clips.push_back(std::move(bad).value());
  auto m = CharacterModel::create("x", make_skeleton(), std::move(clips));
  REQUIRE_FALSE(m.ok());
  CHECK(m.error().message.find("walk") != std::string::npos);

  const CharacterModel model = make_model();
  CHECK(model.clip_for(ClipRole::kWalk) == 1);
  CHECK(model.clip_for(ClipRole::kPunchHigh) == -1);
  CHECK(model.stats(1).speed == doctest::Approx(1.4f).epsilon(1e-3));
  CHECK(model.stats(4).turn_rate == doctest::Approx(1.6f).epsilon(1e-3));
}

TEST_CASE("wrap_angle maps any angle above -pi and up to pi") {
  CHECK(wrap_angle(0.0f) == 0.0f);
  CHECK(wrap_angle(3.0f * kPi) == doctest::Approx(kPi));
  CHECK(wrap_angle(-kPi) == doctest::Approx(kPi));
  CHECK(wrap_angle(-0.5f - 4.0f * kPi) == doctest::Approx(-0.5f).epsilon(1e-4));
  CHECK(wrap_angle(NAN) == 0.0f);
}

TEST_CASE("the same steering sequence gives bit-identical poses") {
  const CharacterModel model = make_model();
  Character a(model), b(model);
  uint32_t seed = 12345;
  auto next = [&] { return (seed = seed * 1664525u + 1013904223u) / 4294967296.0f; };
  for (int i = 0; i < 900; ++i) {
    Steering s;
    s.heading = (next() * 2.0f - 1.0f) * kPi * (i / 300 + 1) / 3.0f;
    s.speed = (i / 120) % 3 == 0 ? 0.0f : (i / 120) % 3 == 1 ? 1.4f : 4.0f;
    if (i % 200 == 100) s.action = Action::kPunch;
    a.update(1.0f / 60.0f, s);
    b.update(1.0f / 60.0f, s);
  }
  CHECK(std::memcmp(a.local_pose().data(), b.local_pose().data(), a.local_pose().size_bytes()) ==
        0);
  CHECK(std::memcmp(a.model_matrices().data(), b.model_matrices().data(),
                    a.model_matrices().size_bytes()) == 0);
  CHECK(a.position() == b.position());
  CHECK(a.yaw() == b.yaw());
  CHECK(glm::length(a.position()) > 1.0f);  // it did walk around
}

TEST_CASE("an idle character does not drift, also after walking") {
  const CharacterModel model = make_model();
  Character c(model);
  c.set_root({2.0f, -1.0f}, 0.7f);
  Steering still;
  still.heading = 0.7f;
  run(c, still, 60.0f);
  CHECK(c.position().x == doctest::Approx(2.0f).epsilon(1e-6));
  CHECK(c.position().y == doctest::Approx(-1.0f).epsilon(1e-6));
  CHECK(c.yaw() == doctest::Approx(0.7f).epsilon(1e-6));
  CHECK(std::string(c.method().status().state) == "idle");

  Steering walk = still;
  walk.speed = 1.4f;
  run(c, walk, 3.0f);
  CHECK(glm::length(c.position() - glm::vec2(2.0f, -1.0f)) > 3.0f);
  run(c, still, 1.0f);  // fade out
  const glm::vec2 p = c.position();
  const float yaw = c.yaw();
  run(c, still, 30.0f);
  CHECK(glm::length(c.position() - p) < 1e-5f);
  CHECK(c.yaw() == yaw);
}

TEST_CASE("the heading converges to the desired heading") {
  const CharacterModel model = make_model();
  for (float speed : {1.4f, 4.0f}) {
    for (float target : {kPi * 0.5f, -kPi * 0.5f, kPi * 0.95f, -2.5f, 0.3f}) {
      CAPTURE(speed);
      CAPTURE(target);
      Character c(model);
      Steering s;
      s.heading = target;
      s.speed = speed;
      run(c, s, 6.0f);
      CHECK(std::fabs(wrap_angle(c.yaw() - target)) < 0.01f);
      // Converged: a straight clip plays again.
      CHECK((std::string(clip_name(c)) == "walk" || std::string(clip_name(c)) == "run"));
    }
  }
}

TEST_CASE("a large heading error picks a turn clip on the matching side") {
  const CharacterModel model = make_model();
  Character c(model);
  Steering s;
  s.speed = 1.4f;
  run(c, s, 1.0f);
  s.heading = 2.0f;  // left
  run(c, s, 0.2f);
  CHECK(std::string(clip_name(c)) == "walk_turn_left_sharp");
  s.heading = -2.0f;  // now far to the right
  run(c, s, 0.5f);
  CHECK(std::string(clip_name(c)).find("walk_turn_right") == 0);
}

TEST_CASE("walking and running move at the chosen clip's speed") {
  const CharacterModel model = make_model();
  struct Case {
    float speed;
    const char* clip;
  };
  for (const Case k :
       {Case{1.4f, "walk"}, Case{1.0f, "walk"}, Case{3.6f, "run"}, Case{6.0f, "run"}}) {
    CAPTURE(k.clip);
    CAPTURE(k.speed);
    Character c(model);
    c.set_root({0.0f, 0.0f}, 1.0f);
    Steering s;
    s.heading = 1.0f;
    s.speed = k.speed;
    run(c, s, 2.0f);
    REQUIRE(std::string(clip_name(c)) == k.clip);
    const glm::vec2 p0 = c.position();
    run(c, s, 3.0f);
    const float measured = glm::length(c.position() - p0) / 3.0f;
    const int clip = model.find_clip(k.clip);
    CHECK(measured == doctest::Approx(model.stats(clip).speed).epsilon(0.01));
    CHECK(c.speed() == doctest::Approx(model.stats(clip).speed).epsilon(0.01));
    // Forward is +Z rotated by the yaw.
    const glm::vec2 dir = glm::normalize(c.position() - p0);
    CHECK(dir.x == doctest::Approx(std::sin(1.0f)).epsilon(0.01));
    CHECK(dir.y == doctest::Approx(std::cos(1.0f)).epsilon(0.01));
  }
}

TEST_CASE("cross-fades are continuous: no pose jumps when clips switch") {
  const CharacterModel model = make_model();
  Character c(model);
  std::vector<Transform> last(c.local_pose().begin(), c.local_pose().end());
  float worst = 0.0f;
  Steering s;
  for (int i = 0; i < 600; ++i) {
    s.speed = (i / 90) % 3 == 0 ? 0.0f : (i / 90) % 3 == 1 ? 1.4f : 4.0f;
    s.heading = (i / 150) % 2 ? 2.5f : -1.0f;
    c.update(1.0f / 60.0f, s);
    const float step = quat_angle_between(last[1].rotation, c.local_pose()[1].rotation);
    worst = std::max(worst, step);
    last.assign(c.local_pose().begin(), c.local_pose().end());
  }
  // The spine swings at most about 0.3 * 2pi / 0.8 rad/s in the fastest clip: 0.04 rad a frame;
  // an unblended switch between clips jumps by up to 0.6 rad.
  CHECK(worst < 0.08f);
}

TEST_CASE("a punch picks its variant from the target and returns to idle") {
  const CharacterModel model = make_model();
  Character c(model);
  Steering s;
  run(c, s, 0.5f);
  s.action = Action::kPunch;
  s.has_target = true;
  s.target = {2.0f, 1.2f, 0.3f};  // +X is the character's left
  c.update(1.0f / 60.0f, s);
  CHECK(std::string(clip_name(c)) == "punch_left");
  CHECK(std::string(c.method().status().state) == "punch");
  s.action = Action::kNone;
  run(c, s, 1.2f);
  CHECK(std::string(clip_name(c)) == "idle");

  s.action = Action::kPunch;
  s.target = {0.3f, 1.2f, 2.0f};  // slightly left of ahead: forward punch, turning towards it
  c.update(1.0f / 60.0f, s);
  CHECK(std::string(clip_name(c)) == "punch_forward");
  s.action = Action::kNone;
  run(c, s, 1.2f);
  CHECK(c.yaw() == doctest::Approx(std::atan2(0.3f, 2.0f)).epsilon(1e-3));

  // No punch_high in this model: a high target falls back to the forward punch.
  s.action = Action::kPunch;
  s.target = {0.4f, 2.0f, 3.0f};
  c.update(1.0f / 60.0f, s);
  CHECK(std::string(clip_name(c)) == "punch_forward");
  s.action = Action::kKick;  // ignored while the punch plays
  c.update(1.0f / 60.0f, s);
  CHECK(std::string(clip_name(c)) == "punch_forward");
}

namespace {
// A method that slides forward at 1 m/s in the rest pose: proves the Character is method-agnostic.
class Slide final : public MotionMethod {
 public:
  explicit Slide(const CharacterModel& m) : m_(m) {}
  const char* name() const override { return "slide"; }
  void reset() override { resets_++; }
  bool advance(float dt, const Task&, const RootState&, std::span<Transform> pose,
               RootDelta& delta) override {
    const auto rest = m_.skeleton().rest_pose();
    std::copy(rest.begin(), rest.end(), pose.begin());
    delta.translation = {0.0f, dt};
    delta.yaw = 0.0f;
    return true;
  }
  MethodStatus status() const override { return {"slide", -1, 0.0f, -1, 1.0f}; }
  int resets_ = 0;

 private:
  const CharacterModel& m_;
};
}  // namespace

TEST_CASE("the locomotion method can be swapped between frames") {
  const CharacterModel model = make_model();
  Character c(model);
  c.set_root({0.0f, 0.0f}, kPi * 0.5f);  // facing +X
  auto slide = std::make_unique<Slide>(model);
  Slide* raw = slide.get();
  c.set_method(std::move(slide));
  CHECK(raw->resets_ == 1);
  c.set_method(nullptr);  // ignored
  CHECK(std::string(c.method().name()) == "slide");
  run(c, Steering{}, 2.0f, 0.01f);
  CHECK(c.position().x == doctest::Approx(2.0f).epsilon(1e-4));
  CHECK(std::fabs(c.position().y) < 1e-4f);
  // Root joint height from the rest pose shows up in the model-space matrices.
  CHECK(c.model_matrices()[0][3].y == doctest::Approx(1.0f));
}

TEST_CASE("hostile steering and time steps are tamed") {
  const CharacterModel model = make_model();
  Character c(model);
  Steering s;
  s.heading = NAN;
  s.speed = INFINITY;
  c.update(NAN, s);
  c.update(1e9f, s);  // clamped to 0.25 s
  c.update(-1.0f, s);
  CHECK(std::isfinite(c.position().x));
  CHECK(std::isfinite(c.yaw()));
  CHECK(glm::length(c.position()) < 1.0f);
}

TEST_CASE("Character::update, pose access and skinning allocate nothing after construction") {
  REQUIRE(anima::test::allocation_counter_works());
  const CharacterModel model = make_model();
  Character c(model);
  const size_t joints = static_cast<size_t>(model.skeleton().joint_count());
  std::vector<glm::mat4> inverse_bind(joints, glm::mat4(1.0f)), skin(joints);
  // Every state of the clip-selection method: idle, walk, turns, run, a punch with a target and
  // a kick, cross-fades between them, hitches and hostile steering.
  std::vector<Steering> script;
  for (int i = 0; i < 1200; ++i) {
    Steering s;
    const int phase = i / 100;
    s.speed = phase % 4 == 0 ? 0.0f : phase % 4 == 1 ? 1.4f : phase % 4 == 2 ? 4.0f : 1.2f;
    s.heading = (phase % 3 - 1) * 1.5f + 0.001f * i;
    if (i % 150 == 40) {
      s.action = Action::kPunch;
      s.has_target = true;
      s.target = {1.0f, 1.2f, 2.0f};
    }
    if (i % 150 == 110) s.action = Action::kKick;
    if (i == 600) s.heading = NAN;
    script.push_back(s);
  }
  float checksum = 0.0f;
  const long before = anima::test::allocation_count();
  for (size_t i = 0; i < script.size(); ++i) {
    c.update(i % 97 == 0 ? 0.4f : 1.0f / 60.0f, script[i]);
    c.skinning_matrices(inverse_bind, skin);
    checksum += c.local_pose()[1].translation.y + c.model_matrices()[1][3][1] + skin[1][3][1] +
                c.world_matrix()[3][0] + c.speed() + c.method().status().blend;
  }
  const long after = anima::test::allocation_count();
  CHECK(after == before);
  CHECK(std::isfinite(checksum));
  CHECK(glm::length(c.position()) > 1.0f);  // it did move
}
