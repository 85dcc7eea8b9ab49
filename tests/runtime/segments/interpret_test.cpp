// Example-based control at run time: Procrustes, the dynamic program against brute force, beam,
// refinement, assembly and the streaming variant, on hand-made arc databases.
#include <doctest/doctest.h>

#define ANIMA_ALLOC_COUNTER_DEFINE
#include "../../alloc_counter.h"

#include <functional>
#include <limits>
#include <random>

#include "anima/core/pose.h"
#include "anima/segments/interpret.h"
#include "anima/segments/stream.h"
#include "synthetic_db.h"

using namespace anima;
using namespace anima::segments;
using anima::test::ArcSpec;

namespace {

const std::vector<ArcSpec> kArcs = {{0.6f, 0.0f, 16}, {0.6f, 0.6f, 16}, {0.6f, -0.6f, 16}, {0.9f, 0.0f, 21}};

std::vector<int> ids(const Interpretation& r) {
  std::vector<int> v;
  for (const Placement& p : r.segments) v.push_back(p.segment);
  return v;
}

}  // namespace

TEST_CASE("segments: closed-form ground Procrustes recovers a rigid ground motion (Eq. 2)") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> a(30), x(30);
  for (float& v : a) v = u(rng);
  GroundTransform m0;
  m0.c = std::cos(0.7f), m0.s = std::sin(0.7f), m0.tx = 1.5f, m0.tz = -2.0f;
  for (int i = 0; i < 10; ++i) {
    const glm::vec3 p = m0.apply({a[3 * i], a[3 * i + 1], a[3 * i + 2]});
    x[3 * i] = p.x, x[3 * i + 1] = p.y, x[3 * i + 2] = p.z;
  }
  GroundTransform m;
  CHECK(align_ground(x.data(), a.data(), 10, &m) < 1e-8f);
  CHECK(m.yaw() == doctest::Approx(0.7f).epsilon(1e-4));
  CHECK(m.tx == doctest::Approx(1.5f).epsilon(1e-4));
  CHECK(m.tz == doctest::Approx(-2.0f).epsilon(1e-4));
  // Heights are not aligned: a vertical offset of 0.1 on every point costs 10 * 0.01.
  for (int i = 0; i < 10; ++i) x[3 * i + 1] += 0.1f;
  CHECK(align_ground(x.data(), a.data(), 10, nullptr) == doctest::Approx(0.1f).epsilon(1e-3));
  // The residual is the minimum: any other yaw does worse.
  GroundTransform other = m;
  other.c = std::cos(0.8f), other.s = std::sin(0.8f);
  float worse = 0.0f;
  for (int i = 0; i < 10; ++i) {
    const glm::vec3 p = other.apply({a[3 * i], a[3 * i + 1], a[3 * i + 2]});
    worse += (p.x - x[3 * i]) * (p.x - x[3 * i]) + (p.z - x[3 * i + 2]) * (p.z - x[3 * i + 2]) +
             (p.y - x[3 * i + 1]) * (p.y - x[3 * i + 1]);
  }
  CHECK(worse > 0.1f + 1e-3f);
}

TEST_CASE("segments: the dynamic program recovers a chained sequence and its boundaries") {
  const SegmentDatabase db = anima::test::arc_database(kArcs);
  auto in = Interpreter::create(db, 30.0f, 0.1f);
  REQUIRE(in.ok());
  CHECK(in->pair_count() == 4 * 7);  // +-3 frames around each native duration
  const std::vector<int> seq = {0, 1, 0, 2, 3}, dur = {15, 17, 14, 15, 20};
  const auto x = anima::test::chained_control(kArcs, seq, dur);
  const int frames = int(x.size() / 6);
  auto r = interpret(*in, x, frames, {});
  REQUIRE(r.ok());
  CHECK(ids(*r) == seq);
  int at = 0;
  for (size_t i = 0; i < seq.size(); ++i) {
    CHECK(r->segments[i].start == at);
    at += dur[i];
    CHECK(r->segments[i].end == at);
  }
  CHECK(r->score < 1e-5);
  CHECK(r->segments[0].transform.yaw() == doctest::Approx(0.3f).epsilon(1e-3));
  // Deterministic: the same call gives the same bits.
  auto again = interpret(*in, x, frames, {});
  REQUIRE(again.ok());
  CHECK(again->score == r->score);
}

