// Section 5: stretch, place and concatenate the source clips, then the linear boundary smoothing.
#include <algorithm>
#include <cmath>

#include "anima/segments/interpret.h"

namespace anima::segments {

Result<Assembly> assemble(const SegmentDatabase& db, std::span<const Clip> clips,
                          const Interpretation& result, std::string name) {
  if (result.segments.empty()) return make_error("segments: nothing to assemble");
  if (std::abs(result.rate - db.sample_rate) > 1e-3f * db.sample_rate) {
    return make_error("segments: assembly needs an interpretation at the database rate");
  }
  if (clips.empty()) return make_error("segments: no source clips");
  const int J = clips[0].joint_count();
  for (const Clip& c : clips) {
    if (c.joint_count() != J) return make_error("segments: source clips animate different skeletons");
  }
  const int frames = result.segments.back().end + 1;
  const int L = int(result.segments.size());
  const int tw = db.target_points * 3;
  // Every piece sampled with both of its boundary frames: piece i holds frames start..end.
  std::vector<std::vector<Transform>> pieces(static_cast<size_t>(L));
  Assembly a;
  a.annotations.assign(size_t(frames), 0);
  a.target.assign(size_t(frames) * tw, 0.0f);
  std::vector<float> stretched;
  for (int i = 0; i < L; ++i) {
    const Placement& pl = result.segments[size_t(i)];
    if (pl.segment < 0 || size_t(pl.segment) >= db.segments.size() || pl.end <= pl.start ||
        (i > 0 && pl.start != result.segments[size_t(i - 1)].end) || (i == 0 && pl.start != 0)) {
      return make_error("segments: the interpretation's segments do not tile its input");
    }
    const Segment& g = db.segments[size_t(pl.segment)];
    if (g.clip >= clips.size() || g.start + g.frames > uint32_t(clips[g.clip].frame_count())) {
      return make_error("segments: segment " + std::to_string(pl.segment) + " lies outside its clip");
    }
    const Clip& clip = clips[g.clip];
    const int n = pl.end - pl.start + 1;
    auto& piece = pieces[size_t(i)];
    piece.resize(size_t(n) * J);
    const glm::quat yaw = quat_from_yaw(pl.transform.yaw());
    stretched.resize(size_t(n) * tw);
    resample_cloud(g.target.data(), int(g.frames), db.target_points, n, stretched.data());
    for (int j = 0; j < n; ++j) {
      const double u = double(j) * (g.frames - 1) / (n - 1);
      std::span<Transform> pose(piece.data() + size_t(j) * J, size_t(J));
      clip_sample(clip, float((g.start + u) / clip.sample_rate()), pose);
      pose[0].translation = pl.transform.apply(pose[0].translation);
      pose[0].rotation = glm::normalize(yaw * pose[0].rotation);
      const int f = pl.start + j;
      a.annotations[size_t(f)] = g.annotations[size_t(std::lround(u))];
      for (int k = 0; k < db.target_points; ++k) {
        const float* p = &stretched[size_t(j) * tw + 3 * k];
        const glm::vec3 w = pl.transform.apply({p[0], p[1], p[2]});
        float* o = &a.target[size_t(f) * tw + 3 * k];
        o[0] = w.x, o[1] = w.y, o[2] = w.z;
      }
    }
  }
  // Linear smoothing: piece i gets an offset that runs linearly from `head` (at its first frame)
  // to `tail` (at its last), chosen so that neighbours meet at the midpoint of their jump.
  std::vector<Transform> head(size_t(L) * J), tail(size_t(L) * J);
  for (int i = 0; i + 1 < L; ++i) {
    const auto& a0 = pieces[size_t(i)];
    const auto& b0 = pieces[size_t(i + 1)];
    const size_t last = a0.size() - size_t(J);
    for (int j = 0; j < J; ++j) {
      const Transform& x = a0[last + size_t(j)];
      const Transform& y = b0[size_t(j)];
      const glm::vec3 mid = 0.5f * (x.translation + y.translation);
      const glm::quat qm = quat_slerp(x.rotation, y.rotation, 0.5f);
      tail[size_t(i) * J + j].translation = mid - x.translation;
      tail[size_t(i) * J + j].rotation = glm::normalize(qm * glm::conjugate(x.rotation));
      head[size_t(i + 1) * J + j].translation = mid - y.translation;
      head[size_t(i + 1) * J + j].rotation = glm::normalize(qm * glm::conjugate(y.rotation));
    }
  }
  std::vector<Transform> out(size_t(frames) * J);
  for (int i = 0; i < L; ++i) {
    const Placement& pl = result.segments[size_t(i)];
    const int n = pl.end - pl.start + 1;
    for (int f = 0; f < n; ++f) {
      const float lam = float(f) / float(n - 1);
      for (int j = 0; j < J; ++j) {
        const Transform& h = head[size_t(i) * J + j];
        const Transform& t = tail[size_t(i) * J + j];
        Transform v = pieces[size_t(i)][size_t(f) * J + j];
        v.translation += h.translation + (t.translation - h.translation) * lam;
        v.rotation = glm::normalize(quat_slerp(h.rotation, t.rotation, lam) * v.rotation);
        out[size_t(pl.start + f) * J + j] = v;
      }
    }
  }
  auto clip = Clip::create(std::move(name), db.sample_rate, J, std::move(out));
  if (!clip) return clip.error();
  a.clip = std::move(*clip);
  return a;
}

}  // namespace anima::segments
