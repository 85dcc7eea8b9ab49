// Synthesis: the doodle performer as a Character's MotionMethod on the humanoid and on an imported
// CMU skeleton: stepping, flight, flips, contact IK, queue, replay timing, allocation.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "../../alloc_counter.h"
#include "../../test_util.h"
#include "anima/bake/import.h"
#include "anima/character/character.h"
#include "anima/content/humanoid.h"
#include "anima/doodle/character_sketch.h"
#include "anima/doodle/performer.h"
#include "anima/doodle/sketch_synth.h"

using namespace anima;
using namespace anima::doodle;

namespace {

struct Run {
  std::vector<float> t;
  std::vector<glm::vec3> ankle[2];   // world
  std::vector<glm::vec3> pelvis;     // world
  std::vector<glm::vec3> pelvis_up;  // world
  std::vector<glm::vec2> com;        // sketch plane
  std::vector<int> current;
  std::vector<bool> contact[2];
  bool finite = true;
  std::unique_ptr<Character> character;  // owns the performer the caller's pointer refers to
};

CharacterModel model_for(const Skeleton& s) {
  std::vector<Clip> clips{clip_from_rest_pose(s, "rest", 2, 30.0f)};
  return std::move(CharacterModel::create("c", s, std::move(clips))).value();
}

// Performs a sketch at `rate` Hz: a finished one in replay mode, else fed live as drawn.
Run perform(const CharacterModel& model, const std::vector<SketchPoint>& pts, bool replay,
            DoodlePerformer** out = nullptr, float rate = 60.0f, float extra = 2.0f) {
  DoodleParams p;
  p.replay = replay;
  std::string err;
  auto method = make_doodle_performer(model.skeleton(), p, err);
  REQUIRE_MESSAGE(method, err);
  DoodlePerformer* perf = method.get();
  if (out) *out = perf;
  Run r;
  r.character = std::make_unique<Character>(model, std::move(method));
  Character& c = *r.character;
  const DoodleRig& rig = [&]() -> const DoodleRig& {
    static DoodleRig found;
    std::string e;
    DoodleRig::find(model.skeleton(), found, e);
    return found;
  }();
  const float end = pts.back().t + extra;
  size_t fed = 0;
  const float dt = 1.0f / rate;
  for (float t = dt; t <= end; t += dt) {
    // A replay performs a finished sketch; live, the points arrive as they are drawn.
    if (replay) fed = pts.size();
    while (fed < pts.size() && pts[fed].t <= t) ++fed;
    SketchTask sketch{std::span<const SketchPoint>(pts.data(), fed), fed == pts.size()};
    const FrameStatus st = c.update(dt, Task(sketch));
    if (!st.ok()) r.finite = false;
    const glm::mat4 w = c.world_matrix();
    auto world = [&](int j) { return glm::vec3(w * c.model_matrices()[size_t(j)][3]); };
    r.t.push_back(t);
    for (int s = 0; s < 2; ++s) {
      r.ankle[s].push_back(world(rig.legs[s].ankle));
      r.contact[s].push_back(perf->foot_contact(s));
    }
    r.pelvis.push_back(world(rig.pelvis));
    r.pelvis_up.push_back(glm::normalize(glm::mat3(w * c.model_matrices()[size_t(rig.pelvis)]) *
                                         glm::vec3(0, 1, 0)));
    r.com.push_back(perf->com());
    r.current.push_back(perf->current());
  }
  return r;
}

std::vector<SketchPoint> glyphs(std::initializer_list<Motion> motions, uint64_t seed = 3) {
  SketchSynth s(seed);
  s.set_style({});
  for (Motion m : motions) s.add(m);
  return s.sample();
}

// Mean horizontal ankle displacement per frame while a foot is in contact over consecutive frames.
double skate_cm(const Run& r) {
  double sum = 0.0;
  int n = 0;
  for (int s = 0; s < 2; ++s)
    for (size_t i = 1; i < r.t.size(); ++i)
      if (r.contact[s][i] && r.contact[s][i - 1]) {
        const glm::vec3 d = r.ankle[s][i] - r.ankle[s][i - 1];
        sum += 100.0 * std::sqrt(d.x * d.x + d.z * d.z);
        ++n;
      }
  return n ? sum / n : 0.0;
}

}  // namespace