TEST_CASE("segments: the dynamic program is optimal (Eq. 5 against every tiling)") {
  const std::vector<ArcSpec> small = {{0.2f, 0.0f, 5}, {0.25f, 0.8f, 6}, {0.2f, -0.5f, 5}};
  const SegmentDatabase db = anima::test::arc_database(small);
  auto in = Interpreter::create(db, 30.0f, 1.0f / 30.0f);
  REQUIRE(in.ok());
  std::mt19937 rng(11);
  std::normal_distribution<float> n(0.0f, 0.03f);
  auto x = anima::test::chained_control(small, {0, 1, 2, 0}, {4, 5, 3, 4});
  for (float& v : x) v += n(rng);
  const int frames = int(x.size() / 6), T = frames - 1;
  const float k = 2.0f;
  SolveOptions o;
  o.continuity_weight = k;
  auto r = interpret(*in, x, frames, o);
  REQUIRE(r.ok());
  // Brute force over every sequence of legal pairs covering 0..T.
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> best_seq;
  std::vector<int> seq;
  std::function<void(int, double, const float*)> rec = [&](int t, double score, const float* tail) {
    if (t == T) {
      if (score < best) best = score, best_seq = seq;
      return;
    }
    for (int p = 0; p < in->pair_count(); ++p) {
      const int d = in->pair_duration(p);
      if (t + d > T) continue;
      GroundTransform m;
      const double dist = in->window(p, x.data(), t, &m);
      float head[12], tl[12];
      for (int i = 0; i < 4; ++i) {
        const float* h = in->head(p) + 3 * i;
        const float* e = in->tail(p) + 3 * i;
        const glm::vec3 a = m.apply({h[0], h[1], h[2]}), b = m.apply({e[0], e[1], e[2]});
        head[3 * i] = a.x, head[3 * i + 1] = a.y, head[3 * i + 2] = a.z;
        tl[3 * i] = b.x, tl[3 * i + 1] = b.y, tl[3 * i + 2] = b.z;
      }
      const double c = tail ? k * continuity(tail, head, 4) : 0.0;
      seq.push_back(in->pair_segment(p));
      rec(t + d, score + dist + c, tl);
      seq.pop_back();
    }
  };
  rec(0, 0.0, nullptr);
  CHECK(r->score == doctest::Approx(best).epsilon(1e-4));
  CHECK(ids(*r) == best_seq);
}

TEST_CASE("segments: beam pruning keeps the exact answer when wide and prunes when narrow") {
  const SegmentDatabase db = anima::test::arc_database(kArcs);
  auto in = Interpreter::create(db, 30.0f, 0.1f);
  REQUIRE(in.ok());
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 0.02f);
  auto x = anima::test::chained_control(kArcs, {3, 1, 1, 0, 2, 0, 3}, {19, 16, 15, 16, 17, 14, 22});
  for (float& v : x) v += n(rng);
  const int frames = int(x.size() / 6);
  auto exact = interpret(*in, x, frames, {});
  REQUIRE(exact.ok());
  SolveOptions wide;
  wide.beam_width = 1e6f;
  auto w = interpret(*in, x, frames, wide);
  REQUIRE(w.ok());
  CHECK(w->score == exact->score);
  CHECK(ids(*w) == ids(*exact));
  SolveOptions narrow;
  narrow.beam_width = 0.05f;
  auto b = interpret(*in, x, frames, narrow);
  REQUIRE(b.ok());
  CHECK(b->score >= exact->score);
  CHECK(b->evaluations < exact->evaluations / 4);
  CHECK(ids(*b) == ids(*exact));  // a clear input: the narrow beam still finds it
}

TEST_CASE("segments: downsampled solve plus full-rate refinement finds the true boundaries") {
  const SegmentDatabase db = anima::test::arc_database(kArcs);
  auto coarse = Interpreter::create(db, 10.0f, 0.2f);
  auto full = Interpreter::create(db, 30.0f, 0.2f);
  REQUIRE(coarse.ok());
  REQUIRE(full.ok());
  const std::vector<int> seq = {0, 1, 3, 2, 0}, dur = {16, 13, 20, 17, 15};
  const auto x = anima::test::chained_control(kArcs, seq, dur);
  const int frames = int(x.size() / 6);
  auto r = interpret_multirate(*coarse, *full, x, frames, {});
  REQUIRE(r.ok());
  CHECK(ids(*r) == seq);
  int at = 0;
  for (size_t i = 0; i < seq.size(); ++i) {
    at += dur[i];
    CHECK(r->segments[i].end == at);  // the exact frame, which 10 Hz alone cannot express
  }
  CHECK(r->score < 1e-4);
  CHECK(r->rate == 30.0f);
}

