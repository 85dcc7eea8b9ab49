// Interpretation of a control motion by a segment database (Hsu, Gentry, Popovic 2004):
// ground-plane Procrustes alignment (Eq. 2), interpretation distance D (Eq. 1), continuity C
// (Eq. 4), the dynamic program of Eqs. 6-8 over legal (segment, duration) pairs with beam pruning,
// the constrained full-rate refinement of durations, and assembly of the source skeletal clips.
//
// Frame convention: an input of T + 1 frames spans times 0..T; a segment of duration d placed to
// end at frame t covers the closed interval [t - d, t], so consecutive segments share their
// boundary frame and C compares a tail and a head at the same instant. Everything here is
// deterministic. interpret() and refine() allocate their tables (they are offline solves); the
// streaming variant (stream.h) allocates only when created.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"
#include "anima/segments/database.h"

namespace anima::segments {

// Rotation about +Y by yaw (the architecture's convention: (x, z) -> (c x + s z, -s x + c z)),
// then a ground translation.
struct GroundTransform {
  float c = 1.0f, s = 0.0f;  // cos, sin of the yaw
  float tx = 0.0f, tz = 0.0f;
  float yaw() const;
  glm::vec3 apply(const glm::vec3& p) const {
    return {c * p.x + s * p.z + tx, p.y, -s * p.x + c * p.z + tz};
  }
};

// Eq. 2 in closed form: the ground transform M minimising ||x - M a||^2 over `count` points
// (x, a: count * 3 floats); returns that minimum, D of Eq. 1. Heights pass through unchanged.
float align_ground(const float* x, const float* a, int count, GroundTransform* out);
// Eq. 4 over `count` points.
float continuity(const float* tail, const float* head, int count);
// Uniform time resampling of a cloud track (in_frames x points x 3) to out_frames (>= 1) frames,
// linear between frames.
void resample_cloud(const float* in, int in_frames, int points, int out_frames, float* out);

// One chosen segment: `segment` stretched to [start, end] (frames at the solve's rate), placed by
// `transform`; `distance` is its D.
struct Placement {
  int segment = 0;
  int start = 0;
  int end = 0;
  GroundTransform transform;
  float distance = 0.0f;
};

struct Interpretation {
  std::vector<Placement> segments;
  double score = 0.0;       // Eq. 5
  float rate = 0.0f;        // frames per second of start / end
  uint64_t expanded = 0;    // cells expanded (live cells inside the beam)
  uint64_t evaluations = 0; // (cell, pair) candidates scored
  uint64_t cells = 0;       // cells that were reached (finite Q)
};

struct SolveOptions {
  float continuity_weight = 4.0f;  // k of Eq. 5
  // Beam width w (score units); <= 0 solves exactly. A cell at time t is expanded only when
  // Q < min_t Q + w.
  float beam_width = 0.0f;
};

// A database prepared for one solve rate: every legal (segment, duration) pair, duration d
// (frames at `rate`) within round(native +- stretch_seconds * rate) and >= 1, with the control
// resampled to d + 1 frames. Pairs are ordered by duration, then segment.
class Interpreter {
 public:
  static Result<Interpreter> create(const SegmentDatabase& db, float rate, float stretch_seconds);

  float rate() const { return rate_; }
  int pair_count() const { return int(pair_segment_.size()); }
  int min_duration() const { return min_d_; }
  int max_duration() const { return max_d_; }
  int control_points() const { return cp_; }
  int target_points() const { return tp_; }
  int pair_segment(int p) const { return pair_segment_[size_t(p)]; }
  int pair_duration(int p) const { return pair_duration_[size_t(p)]; }
  // The pair index of (segment, duration), or -1 when that duration is not legal.
  int find_pair(int segment, int duration) const;
  // D and M of pair p against the input window starting at frame `start` (d + 1 frames).
  float window(int p, const float* input, int start, GroundTransform* m) const;
  // The pair's target head (first frame) and tail (last frame), target_points * 3 floats.
  const float* head(int p) const;
  const float* tail(int p) const;
  // Pairs with duration d are [group_begin(d), group_begin(d + 1)).
  int group_begin(int d) const;

 private:
  float rate_ = 0.0f;
  int cp_ = 0, tp_ = 0, min_d_ = 0, max_d_ = 0;
  std::vector<int> pair_segment_, pair_duration_, control_offset_, group_;
  std::vector<float> control_;   // every pair's resampled control
  std::vector<float> ends_;      // per segment: head then tail
};

// Eqs. 6-8: the sequence of pairs covering input frames 0..frames-1 (control_points * 3 floats
// each, at the interpreter's rate) with the lowest score. Ties keep the first candidate found:
// predecessors in order of end time, then pair index. An error when no legal sequence covers the
// input exactly (it is shorter than every segment, for instance) or the input is not finite.
Result<Interpretation> interpret(const Interpreter& in, std::span<const float> input, int frames,
                                 const SolveOptions& options = {});

// The constrained full-rate refinement (Section 4.4): keeps the coarse solution's segment ids and
// moves every boundary within +- one coarse frame of its up-scaled position (durations staying
// legal at the full rate), minimising Eq. 5 exactly over those choices. `full` is a pairs table
// at the full rate, `input` the input at that rate.
Result<Interpretation> refine(const Interpreter& full, const Interpretation& coarse,
                              std::span<const float> input, int frames,
                              const SolveOptions& options = {});

// Downsampled solve followed by the refinement: the input at `full.rate()` is resampled to
// `coarse.rate()`, solved, and refined.
Result<Interpretation> interpret_multirate(const Interpreter& coarse, const Interpreter& full,
                                           std::span<const float> input, int frames,
                                           const SolveOptions& options = {});

// Assembled motion: one clip at the interpretation's rate (no root track: the root joint is in
// world space), per-frame annotations, and the placed, stretched target clouds.
struct Assembly {
  Clip clip;
  std::vector<uint8_t> annotations;  // per output frame
  std::vector<float> target;         // frames * target_points * 3 (before smoothing)
};

// Section 5: each chosen segment's source frames are stretched uniformly to its duration, the
// root joint placed by its transform, the pieces concatenated, and every joint curve adjusted
// linearly inside each segment so that neighbours meet at their boundary (translations at the
// midpoint, rotations at the slerp midpoint). `clips` is the clip set the database names, at the
// database rate; the interpretation must be at that rate too.
Result<Assembly> assemble(const SegmentDatabase& db, std::span<const Clip> clips,
                          const Interpretation& result, std::string name);

// Control from a ground path (Frenet frames): `points` are (x, z) pairs sampled uniformly at the
// control's rate; each frame becomes the left and right hip-like ground points at +- half
// `separation` along the path's left normal (x = +left of +z forward). Where the path does not
// move, the last direction is kept. Writes frames * 2 * 3 floats.
void control_from_path(std::span<const float> points, float separation, std::span<float> out);

}  // namespace anima::segments