TEST_CASE("doodle: the humanoid's leg chains are found by name") {
  const Skeleton s = content::humanoid_skeleton();
  DoodleRig rig;
  std::string err;
  REQUIRE(DoodleRig::find(s, rig, err));
  CHECK(s.names()[size_t(rig.pelvis)] == "Hips");
  CHECK(s.names()[size_t(rig.legs[0].hip)] == "LeftUpperLeg");
  CHECK(s.names()[size_t(rig.legs[0].knee)] == "LeftLowerLeg");
  CHECK(s.names()[size_t(rig.legs[1].ankle)] == "RightFoot");
  CHECK(s.names()[size_t(rig.legs[1].toe)] == "RightToe");
  CHECK(s.names()[size_t(rig.arms[0].upper)] == "LeftUpperArm");
  CHECK(rig.waist >= 0);
  const Skeleton bad = std::move(Skeleton::create({"root", "a"}, {-1, 0}, {Transform{}, Transform{}})).value();
  CHECK_FALSE(DoodleRig::find(bad, rig, err));
  CHECK(err.find("foot") != std::string::npos);
}

TEST_CASE("doodle: walking steps land where the arcs end and planted feet do not slide") {
  const CharacterModel model = model_for(content::humanoid_skeleton());
  const std::vector<SketchPoint> pts = glyphs({Motion::kWalk, Motion::kWalk, Motion::kWalk, Motion::kTipToe});
  DoodlePerformer* perf = nullptr;
  const Run r = perform(model, pts, true, &perf);
  REQUIRE(r.finite);
  const auto gs = perf->recognizer().gestures();
  REQUIRE(gs.size() == 4);
  // Each arc's end (relative to the first start) is a footfall: some ankle is there at the end.
  const float x0 = gs[0].start.x;
  const float last = gs[3].end.x - x0;
  const float a0 = r.ankle[0].back().z, a1 = r.ankle[1].back().z;
  CHECK(std::min(std::fabs(a0 - last), std::fabs(a1 - last)) < 0.02f);
  CHECK(skate_cm(r) < 0.3);
  // The root travels with the sketch and stays between the feet.
  CHECK(r.pelvis.back().z == doctest::Approx(0.5f * (a0 + a1)).epsilon(0.02));
}

TEST_CASE("doodle: a jump's COM follows the parabolas through the sketched apex and lands smoothly") {
  const CharacterModel model = model_for(content::humanoid_skeleton());
  const std::vector<SketchPoint> pts = glyphs({Motion::kJump}, 21);
  DoodlePerformer* perf = nullptr;
  const float rate = 240.0f;
  const Run r = perform(model, pts, true, &perf, rate);
  REQUIRE(r.finite);
  const Gesture& g = perf->recognizer().gestures()[0];
  // At the sketched apex time the COM is at the apex (raised for clearance if drawn low).
  const float t_apex = g.t_apex;
  size_t i = 0;
  while (i + 1 < r.t.size() && r.t[i] < t_apex) ++i;
  CHECK(r.com[i].y == doctest::Approx(g.height + g.apex_offset).epsilon(0.03));
  CHECK(r.com[i].x == doctest::Approx(g.apex.x - g.start.x).epsilon(0.05));
  float top = 0.0f;
  for (const glm::vec2& c : r.com) top = std::max(top, c.y);
  CHECK(top == doctest::Approx(g.height + g.apex_offset).epsilon(0.03));
  // Velocity continuity: the COM's vertical speed changes by far less than free-fall speed over
  // a frame anywhere in the jump (a jump in the velocity would show as one large step).
  float worst = 0.0f;
  for (size_t k = 2; k < r.com.size(); ++k) {
    const float v1 = (r.com[k].y - r.com[k - 1].y) * rate, v0 = (r.com[k - 1].y - r.com[k - 2].y) * rate;
    worst = std::max(worst, std::fabs(v1 - v0));
    if (std::getenv("DOODLE_DEBUG")) std::printf("%.4f %.3f %.3f v %.2f st %d\n", r.t[k], r.com[k].x, r.com[k].y, v1, r.current[k]);
  }
  CHECK(worst < 2.0f);  // m/s per frame at 240 Hz (without the Hermite blends: over 15)
  // Both feet are off the ground at the apex and on it at the end, at the sketched landing.
  CHECK(r.ankle[0][i].y > 0.2f);
  const float land = g.end.x - g.start.x;
  CHECK(std::fabs(std::max(r.ankle[0].back().z, r.ankle[1].back().z) - land) < 0.03f);
  CHECK(r.ankle[0].back().y < 0.1f);
}

