// Held-out evaluation of an interpretation against the real motion it should reproduce
// (docs/segments.md, "Measured"): end-effector error of the assembled skeletal motion, per
// segment, and, for dances, whether each chosen segment is the same kind of step as the real
// follower's over the same interval.
#pragma once

#include <vector>

#include "anima/bake/segments/build.h"
#include "anima/segments/interpret.h"

namespace anima::bake::segments {

struct Reconstruction {
  double effector_error = 0.0;         // metres, mean over frames and the four end effectors
  std::vector<double> segment_error;   // metres, per chosen segment
  int kinds_matched = 0, kinds_total = 0;  // dance only
  as::Assembly assembly;
};

// `result` at the database rate; `real` the held-out clip (its own skeleton) the control came
// from; for dances `leader` / `leader_skeleton` give the real leader (for the stance of the real
// step kind), else pass nullptr.
Result<Reconstruction> evaluate(const as::SegmentDatabase& db, const Skeleton& db_skeleton,
                                std::span<const Clip> clips, const as::Interpretation& result,
                                const Skeleton& real_skeleton, const Clip& real,
                                const Skeleton* leader_skeleton = nullptr, const Clip* leader = nullptr);

}  // namespace anima::bake::segments
