// A sketch synthesizer: draws the glyph of any motion (docs/doodles.md shows them) as a pen would,
// for the labelled corpus that measures recognition accuracy, for the sketch files under
// content/doodles/ and for scripted sketches in tests and the game's headless screenshot.
//
// A drawing style fixes the pen speed (m/s), the glyph size, the slowing at the ends of strokes,
// the device sampling rate (30-240 Hz) and the jitter (smooth hand tremor plus per-sample
// digitizer noise). Everything is drawn from one seed, so a corpus is reproducible; the corpus
// used for tuning and the one used for evaluation use different seeds (docs/doodles.md).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "anima/character/task.h"
#include "anima/core/random.h"
#include "anima/doodle/recognizer.h"

namespace anima::doodle {

struct DrawStyle {
  float pen_speed = 1.2f;     // m/s along the glyph
  float size = 1.0f;          // glyph size multiplier
  float end_slowing = 0.5f;   // 0: constant speed; 1: the pen stops at each stroke end
  float rate = 120.0f;        // Hz, device sampling rate
  float tremor = 0.002f;      // m, amplitude of the smooth wobble
  float noise = 0.0005f;      // m, per-sample noise
};

// One labelled gesture of a synthesized sketch.
struct Label {
  Motion motion = Motion::kWalk;
  bool backward = false;
  int rotations = 0;
  float t0 = 0.0f, t1 = 0.0f;
};

class SketchSynth {
 public:
  explicit SketchSynth(uint64_t seed);
  // A random style within the corpus ranges (speed 0.6-2.0 m/s, size 0.8-1.25, rate 30-240 Hz,
  // tremor 0-4 mm, noise 0-1 mm, end slowing 0.7-0.95: pens slow down at
  // stroke ends and corners, which is what the 35% corner-speed rule relies on).
  DrawStyle random_style();
  void set_style(const DrawStyle& s) { style_ = s; }
  // Appends `motion`'s glyph where the pen is; rotations for flips (1 or 2; 0: random). Inserts a
  // stand (a 0.7 s pause) before a jump when the feet are apart and a walking step before a
  // leap when they are together, so the label is what the rules must say. Stand is a pause.
  void add(Motion motion, bool backward = false, int rotations = 0);
  // Appends a sequence of `count` random motions, from `from` (all 18 when empty), backward
  // variants at random when `backward`.
  void add_random(int count, std::span<const Motion> from = {}, bool backward = true);
  // Samples the drawn path at the style's rate (call once, after the adds).
  std::vector<SketchPoint> sample();

  const std::vector<Label>& labels() const { return labels_; }

 private:
  struct Knot {
    float t;
    glm::vec2 p;
  };
  float uniform(float a, float b);
  void path(const std::vector<glm::vec2>& pts, bool ease);
  void pause(float seconds);
  void line(float dx, float dy) { path({pen_, pen_ + glm::vec2(dx, dy)}, true); }
  void quarter(float dx, float dy);
  void dwell(float seconds);
  void arc(float len, float height, float apex_ratio, int loops, bool clockwise);

  SplitMix64 rng_;
  DrawStyle style_;
  std::vector<Knot> knots_;
  std::vector<Label> labels_;
  glm::vec2 pen_{0.0f};
  float time_ = 0.0f;
  bool feet_together_ = true;
};

// The labelled-corpus evaluation: `sketches` sketches of `per_sketch` random motions each, every
// sketch in its own random style, recognized and matched to the labels by time overlap.
struct Evaluation {
  // counts[label][recognized]: recognized in 0..kMotionCount-1, kMotionCount = unknown,
  // kMotionCount + 1 = missed (no gesture overlaps the label). A wrong travel direction counts
  // as unknown.
  std::vector<std::vector<int>> counts;
  int extra = 0;  // recognized gestures (not stands) that match no label
  int total = 0;
  double accuracy(int motion) const;
  double min_accuracy() const;
};
Evaluation evaluate_corpus(uint64_t seed, int sketches, int per_sketch,
                           const RecognizerParams& params = {});
// Adds one sketch's labels, matched to the recognized gestures by time overlap, to `ev`.
void score(const std::vector<Label>& labels, std::span<const Gesture> gestures, Evaluation& ev);

}  // namespace anima::doodle