TEST_CASE("doodle: flips rotate the body by the sketched turns, front and back") {
  const CharacterModel model = model_for(content::humanoid_skeleton());
  for (Motion m : {Motion::kFrontFlip, Motion::kBackFlip}) {
    SketchSynth s(31);
    s.set_style({});
    s.add(m, false, 2);
    const std::vector<SketchPoint> pts = s.sample();
    DoodlePerformer* perf = nullptr;
    const Run r = perform(model, pts, true, &perf, 120.0f);
    REQUIRE(r.finite);
    REQUIRE(perf->recognizer().gestures().size() >= 1);
    CHECK(perf->recognizer().gestures()[0].rotations == 2);
    // Accumulate the pelvis up-vector's angle in the sagittal (y, z) plane.
    float turned = 0.0f;
    for (size_t k = 1; k < r.pelvis_up.size(); ++k) {
      const float a0 = std::atan2(r.pelvis_up[k - 1].z, r.pelvis_up[k - 1].y);
      const float a1 = std::atan2(r.pelvis_up[k].z, r.pelvis_up[k].y);
      turned += wrap_angle(a1 - a0);
    }
    INFO(std::string(motion_name(m)));
    // Forward pitch tilts up towards +Z (forward): positive for the front flip.
    CHECK(turned == doctest::Approx(m == Motion::kFrontFlip ? 4.0f * 3.14159f : -4.0f * 3.14159f).epsilon(0.05));
  }
}

TEST_CASE("doodle: every one of the 18 motions is performed, finite, ending on the ground") {
  const CharacterModel model = model_for(content::humanoid_skeleton());
  for (int m = 0; m < kMotionCount; ++m) {
    SketchSynth s(uint64_t(40 + m));
    s.set_style({});
    s.add(Motion(m));
    const std::vector<SketchPoint> pts = s.sample();
    DoodlePerformer* perf = nullptr;
    const Run r = perform(model, pts, true, &perf);
    INFO(std::string(motion_name(Motion(m))));
    CHECK(r.finite);
    bool performed = false;
    for (int c : r.current)
      if (c >= 0 && perf->recognizer().gestures()[size_t(c)].motion == Motion(m)) performed = true;
    CHECK(performed);
    // On the ground: an ankle at most 20 cm up (a tip-toe walk ends on its toes, ankles raised).
    CHECK(std::min(r.ankle[0].back().y, r.ankle[1].back().y) < 0.2f);
    CHECK(r.pelvis.back().y > 0.7f);
  }
}

TEST_CASE("doodle: replay starts every gesture at its sketched time; live starts it on recognition") {
  const CharacterModel model = model_for(content::humanoid_skeleton());
  SketchSynth s(8);
  s.set_style({});
  s.add(Motion::kWalk);
  s.add(Motion::kStand);
  s.add(Motion::kJump);
  s.add(Motion::kHop);
  const std::vector<SketchPoint> pts = s.sample();
  const float rate = 100.0f;
  DoodlePerformer* perf = nullptr;
  const Run replay = perform(model, pts, true, &perf, rate);
  int started = 0;
  for (size_t i = 0; i < perf->recognizer().gestures().size(); ++i) {
    const Gesture& g = perf->recognizer().gestures()[i];
    if (g.motion == Motion::kStand) continue;
    CHECK(perf->started_at(int(i)) >= g.t0 - 1e-4f);
    CHECK(perf->started_at(int(i)) <= g.t0 + 1.0f / rate + 1e-4f);
    ++started;
  }
  CHECK(started == 3);
  // Live: each gesture starts in the frame its landing sample arrives in, or when the previous
  // one ends; the queue ran dry in between (live pauses).
  const Run live = perform(model, pts, false, &perf, rate);
  for (size_t i = 0; i < perf->recognizer().gestures().size(); ++i) {
    const Gesture& g = perf->recognizer().gestures()[i];
    const float st = perf->started_at(int(i));
    if (g.motion == Motion::kStand) continue;
    CHECK(st >= g.recognized_at - 1e-4f);
    if (i == 0) CHECK(st - g.recognized_at <= 1.0f / rate + 1e-4f);
  }
  CHECK(perf->paused_time() > 0.0f);
}

