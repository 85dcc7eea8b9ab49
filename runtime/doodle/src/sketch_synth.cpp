// The sketch synthesizer and the corpus evaluation (sketch_synth.h).
#include "anima/doodle/sketch_synth.h"

#include <algorithm>
#include <cmath>

namespace anima::doodle {
namespace {
constexpr float kPi = 3.14159265358979f;
constexpr float kDeg = kPi / 180.0f;
}  // namespace

SketchSynth::SketchSynth(uint64_t seed) {
  uint64_t z = seed + 0x632BE59BD9B4E019ull;  // hash the seed so neighbouring seeds differ
  z = (z ^ (z >> 33)) * 0xFF51AFD7ED558CCDull;
  z = (z ^ (z >> 33)) * 0xC4CEB9FE1A85EC53ull;
  rng_.state = z ^ (z >> 33);
  knots_.push_back({0.0f, pen_});
}

float SketchSynth::uniform(float a, float b) {
  const uint64_t z = rng_.next();
  const float u = float(z >> 40) / float(1ull << 24);
  return a + (b - a) * u;
}

DrawStyle SketchSynth::random_style() {
  DrawStyle s;
  s.pen_speed = uniform(0.6f, 2.0f);
  s.size = uniform(0.8f, 1.25f);
  s.end_slowing = uniform(0.7f, 0.95f);
  s.rate = uniform(30.0f, 240.0f);
  s.tremor = uniform(0.0f, 0.004f);
  s.noise = uniform(0.0f, 0.001f);
  return s;
}

// Appends a dense polyline drawn at the style's pen speed; `ease` slows the pen at both ends.
void SketchSynth::path(const std::vector<glm::vec2>& pts, bool ease) {
  if (pts.size() < 2) return;
  std::vector<float> s(pts.size(), 0.0f);
  for (size_t i = 1; i < pts.size(); ++i) s[i] = s[i - 1] + glm::length(pts[i] - pts[i - 1]);
  const float total = s.back();
  if (total <= 0.0f) return;
  const float duration = total / style_.pen_speed;
  const float k = ease ? style_.end_slowing : 0.0f;
  const int steps = std::max(8, int(duration * 400.0f));
  size_t seg = 1;
  for (int i = 1; i <= steps; ++i) {
    const float tau = float(i) / float(steps);
    const float u = tau - k * std::sin(2.0f * kPi * tau) / (2.0f * kPi);
    const float target = u * total;
    while (seg + 1 < s.size() && s[seg] < target) ++seg;
    const float span = s[seg] - s[seg - 1];
    const float f = span > 0.0f ? std::clamp((target - s[seg - 1]) / span, 0.0f, 1.0f) : 1.0f;
    knots_.push_back({time_ + tau * duration, glm::mix(pts[seg - 1], pts[seg], f)});
  }
  time_ += duration;
  pen_ = pts.back();
}

void SketchSynth::pause(float seconds) {
  time_ += seconds;
  knots_.push_back({time_, pen_});
}

void SketchSynth::dwell(float seconds) {
  // The pen rests on the ground between gestures, creeping a little.
  const glm::vec2 to = pen_ + glm::vec2(uniform(-0.004f, 0.004f), 0.0f);
  time_ += seconds;
  knots_.push_back({time_, {to.x, std::max(0.0f, std::min(to.y, 0.01f))}});
  pen_ = knots_.back().p;
}

void SketchSynth::quarter(float dx, float dy) {
  std::vector<glm::vec2> pts;
  const glm::vec2 o = pen_;
  for (int i = 0; i <= 100; ++i) {
    const float t = float(i) / 100.0f;
    const float y = dy > 0.0f ? dy * std::sin(0.5f * kPi * t) : dy * (1.0f - std::cos(0.5f * kPi * t));
    pts.push_back(o + glm::vec2(dx * t, y));
  }
  path(pts, true);
}

void SketchSynth::arc(float len, float height, float a, int loops, bool clockwise) {
  std::vector<glm::vec2> pts;
  const glm::vec2 o = pen_;
  const float sgn = len < 0.0f ? -1.0f : 1.0f;
  const float L = std::fabs(len);
  const float r = loops > 0 ? uniform(0.12f, 0.2f) * std::min(1.2f, height / 1.1f) : 0.0f;
  const float u0 = 0.32f, u1 = 0.68f;
  for (int i = 0; i <= 600; ++i) {
    const float u = float(i) / 600.0f;
    const float x = u < 0.5f ? a * L * 2.0f * u : a * L + (1.0f - a) * L * (2.0f * u - 1.0f);
    glm::vec2 p(x, height * std::sin(kPi * u));
    if (loops > 0 && u > u0 && u < u1) {
      const float phi = 2.0f * kPi * float(loops) * (u - u0) / (u1 - u0);
      p += glm::vec2(r * std::sin(phi), (clockwise ? -1.0f : 1.0f) * r * (1.0f - std::cos(phi)));
    }
    pts.push_back(o + glm::vec2(sgn * p.x, p.y));
  }
  path(pts, true);
}

void SketchSynth::add(Motion m, bool backward, int rotations) {
  if (m == Motion::kJump && !feet_together_) add(Motion::kStand);
  if (m == Motion::kLeap && feet_together_) add(Motion::kWalk, backward);
  if (!motion_has_backward(m)) backward = false;
  const float s = backward ? -1.0f : 1.0f;
  const float z = style_.size;
  Label label{m, backward, 0, time_, 0.0f};
  auto angle_line = [&](float dy, float lo, float hi) {
    const float th = uniform(lo, hi) * kDeg;
    line(s * std::fabs(dy) / std::tan(th), dy);
  };
  bool ground_line = false;
  switch (m) {
    case Motion::kWalk:
    case Motion::kTipToe:
    case Motion::kStompWalk: {
      const float L = std::min(0.95f, uniform(0.35f, 0.8f) * z);
      const float H = std::min(0.31f, std::max(0.16f * L, uniform(0.1f, 0.3f) * z));
      const float a = m == Motion::kWalk     ? uniform(0.42f, 0.58f)
                      : m == Motion::kTipToe ? uniform(0.12f, 0.27f)
                                             : uniform(0.73f, 0.88f);
      arc(s * L, H, a, 0, false);
      break;
    }
    case Motion::kJump:
    case Motion::kLeap:
      if (uniform(0.0f, 1.0f) < 0.35f) {
        arc(s * std::max(1.4f, uniform(1.4f, 1.9f) * z), std::min(0.32f, uniform(0.2f, 0.3f) * z),
            uniform(0.4f, 0.6f), 0, false);
      } else {
        arc(s * uniform(0.5f, 1.4f) * z, std::max(0.45f, uniform(0.5f, 1.1f) * z), uniform(0.4f, 0.6f), 0, false);
      }
      break;
    case Motion::kFrontFlip:
    case Motion::kBackFlip: {
      label.rotations = rotations > 0 ? rotations : (uniform(0.0f, 1.0f) < 0.7f ? 1 : 2);
      arc(s * uniform(0.8f, 1.5f) * z, uniform(0.9f, 1.4f) * z, uniform(0.45f, 0.55f), label.rotations,
          m == Motion::kFrontFlip);
      break;
    }
    case Motion::kStiffLeg: {
      const float L = uniform(0.35f, 0.75f) * z;
      const float th = uniform(38.0f, 55.0f) * kDeg;
      const float H = std::min(0.34f, 0.5f * L * std::tan(th));
      line(s * H / std::tan(th), H);
      line(s * H / std::tan(th), -H);
      break;
    }
    case Motion::kInPlaceStomp: {
      const float H = uniform(0.15f, 0.35f) * z;
      line(uniform(-0.006f, 0.006f), H);
      line(uniform(-0.006f, 0.006f), -H);
      break;
    }
    case Motion::kShuffleOneFoot: {
      const float H = uniform(0.1f, 0.22f) * z;
      line(uniform(-0.01f, 0.01f), H);
      line(s * uniform(0.2f, 0.5f) * z, uniform(-0.01f, 0.01f));
      line(uniform(-0.01f, 0.01f), -(pen_.y));
      break;
    }
    case Motion::kShuffleTwoFeet:
    case Motion::kSkate: {
      const float L = m == Motion::kSkate ? uniform(1.3f, 2.2f) * z : std::min(0.8f, uniform(0.2f, 0.7f) * z);
      const float y = uniform(0.0f, 0.01f);
      line(0.0f, y - pen_.y);
      line(s * L, uniform(-0.005f, 0.005f));
      ground_line = true;
      break;
    }
    case Motion::kHop: {
      const float H = uniform(0.15f, 0.4f) * z;
      quarter(s * uniform(0.2f, 0.5f) * z, H);
      line(s * uniform(0.0f, 0.02f), -H);
      break;
    }
    case Motion::kMoonwalk: {
      const float H = uniform(0.15f, 0.35f) * z;
      line(s * uniform(-0.01f, 0.01f), H);
      quarter(s * uniform(0.25f, 0.6f) * z, -H);
      break;
    }
    case Motion::kFrontLayout: {
      const float H = uniform(0.35f, 0.7f) * z;
      angle_line(H, 40.0f, 58.0f);
      line(s * uniform(0.2f, 0.6f) * z, uniform(-0.01f, 0.01f));
      angle_line(-pen_.y, 40.0f, 58.0f);
      break;
    }
    case Motion::kFlipTwist: {
      const float H = uniform(0.45f, 0.8f) * z;
      const float v = uniform(0.45f, 0.6f) * H;
      angle_line(H, 40.0f, 58.0f);
      angle_line(v - H, 40.0f, 58.0f);
      angle_line(H - v, 40.0f, 58.0f);
      angle_line(-pen_.y, 40.0f, 58.0f);
      break;
    }
    case Motion::kButterfly: {
      const float H = uniform(0.3f, 0.6f) * z;
      const float v = uniform(0.45f, 0.6f) * H;
      quarter(s * uniform(0.5f, 1.2f) * H, H);
      quarter(s * uniform(0.5f, 1.2f) * (H - v), v - H);
      quarter(s * uniform(0.5f, 1.2f) * (H - v), H - v);
      quarter(s * uniform(0.5f, 1.2f) * H, -pen_.y);
      break;
    }
    case Motion::kHandspring: {
      const float H = uniform(0.3f, 0.6f) * z;
      angle_line(H, 40.0f, 58.0f);
      line(s * uniform(0.0f, 0.02f), -H);
      break;
    }
    case Motion::kStand:
      pause(uniform(0.65f, 0.9f));
      break;
    case Motion::kUnknown:
      return;
  }
  label.t1 = time_;
  if (m == Motion::kStand) {
    feet_together_ = true;
    return;
  }
  labels_.push_back(label);
  feet_together_ = motion_ends_feet_together(m);
  if (ground_line) {
    pause(uniform(0.18f, 0.35f));
  } else {
    dwell(uniform(0.0f, 0.06f));
  }
}

void SketchSynth::add_random(int count, std::span<const Motion> from, bool backward) {
  const int n = from.empty() ? kMotionCount : int(from.size());
  for (int i = 0; i < count; ++i) {
    const int k = std::min(n - 1, int(uniform(0.0f, float(n))));
    const Motion m = from.empty() ? Motion(k) : from[size_t(k)];
    add(m, backward && motion_has_backward(m) && uniform(0.0f, 1.0f) < 0.3f);
  }
}

std::vector<SketchPoint> SketchSynth::sample() {
  std::vector<SketchPoint> out;
  if (knots_.empty()) return out;
  // Smooth tremor: three sinusoids per axis.
  float f[6], ph[6];
  for (int i = 0; i < 6; ++i) f[i] = uniform(1.5f, 7.0f), ph[i] = uniform(0.0f, 2.0f * kPi);
  const float end = knots_.back().t;
  const float dt = 1.0f / std::clamp(style_.rate, 1.0f, 2000.0f);
  size_t k = 1;
  for (float t = uniform(0.0f, dt); t <= end + 1e-6f; t += dt) {
    while (k + 1 < knots_.size() && knots_[k].t < t) ++k;
    const Knot& a = knots_[k - 1];
    const Knot& b = knots_[std::min(k, knots_.size() - 1)];
    const float span = b.t - a.t;
    const float u = span > 0.0f ? std::clamp((t - a.t) / span, 0.0f, 1.0f) : 1.0f;
    glm::vec2 p = glm::mix(a.p, b.p, u);
    for (int i = 0; i < 3; ++i) {
      p.x += style_.tremor / 3.0f * std::sin(2.0f * kPi * f[i] * t + ph[i]);
      p.y += style_.tremor / 3.0f * std::sin(2.0f * kPi * f[i + 3] * t + ph[i + 3]);
    }
    p += glm::vec2(uniform(-style_.noise, style_.noise), uniform(-style_.noise, style_.noise));
    out.push_back({t, p});
  }
  return out;
}

double Evaluation::accuracy(int motion) const {
  int n = 0;
  for (int c : counts[size_t(motion)]) n += c;
  return n ? double(counts[size_t(motion)][size_t(motion)]) / n : 1.0;
}

double Evaluation::min_accuracy() const {
  double m = 1.0;
  for (int i = 0; i < kMotionCount; ++i) m = std::min(m, accuracy(i));
  return m;
}

void score(const std::vector<Label>& labels, std::span<const Gesture> gestures, Evaluation& ev) {
  if (ev.counts.empty()) ev.counts.assign(kMotionCount, std::vector<int>(kMotionCount + 2, 0));
  std::vector<bool> used(gestures.size(), false);
  for (const Label& l : labels) {
    int best = -1;
    float best_overlap = 0.0f;
    for (size_t g = 0; g < gestures.size(); ++g) {
      const Gesture& G = gestures[g];
      if (G.motion == Motion::kStand) continue;
      const float ov = std::min(l.t1, G.t1) - std::max(l.t0, G.t0);
      if (ov > best_overlap) best_overlap = ov, best = int(g);
    }
    int col = kMotionCount + 1;
    if (best >= 0) {
      used[size_t(best)] = true;
      const Gesture& G = gestures[size_t(best)];
      col = G.motion == Motion::kUnknown ? kMotionCount : int(G.motion);
      if (col < kMotionCount && motion_has_backward(l.motion) && G.backward != l.backward)
        col = kMotionCount;
    }
    ++ev.counts[size_t(l.motion)][size_t(col)];
    ++ev.total;
  }
  for (size_t g = 0; g < gestures.size(); ++g)
    if (!used[g] && gestures[g].motion != Motion::kStand) ++ev.extra;
}

Evaluation evaluate_corpus(uint64_t seed, int sketches, int per_sketch,
                           const RecognizerParams& params) {
  Evaluation ev;
  ev.counts.assign(kMotionCount, std::vector<int>(kMotionCount + 2, 0));
  Recognizer rec(params);
  for (int n = 0; n < sketches; ++n) {
    SketchSynth synth(seed * 1000003ull + uint64_t(n));
    synth.set_style(synth.random_style());
    synth.add_random(per_sketch);
    const std::vector<SketchPoint> pts = synth.sample();
    rec.reset();
    for (const SketchPoint& p : pts) rec.add_point(p);
    rec.end_stroke();
    score(synth.labels(), rec.gestures(), ev);
  }
  return ev;
}

}  // namespace anima::doodle
