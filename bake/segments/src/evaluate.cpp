// Held-out reconstruction measurements (evaluate.h).
#include "anima/bake/segments/evaluate.h"

#include <cmath>

namespace anima::bake::segments {

Result<Reconstruction> evaluate(const as::SegmentDatabase& db, const Skeleton& db_skeleton,
                                std::span<const Clip> clips, const as::Interpretation& result,
                                const Skeleton& real_skeleton, const Clip& real,
                                const Skeleton* leader_skeleton, const Clip* leader) {
  auto a = as::assemble(db, clips, result, "interpreted");
  if (!a) return a.error();
  auto ej = find_effector_joints(db_skeleton);
  if (!ej) return ej.error();
  auto er = find_effector_joints(real_skeleton);
  if (!er) return er.error();
  const auto got = joint_track(db_skeleton, a->clip, ej->effectors());
  const auto want = joint_track(real_skeleton, real, er->effectors());
  const int frames = std::min(a->clip.frame_count(), real.frame_count());
  std::vector<double> per_frame(size_t(frames), 0.0);
  Reconstruction r;
  for (int f = 0; f < frames; ++f) {
    for (int k = 0; k < 4; ++k) {
      const float* p = &got[size_t(f * 12 + 3 * k)];
      const float* q = &want[size_t(f * 12 + 3 * k)];
      per_frame[size_t(f)] += std::sqrt(double(p[0] - q[0]) * (p[0] - q[0]) + double(p[1] - q[1]) * (p[1] - q[1]) +
                                        double(p[2] - q[2]) * (p[2] - q[2])) / 4.0;
    }
    r.effector_error += per_frame[size_t(f)] / frames;
  }
  std::vector<float> heading, fh, lh;
  if (leader && leader_skeleton) {
    heading = root_headings(real);
    const int root[1] = {0};
    fh = joint_track(real_skeleton, real, root);
    lh = joint_track(*leader_skeleton, *leader, root);
  }
  for (const as::Placement& p : result.segments) {
    double e = 0.0;
    int n = 0;
    for (int f = p.start; f <= std::min(p.end, frames - 1); ++f, ++n) e += per_frame[size_t(f)];
    r.segment_error.push_back(n ? e / n : 0.0);
    if (!heading.empty() && p.end < frames && p.end < leader->frame_count()) {
      const size_t a0 = size_t(p.start), n1 = size_t(p.end - p.start + 1);
      const uint32_t kind = dance_step_kind(std::span<const float>(fh).subspan(a0 * 3, n1 * 3),
                                            std::span<const float>(lh).subspan(a0 * 3, n1 * 3),
                                            std::span<const float>(heading).subspan(a0, n1));
      ++r.kinds_total;
      r.kinds_matched += kind == db.segments[size_t(p.segment)].label;
    }
  }
  r.assembly = std::move(*a);
  return r;
}

}  // namespace anima::bake::segments