TEST_CASE("doodle: the performer allocates nothing per frame") {
  const CharacterModel model = model_for(content::humanoid_skeleton());
  SketchSynth s(77);
  s.set_style({});
  s.add_random(8);
  const std::vector<SketchPoint> pts = s.sample();
  std::string err;
  auto method = make_doodle_performer(model.skeleton(), {}, err);
  Character c(model, std::move(method));
  CHECK(anima::test::allocation_counter_works());
  const long before = anima::test::allocation_count();
  size_t fed = 0;
  for (float t = 0.0f; t < pts.back().t + 1.0f; t += 1.0f / 60.0f) {
    while (fed < pts.size() && pts[fed].t <= t) ++fed;
    SketchTask sketch{std::span<const SketchPoint>(pts.data(), fed), fed == pts.size()};
    c.update(1.0f / 60.0f, Task(sketch));
  }
  CHECK(anima::test::allocation_count() == before);
}

TEST_CASE("doodle: an imported CMU skeleton walks and jumps with its feet on the sketch") {
  const std::string path = anima::test::motiondata_dir() + "/cmu/cmu_02_01_walk.bvh";
  if (!std::filesystem::exists(path)) ANIMA_SKIP("no CMU capture at " + path);
  bake::BvhOptions o;
  o.unit_scale = 0.056444f;
  auto asset = bake::import_bvh(path, o);
  REQUIRE(asset);
  const CharacterModel model = model_for(asset->skeleton);
  const std::vector<SketchPoint> pts = glyphs({Motion::kWalk, Motion::kWalk, Motion::kJump});
  DoodlePerformer* perf = nullptr;
  const Run r = perform(model, pts, true, &perf);
  REQUIRE(r.finite);
  const auto gs = perf->recognizer().gestures();
  REQUIRE(gs.size() >= 3);
  const float land = gs.back().end.x - gs[0].start.x;
  CHECK(std::fabs(std::max(r.ankle[0].back().z, r.ankle[1].back().z) - land) < 0.04f);
  CHECK(skate_cm(r) < 0.5);
}

TEST_CASE("doodle: a host that hands a new, shorter sketch starts the performance over") {
  const CharacterModel model = model_for(content::humanoid_skeleton());
  const std::vector<SketchPoint> a = glyphs({Motion::kWalk, Motion::kWalk, Motion::kJump});
  const std::vector<SketchPoint> b = glyphs({Motion::kHop}, 9);
  std::string err;
  auto method = make_doodle_performer(model.skeleton(), {}, err);
  DoodlePerformer* perf = method.get();
  Character c(model, std::move(method));
  const SketchTask sketch_a{a, true}, sketch_b{b, true};
  for (int f = 0; f < 120; ++f) REQUIRE(c.update(1.0f / 60.0f, Task(sketch_a)).ok());
  CHECK(perf->recognizer().gestures().size() == 4);  // walk, walk, stand (feet together), jump
  bool hopped = false;
  for (int f = 0; f < 240; ++f) {
    REQUIRE(c.update(1.0f / 60.0f, Task(sketch_b)).ok());
    if (perf->current() >= 0 && perf->recognizer().gestures()[size_t(perf->current())].motion == Motion::kHop)
      hopped = true;
  }
  CHECK(perf->recognizer().gestures().size() == 1);
  CHECK(hopped);
}

// ---- The drawn character (character_sketch.h) ----

