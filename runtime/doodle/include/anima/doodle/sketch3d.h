// Motion doodles in 3D (Thorne et al. 2004, §4.4): a sketch drawn over a rendered view of the
// scene from a fixed camera, each pen sample a ray into the world. Each gesture's start and end are
// found in the image (where the pen turns from going down to going up at a corner: the cusp
// between two arcs; a loop's smooth bottom, which moves against the direction of travel, is no
// end), back-projected onto the ground, and the rest of its samples onto the vertical plane V
// through them. The samples in V's frame (u along the gesture, v up) continue an unrolled 2D
// sketch that the 2D recognizer and performer process unchanged, so an arc drawn in perspective
// gets its true apex. The paper's 3D rules follow from this:
//   forward walking   u always runs from start to end, so every gesture travels forward;
//   in-place gestures start and end within in_place metres keep the last heading for V, so a
//                     stomp's strokes stay vertical on V (the stomp, not two slides);
//   foot offsets      the performer keeps the legs' lateral offsets from V, so left and right
//                     footfalls are distinct;
//   heading           the character turns to each gesture's direction over its first turn_length
//                     metres (place()), turning on its heel.
// Gestures drawn towards or away from the camera lose their vertical turns in the image and are
// not segmented (the paper's own limitation). Nothing allocates after construction.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "anima/character/task.h"
#include "anima/doodle/recognizer.h"
#include "anima/doodle/sketch_synth.h"

namespace anima::doodle {

struct PenRay {
  float t = 0.0f;
  glm::vec2 px{0.0f};           // image position, pixels, y down (segmentation)
  glm::vec3 origin{0.0f}, dir{0.0f, -1.0f, 0.0f};  // the pen's ray in the world (dir unit)
  bool first = false;           // first sample of a stroke (the pen was lifted before it)
};

// One gesture's place on the ground: V runs from `start` along `dir` for `length` metres; the
// unrolled sketch's x from x0 to x0 + length.
struct PathSegment {
  float x0 = 0.0f;
  glm::vec3 start{0.0f};
  glm::vec3 dir{1.0f, 0.0f, 0.0f};
  float length = 0.0f;
  float yaw = 0.0f;  // heading of dir (atan2(dir.x, dir.z))
};

struct Sketch3DParams {
  float hysteresis_px = 3.0f;  // image reversal that confirms a vertical direction change
  float corner_px = 5.0f;      // half-width of the turn measured at a cusp
  float corner_cos = 0.5f;     // a cusp turns by more than acos(this) (60 degrees) ...
  float corner_speed = 0.35f;  // ... or the pen slows below this fraction of its top speed there
  float in_place = 0.1f;       // m: start and end closer than this keep the last heading
  float turn_length = 0.3f;    // m of travel over which the heading turns to a new gesture
  float far = 50.0f;           // m along a ray above the horizon (it meets no ground)
  size_t max_points = 20000;
};

class Sketch3D {
 public:
  explicit Sketch3D(const Sketch3DParams& params = {});
  void reset();
  // Feeds one pen sample; a cusp finishes the gesture before it. Samples beyond max_points are
  // dropped.
  void add(const PenRay& r);
  // The pen is lifted: the gesture being drawn ends (complete() turns true until the next add).
  void end_stroke();

  // The unrolled 2D sketch (x along the path, y up), for the recognizer / a SketchTask.
  std::span<const SketchPoint> points() const { return points_; }
  // Each sample in the world: on V once its gesture is finished, on the ground before.
  std::span<const glm::vec3> world_points() const { return world_; }
  std::span<const PenRay> rays() const { return rays_; }
  std::span<const PathSegment> path() const { return path_; }
  bool complete() const { return complete_; }
  // Where a character at unrolled x stands on the ground, and its heading.
  void place(float x, glm::vec3& at, float& yaw) const;
  // The point of the world at unrolled sketch position (x, y): on V of the gesture holding x.
  glm::vec3 world_at(glm::vec2 sketch) const;

 private:
  bool is_corner(size_t m) const;
  glm::vec3 ground_point(const PenRay& r) const;
  void finish_gesture(size_t end);

  Sketch3DParams p_;
  std::vector<PenRay> rays_;
  std::vector<glm::vec3> world_;
  std::vector<SketchPoint> points_;
  std::vector<PathSegment> path_;
  size_t gesture_start_ = 0, ext_ = 0;
  int dir_ = 0;
  float unrolled_ = 0.0f;
  float max_speed_ = 0.0f;  // image px/s so far
  bool complete_ = false;
};

// A fixed pinhole camera for sketch files and the corpus: the image of a world point, and the
// ray of an image point. focal: pixels per unit of tan(angle).
struct PenCamera {
  glm::vec3 eye{0.0f, 6.0f, -10.0f};
  glm::vec3 target{0.0f, 0.5f, 0.0f};
  float focal = 1000.0f;
  glm::vec2 project(const glm::vec3& world) const;  // y down; behind the eye: far off-image
  PenRay ray(float t, const glm::vec3& through, bool first) const;
};

// 3D sketch files (docs/doodles.md): "t,x,y,z" per line, the world points (metres, y up, the
// ground at y = 0) the pen's rays pass through, e.g. on the image plane or on the scene; the rays
// start at the camera eye, given by a "# eye X Y Z" line (and "# target X Y Z" for the image's
// view direction, default the mean of the points). One header line, '#' comments, a blank line
// between strokes. Returns "" or a one-line error. At most kMaxSketchPoints points.
struct Sketch3DFile {
  PenCamera camera;
  std::vector<PenRay> rays;
};
std::string parse_sketch3d(std::string_view text, Sketch3DFile& out);

// Places a synthesized 2D sketch in the world (the 3D corpus, 3D sketch files, the game's demo):
// gesture k (labels[k]) on the vertical plane that starts where gesture k-1 ended, heading
// yaws[k] (the last entry repeats; an in-place stomp keeps the heading before it); the samples
// between gestures rest on the ground there. Returns (t, x, y, z) per sample.
std::vector<glm::vec4> place_sketch(std::span<const SketchPoint> points, std::span<const Label> labels,
                                    glm::vec3 start, std::span<const float> yaws);

// The motions of the 3D corpus: the paper's 3D subset (walks, jumps, leaps, flips) with the
// walk's tip-toe and stomp variants and the in-place stomp (the "stomp, not two slides" rule).
std::span<const Motion> motions_3d();
// The 3D corpus: per sketch a random style, `per_sketch` forward motions of motions_3d(), headings
// turning by up to +-0.5 rad between gestures about a base heading, a camera 8-14 m away looking
// across the path (azimuth within 35 degrees of side-on, 15-40 degrees down). Each sample becomes
// the camera's ray through its world point; Sketch3D maps them back and the recognizer runs on
// the unrolled sketch; labels are matched as in evaluate_corpus().
Evaluation evaluate_corpus_3d(uint64_t seed, int sketches, int per_sketch,
                              const RecognizerParams& params = {});

}  // namespace anima::doodle