TEST_CASE("segments: assembly places, stretches, smooths and annotates") {
  const SegmentDatabase db = anima::test::arc_database(kArcs);
  // The source clip: two joints, the root at the hip midpoint facing the heading.
  std::vector<Transform> keys;
  for (const Segment& s : db.segments) {
    for (uint32_t f = 0; f < s.frames; ++f) {
      const float* h = &s.control[size_t(f) * 6];
      Transform root;
      root.translation = {0.5f * (h[0] + h[3]), 0.9f, 0.5f * (h[2] + h[5])};
      root.rotation = quat_from_yaw(std::atan2(h[2] - h[5], -(h[0] - h[3])));  // left (x) x up
      Transform child;
      child.translation = {0.0f, 0.5f, 0.0f};
      keys.push_back(root);
      keys.push_back(child);
    }
  }
  auto clip = Clip::create("arcs", 30.0f, 2, keys);
  REQUIRE(clip.ok());
  auto in = Interpreter::create(db, 30.0f, 0.1f);
  REQUIRE(in.ok());
  const std::vector<int> seq = {0, 1, 2}, dur = {15, 18, 14};
  const auto x = anima::test::chained_control(kArcs, seq, dur);
  const int frames = int(x.size() / 6);
  auto r = interpret(*in, x, frames, {});
  REQUIRE(r.ok());
  std::vector<Clip> clips{*clip};
  auto a = assemble(db, clips, *r, "out");
  REQUIRE(a.ok());
  CHECK(a->clip.frame_count() == frames);
  double worst = 0.0;
  for (int f = 0; f < frames; ++f) {
    const glm::vec3 p = a->clip.frame(f)[0].translation;
    const float mx = 0.5f * (x[size_t(6 * f)] + x[size_t(6 * f + 3)]), mz = 0.5f * (x[size_t(6 * f + 2)] + x[size_t(6 * f + 5)]);
    worst = std::max(worst, double(std::hypot(p.x - mx, p.z - mz)));
  }
  CHECK(worst < 0.01);  // the root follows the input path
  // Annotations follow each segment's own frames: the first half of the first segment is a left
  // contact, the second half of the last a right contact.
  CHECK(a->annotations.front() == kLeftFootContact);
  CHECK(a->annotations.back() == kRightFootContact);
  // Smoothing closes a boundary jump: shift the second placement by 5 cm and the assembled root
  // still moves continuously (no step larger than the motion itself around the boundary).
  Interpretation shifted = *r;
  shifted.segments[1].transform.tx += 0.05f;
  auto s = assemble(db, clips, shifted, "out");
  REQUIRE(s.ok());
  const int b = shifted.segments[1].start;
  const float step = glm::length(s->clip.frame(b)[0].translation - s->clip.frame(b - 1)[0].translation);
  const float step2 = glm::length(s->clip.frame(b + 1)[0].translation - s->clip.frame(b)[0].translation);
  // The motion itself moves 4 cm a frame; an unsmoothed 5 cm jump would make one step 9 cm.
  CHECK(step < 0.045f);
  CHECK(step2 < 0.045f);
  // Refused: an interpretation that does not tile, and one at another rate.
  Interpretation gap = *r;
  gap.segments[1].start += 1;
  CHECK_FALSE(assemble(db, clips, gap, "x").ok());
  Interpretation slow = *r;
  slow.rate = 10.0f;
  CHECK_FALSE(assemble(db, clips, slow, "x").ok());
}