TEST_CASE("doodle: a drawn character's armature, whatever the proportions and the stroke order") {
  using L = Link;
  const std::array<L, kLinkCount> orders[] = {
      {L::kHead, L::kTorso, L::kUpperArm, L::kLowerArm, L::kUpperLeg, L::kLowerLeg, L::kFoot},
      {L::kFoot, L::kLowerLeg, L::kUpperLeg, L::kTorso, L::kHead, L::kLowerArm, L::kUpperArm},
      {L::kTorso, L::kFoot, L::kHead, L::kUpperLeg, L::kLowerArm, L::kLowerLeg, L::kUpperArm},
  };
  const float shapes[][2] = {{1.0f, 1.0f}, {1.35f, 0.8f}, {0.7f, 1.25f}};
  for (int k = 0; k < 3; ++k) {
    const auto strokes = draw_character(orders[k], shapes[k][0], shapes[k][1], true, uint64_t(20 + k));
    SketchedCharacter c;
    const std::string err = build_character(strokes, {}, c);
    INFO("character ", k, ": ", err);
    REQUIRE(err.empty());
    // Every link found its own stroke.
    for (int l = 0; l < kLinkCount; ++l) CHECK(orders[k][size_t(c.stroke_of[size_t(l)])] == Link(l));
    // The reference pose: bones vertical, feet horizontal; bone lengths are the sketch's.
    const Skeleton& s = c.skeleton;
    std::vector<Transform> m(size_t(s.joint_count()));
    fk_transforms(s, s.rest_pose(), m);
    auto at = [&](const char* n) { return m[size_t(s.find(n))].translation; };
    const glm::vec2 knee = c.joints[4], hip = c.joints[3], ankle = c.joints[5];
    CHECK(glm::length(at("LeftUpLeg") - at("LeftLeg")) == doctest::Approx(glm::length(knee - hip)).epsilon(1e-3));
    CHECK(glm::length(at("LeftLeg") - at("LeftFoot")) == doctest::Approx(glm::length(ankle - knee)).epsilon(1e-3));
    CHECK(std::fabs(at("LeftUpLeg").z - at("LeftFoot").z) < 1e-4f);
    CHECK(std::fabs(at("LeftFoot").y - at("LeftToeEnd").y) < 1e-4f);
    CHECK(at("LeftToeEnd").z > at("LeftFoot").z);  // facing +Z, the toe's side of the sketch
    CHECK(at("LeftUpLeg").x > 0.0f);
    CHECK(at("RightUpLeg").x < 0.0f);
    CHECK(at("head").y > at("neck").y);
    CHECK(at("waist").y > at("pelvis").y);
    CHECK(at("upper_back").y > at("waist").y);
    // The joints sit where the drawing's links meet: the knee within 3 cm of the drawn knee.
    CHECK(glm::length(knee - (glm::vec2(0.0f, 0.09f * shapes[k][0]) +
                              0.43f * shapes[k][0] * glm::vec2(std::sin(0.2094f), std::cos(0.2094f)))) < 0.03f);
    // Annotations: the eye and the hat on the head, the sole on the foot; they are drawn.
    REQUIRE(c.annotation_link.size() == 3);
    CHECK(Link(c.annotation_link[0]) == Link::kHead);
    CHECK(Link(c.annotation_link[1]) == Link::kHead);
    CHECK(Link(c.annotation_link[2]) == Link::kFoot);
    int notes = 0;
    for (const auto& d : c.drawings) notes += d.annotation;
    CHECK(notes == 4);  // the sole on both feet
    // The strokes move rigidly onto their bones: the head's (all in the neck's frame) keeps its
    // point-to-point distances.
    const auto& head = c.drawings[0];
    const auto& drawn = strokes[size_t(c.stroke_of[size_t(Link::kHead)])];
    REQUIRE(head.local.size() == drawn.size());
    for (size_t i = 1; i < drawn.size(); ++i)
      CHECK(glm::length(head.local[i] - head.local[i - 1]) == doctest::Approx(glm::length(drawn[i] - drawn[i - 1])).epsilon(1e-3));
  }
}

TEST_CASE("doodle: bad character sketches give one-line errors") {
  const std::array<Link, kLinkCount> order = {Link::kHead, Link::kTorso, Link::kUpperArm, Link::kLowerArm,
                                              Link::kUpperLeg, Link::kLowerLeg, Link::kFoot};
  const auto good = draw_character(order, 1.0f, 1.0f, false, 5);
  SketchedCharacter c;
  auto fails = [&](std::vector<std::vector<glm::vec2>> strokes, const char* what) {
    const std::string e = build_character(strokes, {}, c);
    INFO(e);
    CHECK(e.find(what) != std::string::npos);
    CHECK(e.find('\n') == std::string::npos);
  };
  fails({good.begin(), good.begin() + 6}, "seven link strokes");
  auto dot = good;
  dot[3] = {glm::vec2(0.5f, 1.0f), glm::vec2(0.5f, 1.0f), glm::vec2(0.5f, 1.0f)};
  fails(dot, "degenerate");
  auto one = good;
  one[2] = {glm::vec2(0.5f, 1.0f)};
  fails(one, "degenerate");
  auto nan = good;
  nan[0][3].x = std::nanf("");
  fails(nan, "not finite");
  // Seven strokes in a row (a snake): no torso with three joints.
  std::vector<std::vector<glm::vec2>> snake;
  for (int k = 0; k < kLinkCount; ++k) snake.push_back({{0.3f * k, 0.0f}, {0.3f * k + 0.28f, 0.05f}});
  fails(snake, "three joints");
}

