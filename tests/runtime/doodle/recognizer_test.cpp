// Recognition: the DFA, every glyph, the labelled corpus on seeds not used for tuning, sketch files.
#define ANIMA_ALLOC_COUNTER_DEFINE
#include "../../alloc_counter.h"

#include <doctest/doctest.h>

#include <cstdio>
#include <string>

#include "anima/doodle/recognizer.h"
#include "anima/doodle/sketch_synth.h"

using namespace anima;
using namespace anima::doodle;

namespace {
Recognizer recognize_points(const std::vector<SketchPoint>& pts, const RecognizerParams& p = {}) {
  Recognizer r(p);
  for (const SketchPoint& q : pts) r.add_point(q);
  r.end_stroke();
  return r;
}
std::vector<const Gesture*> moving(const Recognizer& r) {
  std::vector<const Gesture*> out;
  for (const Gesture& g : r.gestures())
    if (g.motion != Motion::kStand) out.push_back(&g);
  return out;
}
}  // namespace

TEST_CASE("doodle: every gesture expression compiles to a DFA that accepts its glyph tokens") {
  for (const GestureClass& c : gesture_table()) {
    Dfa d;
    CHECK_MESSAGE(d.compile(c.regex), c.name);
  }
  Dfa loop;
  REQUIRE(loop.compile("[co]*o[co]*"));
  CHECK(loop.matches("oo"));
  CHECK(loop.matches("cooc"));
  CHECK(loop.matches("coooc"));
  CHECK_FALSE(loop.matches("cc"));
  CHECK_FALSE(loop.matches("oh"));
  Dfa alt;
  REQUIRE(alt.compile("(ef)+|g?h"));
  CHECK(alt.matches("efef"));
  CHECK(alt.matches("h"));
  CHECK(alt.matches("gh"));
  CHECK_FALSE(alt.matches("e"));
  Dfa bad;
  CHECK_FALSE(bad.compile("c(x"));
  CHECK_FALSE(bad.compile("(cc"));
}

TEST_CASE("doodle: each of the 18 glyphs, forward and backward, is recognized as its motion") {
  for (int m = 0; m < kMotionCount; ++m) {
    for (int back = 0; back < 2; ++back) {
      if (back && !motion_has_backward(Motion(m))) continue;
      SketchSynth s(uint64_t(100 + m * 2 + back));
      DrawStyle st;
      s.set_style(st);
      s.add(Motion(m), back != 0);
      const Recognizer r = recognize_points(s.sample());
      const auto g = moving(r);
      const Label& want = s.labels().back();
      REQUIRE_MESSAGE(!g.empty(), motion_name(Motion(m)));
      const Gesture& got = *g.back();
      INFO(motion_name(Motion(m)), " backward=", back, " tokens=", got.tokens.data(), " got ",
           motion_name(got.motion));
      CHECK(got.motion == Motion(m));
      if (motion_has_backward(Motion(m))) CHECK(got.backward == (back != 0));
      if (want.rotations > 0) CHECK(got.rotations == want.rotations);
    }
  }
}

TEST_CASE("doodle: parameters follow the sketch (start, end, apex, timing, height, apex ratio)") {
  SketchSynth s(5);
  s.set_style({});
  s.add(Motion::kJump);
  const std::vector<SketchPoint> pts = s.sample();
  const Recognizer r = recognize_points(pts);
  const auto g = moving(r);
  REQUIRE(g.size() == 1);
  const Gesture& j = *g[0];
  float ymax = 0.0f, tmax = 0.0f, xmax = 0.0f;
  for (const SketchPoint& p : pts)
    if (p.position.y > ymax) ymax = p.position.y, tmax = p.t, xmax = p.position.x;
  CHECK(j.height == doctest::Approx(ymax).epsilon(1e-4));
  CHECK(j.t_apex == doctest::Approx(tmax));
  CHECK(j.apex.x == doctest::Approx(xmax));
  CHECK(j.start.y < 0.04f);
  CHECK(j.end.y < 0.04f);
  CHECK(j.ascent() > 0.0f);
  CHECK(j.descent() > 0.0f);
  CHECK(j.ascent() + j.descent() == doctest::Approx(j.duration()));
  // The labelled glyph spans t0..t1; the recognized one leaves and meets the ground band (2.5 cm)
  // shortly after and before (the pen slows down near the ground).
  CHECK(std::fabs(j.t0 - s.labels()[0].t0) < 0.15f);
  CHECK(std::fabs(j.t1 - s.labels()[0].t1) < 0.15f);
  // Feasibility: a jump's COM apex is raised to leg length + clearance when drawn too low.
  const RecognizerParams p;
  CHECK(j.height + j.apex_offset >= p.leg_length + p.jump_clearance - 1e-4f);
}