TEST_CASE("segments: bad inputs are errors, not crashes") {
  SegmentDatabase db = anima::test::arc_database(kArcs);
  auto in = Interpreter::create(db, 30.0f, 0.1f);
  REQUIRE(in.ok());
  std::vector<float> x(6 * 5, 0.0f);  // 4 intervals: shorter than every segment
  auto r = interpret(*in, x, 5, {});
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("no legal sequence") != std::string::npos);
  x.assign(6 * 40, 0.0f);
  x[17] = std::numeric_limits<float>::quiet_NaN();
  CHECK_FALSE(interpret(*in, x, 40, {}).ok());
  CHECK_FALSE(interpret(*in, x, 39, {}).ok());  // size mismatch
  db.segments[1].control.pop_back();
  CHECK_FALSE(Interpreter::create(db, 30.0f, 0.1f).ok());
  CHECK_FALSE(Interpreter::create(anima::test::arc_database(kArcs), 60.0f, 0.1f).ok());
}

TEST_CASE("segments: control from a path puts the hips either side of the direction of travel") {
  const std::vector<float> path = {0.0f, 0.0f, 0.0f, 0.1f, 0.0f, 0.2f};  // along +z
  std::vector<float> out(18);
  control_from_path(path, 0.2f, out);
  CHECK(out[6 + 0] == doctest::Approx(0.1f));   // left hip at +x
  CHECK(out[6 + 3] == doctest::Approx(-0.1f));  // right hip at -x
  CHECK(out[6 + 2] == doctest::Approx(0.1f));
}

TEST_CASE("segments: streaming commits what the offline solve chooses, without allocating") {
  const SegmentDatabase db = anima::test::arc_database(kArcs);
  auto in = Interpreter::create(db, 30.0f, 0.1f);
  REQUIRE(in.ok());
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.0f, 0.01f);
  auto x = anima::test::chained_control(kArcs, {0, 1, 3, 2, 0, 0, 1}, {15, 16, 20, 14, 15, 16, 15});
  for (float& v : x) v += n(rng);
  const int frames = int(x.size() / 6);
  auto exact = interpret(*in, x, frames, {});
  REQUIRE(exact.ok());
  // A lag longer than the input and no cap on live cells: exactly the offline answer.
  StreamOptions so;
  so.max_live = in->pair_count();
  so.lag = 1000;
  auto s = StreamingInterpreter::create(*in, so);
  REQUIRE(s.ok());
  for (int f = 0; f < frames; ++f) REQUIRE(s->push(std::span<const float>(&x[size_t(f) * 6], 6)) >= 0);
  s->finish();
  std::vector<Placement> got;
  Placement p;
  while (s->pop(p)) got.push_back(p);
  REQUIRE(got.size() == exact->segments.size());
  for (size_t i = 0; i < got.size(); ++i) {
    CHECK(got[i].segment == exact->segments[i].segment);
    CHECK(got[i].end == exact->segments[i].end);
  }
  // Live play: a beam, 16 live cells per row, the default lag (two of the longest segments).
  // Segments are committed while the input still streams, never more than lag + one segment
  // behind, and push() does not allocate.
  so.lag = 0;
  so.max_live = 16;
  so.solve.beam_width = 0.5f;
  auto live = StreamingInterpreter::create(*in, so);
  REQUIRE(live.ok());
  got.clear();
  got.reserve(64);
  int committed_early = 0, worst_lag = 0;
  const long before = anima::test::allocation_count();
  for (int f = 0; f < frames; ++f) {
    const int c = live->push(std::span<const float>(&x[size_t(f) * 6], 6));
    REQUIRE(c >= 0);
    committed_early += c;
    worst_lag = std::max(worst_lag, f - live->committed_frame());
    while (live->pop(p)) got.push_back(p);
  }
  live->finish();
  while (live->pop(p)) got.push_back(p);
  const long after = anima::test::allocation_count();
  CHECK(anima::test::allocation_counter_works());
  CHECK(after == before);
  CHECK(committed_early >= 4);
  CHECK(worst_lag <= live->lag() + in->max_duration());
  REQUIRE(got.size() == exact->segments.size());
  for (size_t i = 0; i < got.size(); ++i) {
    CHECK(got[i].segment == exact->segments[i].segment);
    CHECK(std::abs(got[i].end - exact->segments[i].end) <= 2);
    if (i > 0) CHECK(got[i].start == got[i - 1].end);
  }
  const float nan[6] = {0, 0, std::numeric_limits<float>::quiet_NaN(), 0, 0, 0};
  CHECK(live->push(nan) == -1);
}