TEST_CASE("doodle: the doodle synthesis drives a drawn character: steps land on the arcs, jumps land") {
  const std::array<Link, kLinkCount> order = {Link::kFoot, Link::kLowerLeg, Link::kUpperLeg, Link::kTorso,
                                              Link::kHead, Link::kLowerArm, Link::kUpperArm};
  SketchedCharacter c;
  REQUIRE(build_character(draw_character(order, 1.2f, 0.9f, true, 9), {}, c).empty());
  const CharacterModel model = model_for(c.skeleton);
  const std::vector<SketchPoint> pts = glyphs({Motion::kWalk, Motion::kWalk, Motion::kStand, Motion::kJump, Motion::kFrontFlip});
  DoodlePerformer* perf = nullptr;
  const Run r = perform(model, pts, true, &perf);
  REQUIRE(r.finite);
  const auto gs = perf->recognizer().gestures();
  REQUIRE(gs.size() >= 4);
  const float x0 = gs[0].start.x;
  // After the second step one ankle is at its arc's end; the flip lands at its end.
  const float last = gs.back().end.x - x0;
  const float a0 = r.ankle[0].back().z, a1 = r.ankle[1].back().z;
  CHECK(std::min(std::fabs(a0 - last), std::fabs(a1 - last)) < 0.05f);
  CHECK(skate_cm(r) < 0.5);
  // Flight: the pelvis rises above its standing height during the jump.
  float top = 0.0f;
  for (const glm::vec3& p : r.pelvis) top = std::max(top, p.y);
  CHECK(top > r.pelvis.front().y + 0.2f);
}

TEST_CASE("doodle: the front handspring puts both hands on the ground while upside down") {
  const CharacterModel model = model_for(content::humanoid_skeleton());
  const std::vector<SketchPoint> pts = glyphs({Motion::kHandspring}, 31);
  DoodlePerformer* perf = nullptr;
  const Run r = perform(model, pts, true, &perf);
  REQUIRE(r.finite);
  REQUIRE(perf->recognizer().gestures().size() == 1);
  REQUIRE(perf->recognizer().gestures()[0].motion == Motion::kHandspring);
  // Re-run frame by frame to read the hands: the Run helper records ankles only.
  DoodleRig rig;
  std::string err;
  REQUIRE(DoodleRig::find(model.skeleton(), rig, err));
  REQUIRE(rig.arms[0].hand >= 0);
  Character& c = *r.character;
  c.set_root({0.0f, 0.0f}, 0.0f);
  perf->set_replay(true);
  SketchTask sketch{pts, true};
  int planted = 0, inverted = 0;
  float hand_x_min = 1e9f, hand_x_max = -1e9f;
  for (float t = 0.0f; t < pts.back().t + 1.0f; t += 1.0f / 60.0f) {
    REQUIRE(c.update(1.0f / 60.0f, Task(sketch)).ok());
    const glm::mat4 w = c.world_matrix();
    const glm::vec3 up = glm::mat3(w * c.model_matrices()[size_t(rig.pelvis)]) * glm::vec3(0, 1, 0);
    if (glm::normalize(up).y > -0.7f) continue;  // within 45 degrees of upside down
    ++inverted;
    bool both = true;
    for (int s = 0; s < 2; ++s) {
      const glm::vec3 h = glm::vec3(w * c.model_matrices()[size_t(rig.arms[s].hand)][3]);
      both = both && h.y < 0.06f && h.y > -0.01f;
      hand_x_min = std::min(hand_x_min, h.z), hand_x_max = std::max(hand_x_max, h.z);
    }
    planted += both;
  }
  CAPTURE(inverted);
  CAPTURE(planted);
  CHECK(inverted >= 3);
  CHECK(planted == inverted);              // every upside-down frame stands on both hands
  CHECK(hand_x_max - hand_x_min < 0.08f);  // and they stay put (forward direction)
}
