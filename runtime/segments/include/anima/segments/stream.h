// Streaming fixed-lag interpretation (beyond the paper, which solves offline): the dynamic
// program of interpret() run frame by frame as control arrives, committing a segment as soon as
// every live hypothesis's backpointer path passes through it (the paths have merged), or, at the
// latest, once it ended `lag` frames ago (then hypotheses that disagree are dropped).
//
// Per pushed frame it scores every legal pair ending at that frame against at most `max_live`
// predecessors per row (the lowest-scoring cells inside the beam): a fixed bound on work per
// frame, which is how the per-frame budget is expressed (deterministic, unlike a clock). create()
// allocates every buffer; push(), finish() and pop() never allocate.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "anima/core/result.h"
#include "anima/segments/interpret.h"

namespace anima::segments {

struct StreamOptions {
  SolveOptions solve;
  int lag = 0;        // frames at the interpreter's rate; 0: 2 * the longest duration
  int max_live = 16;  // predecessors expanded per row
  int queue = 256;    // committed placements held until pop()
};

class StreamingInterpreter {
 public:
  // `in` must outlive the stream.
  static Result<StreamingInterpreter> create(const Interpreter& in, const StreamOptions& options = {});

  // Appends one control frame (control_points * 3 floats); returns how many placements it
  // committed. A non-finite frame is refused (returns -1, nothing changes).
  int push(std::span<const float> frame);
  // End of input: commits the best path through the last frame that ends a segment.
  int finish();
  // The oldest committed placement not yet popped.
  bool pop(Placement& out);
  // Back to no input, keeping the buffers.
  void reset();

  int frames() const { return frames_; }
  int committed_frame() const { return frontier_time_; }  // end of the last committed segment
  uint64_t evaluations() const { return evaluations_; }
  uint64_t dropped() const { return dropped_; }  // placements lost to a full queue
  int lag() const { return lag_; }

 private:
  struct Cell {
    float q;
    int32_t back_time, back_pair;  // back_pair -1: from the frontier
  };
  size_t row(int t) const { return size_t(t % rows_); }
  // The first cell after the frontier on (t, p)'s path: returns its time and pair.
  void root_of(int t, int p, int& rt, int& rp) const;
  void commit(int t, int p);
  void filter_live(int from_time);
  void build_live(int t);

  const Interpreter* in_ = nullptr;
  StreamOptions o_;
  int P_ = 0, K_ = 0, cp_ = 0, rows_ = 0, lag_ = 0, frames_ = 0;
  int frontier_time_ = 0, frontier_pair_ = -1;
  std::vector<float> frontier_tail_;
  std::vector<Cell> cells_;             // rows_ * P
  std::vector<float> tails_;            // rows_ * P * K
  std::vector<GroundTransform> m_;      // rows_ * P
  std::vector<float> d_;                // rows_ * P
  std::vector<int32_t> live_;           // rows_ * max_live
  std::vector<int32_t> live_count_;     // rows_
  std::vector<float> input_;            // rows_ frames
  std::vector<float> window_;           // (max_duration + 1) frames, oldest first
  std::vector<int32_t> order_;          // scratch for build_live
  std::vector<Placement> queue_;
  size_t queue_head_ = 0, queue_size_ = 0;
  uint64_t evaluations_ = 0, dropped_ = 0;
};

}  // namespace anima::segments