TEST_CASE("doodle: rules: jump line, d_maxstep, apex ratio, feet together, pen still = stand") {
  SketchSynth s(9);
  s.set_style({});
  s.add(Motion::kWalk);
  s.add(Motion::kLeap);    // after a step: leap
  s.add(Motion::kStand);   // pen still 0.65-0.9 s
  s.add(Motion::kJump);    // feet together: jump
  s.add(Motion::kShuffleTwoFeet);
  s.add(Motion::kSkate);
  const Recognizer r = recognize_points(s.sample());
  std::string seq;
  for (const Gesture& g : r.gestures()) seq += std::string(motion_name(g.motion)) + " ";
  CHECK(seq == "walk leap stand jump two_foot_shuffle skate ");
}

TEST_CASE("doodle: a gesture is recognized while the sketch is drawn, as the pen lands") {
  SketchSynth s(11);
  s.set_style({});
  s.add(Motion::kWalk);
  s.add(Motion::kWalk);
  s.add(Motion::kFrontFlip);
  const std::vector<SketchPoint> pts = s.sample();
  Recognizer r;
  size_t seen = 0;
  for (const SketchPoint& p : pts) {
    r.add_point(p);
    if (r.gestures().size() > seen) {
      const Gesture& g = r.gestures()[seen];
      CHECK(g.recognized_at == p.t);
      CHECK(g.recognized_at - g.t1 < 1e-6f);  // completed by the landing sample itself
      ++seen;
    }
  }
  CHECK(seen == 3);
}

TEST_CASE("doodle: recognition allocates nothing per point after construction") {
  SketchSynth s(13);
  s.set_style(s.random_style());
  s.add_random(10);
  const std::vector<SketchPoint> pts = s.sample();
  Recognizer r;
  CHECK(anima::test::allocation_counter_works());
  const long before = anima::test::allocation_count();
  for (const SketchPoint& p : pts) r.add_point(p);
  r.end_stroke();
  const long after = anima::test::allocation_count();
  CHECK(after == before);
  CHECK(r.gestures().size() >= 10);
}

TEST_CASE("doodle: hostile points are dropped: NaN, time going backwards, beyond the cap") {
  RecognizerParams p;
  p.max_points = 100;
  Recognizer r(p);
  r.add_point({0.1f, {0.0f, 0.0f}});
  r.add_point({0.15f, {NAN, 0.0f}});
  r.add_point({0.05f, {0.1f, 0.0f}});
  CHECK(r.points().size() == 1);
  for (int i = 0; i < 200; ++i) r.add_point({0.2f + 0.01f * float(i), {0.001f * float(i), 0.0f}});
  CHECK(r.points().size() == 100);
  CHECK(r.dropped_points() == 2 + 101);
}

// The accuracy (docs/doodles.md): seed 1 was used while designing the glyphs and the
// thresholds; seeds 2 and up were not used for tuning. The target is 98% for every
// motion; on seeds 2-5 (300 sketches each) the worst motion measures 97.4-98.5% and all gestures
// 99.5-99.8% (docs/doodles.md has the matrices), so this test holds the floor that is met: 97%
// per motion and 99% over all gestures, at most one spurious gesture in 500.
TEST_CASE("doodle: corpus accuracy on held-out seeds") {
  for (uint64_t seed : {2ull, 3ull}) {
    const Evaluation ev = evaluate_corpus(seed, 300, 9);
    int right = 0;
    for (int m = 0; m < kMotionCount; ++m) {
      INFO("seed ", seed, " ", std::string(motion_name(Motion(m))));
      CHECK(ev.accuracy(m) >= 0.97);
      right += ev.counts[size_t(m)][size_t(m)];
    }
    CHECK(double(right) / ev.total >= 0.99);
    CHECK(ev.extra <= ev.total / 500);
  }
}

TEST_CASE("doodle: sketch files: header, comments, strokes, and clear errors") {
  SketchFile f;
  CHECK(parse_sketch("t,x,y\n0,0,0\n0.1,0.1,0.2\n\n0.5,1,0\n", f).empty());
  CHECK(f.points.size() == 3);
  CHECK(f.stroke_starts.size() == 2);
  CHECK(parse_sketch("", f) == "no points");
  CHECK(parse_sketch("t,x,y\n", f) == "no points");
  CHECK(parse_sketch("0,0,0\n0.1,nan,0\n", f).find("line 2") == 0);
  CHECK(parse_sketch("0,0,0\n0.1,inf,0\n", f).find("not finite") != std::string::npos);
  CHECK(parse_sketch("0.2,0,0\n0.1,1,0\n", f).find("backwards") != std::string::npos);
  CHECK(parse_sketch("0,0,0\n0.1,1\n", f).find("line 2") == 0);
  CHECK(parse_sketch("0,0,0\n0.1,1,2,3\n", f).find("line 2") == 0);
}
