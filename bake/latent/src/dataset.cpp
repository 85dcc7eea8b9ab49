#include "anima/bake/latent/dataset.h"

#include <cmath>

#include "anima/latent/pose_vector.h"

namespace anima::bake::latent {

namespace {

// Rest rotations (root with its yaw removed) as a pose vector: the hemisphere reference.
std::vector<float> rest_reference(const Skeleton& skeleton) {
  std::vector<float> ref(static_cast<size_t>(anima::latent::pose_vector_size(skeleton.joint_count())));
  anima::latent::pose_to_vector(skeleton.rest_pose(), {}, ref);
  return ref;
}

void append_clip(const Clip& clip, const std::vector<float>& reference, Dataset& out) {
  const int joints = clip.joint_count();
  const int pd = out.pose_dim, vd = out.velocity_dim;
  const int n = clip.frame_count();
  std::vector<float> y(static_cast<size_t>(pd)), prev_y(static_cast<size_t>(pd));
  std::vector<float> ydot(static_cast<size_t>(vd));
  const float dt = 1.0f / clip.sample_rate();
  const auto track = clip.root_track();
  for (int f = 0; f < n; ++f) {
    // First frame: the rest hemisphere; afterwards: continuity with the previous frame.
    anima::latent::pose_to_vector(clip.frame(f), f == 0 ? std::span<const float>(reference)
                                                        : std::span<const float>(prev_y),
                                  y);
    for (float v : y) out.pose.push_back(v);
    if (f > 0) {
      glm::vec2 delta(0.0f);
      float yaw = 0.0f;
      if (!track.empty()) {
        const RootSample& a = track[static_cast<size_t>(f - 1)];
        const RootSample& b = track[static_cast<size_t>(f)];
        const float c = std::cos(a.yaw), s = std::sin(a.yaw);
        const glm::vec2 d = b.position - a.position;
        delta = glm::vec2(c * d.x - s * d.y, s * d.x + c * d.y);  // world -> a's heading frame
        yaw = b.yaw - a.yaw;
      }
      anima::latent::velocity_between(clip.frame(f - 1), clip.frame(f), delta, yaw, dt, ydot);
      for (float v : ydot) out.velocity.push_back(v);
    }
    prev_y = y;
  }
  (void)joints;
}

}  // namespace

Result<Dataset> build_dataset(const Skeleton& skeleton, std::span<const Clip> clips,
                              const DatasetOptions& options) {
  if (clips.empty()) return make_error("latent dataset: no clips");
  if (!(options.sample_rate > 0.0f) || options.sample_rate > 1000.0f) {
    return make_error("latent dataset: sample_rate must be in (0, 1000]");
  }
  const int joints = skeleton.joint_count();
  if (joints < 1) return make_error("latent dataset: empty skeleton");
  std::vector<Clip> prepared;
  for (const Clip& c : clips) {
    if (c.joint_count() != joints) {
      return make_error("latent dataset: clip '" + c.name() + "' has " +
                        std::to_string(c.joint_count()) + " joints, the skeleton " +
                        std::to_string(joints));
    }
    Clip p = c;
    if (std::abs(p.sample_rate() - options.sample_rate) > 1e-4f * options.sample_rate) {
      p = clip_resample(p, options.sample_rate);
    }
    p = clip_extract_root_motion(p);
    prepared.push_back(p);
    if (options.mirror) prepared.push_back(clip_mirror(p, skeleton, c.name() + "~mirror"));
  }
  long long total = 0;
  for (const Clip& c : prepared) total += c.frame_count();
  if (total > options.max_frames) {
    return make_error("latent dataset: " + std::to_string(total) + " frames (after " +
                      (options.mirror ? std::string("mirroring and ") : std::string()) +
                      "resampling) exceed max_frames " + std::to_string(options.max_frames) +
                      "; choose fewer or shorter clips");
  }
  if (total < 2) return make_error("latent dataset: fewer than 2 frames");

  Dataset out;
  out.joint_count = joints;
  out.sample_rate = options.sample_rate;
  out.pose_dim = anima::latent::pose_vector_size(joints);
  out.velocity_dim = anima::latent::velocity_vector_size(joints);
  const std::vector<float> reference = rest_reference(skeleton);
  for (size_t k = 0; k < prepared.size(); ++k) {
    const Clip& c = prepared[k];
    DatasetClip dc;
    dc.name = c.name();
    dc.start = out.frame_count;
    dc.count = c.frame_count();
    dc.mirrored = options.mirror && (k % 2 == 1);
    out.clips.push_back(dc);
    append_clip(c, reference, out);
    out.frame_count += c.frame_count();
  }
  for (double v : out.pose) {
    if (!std::isfinite(v)) return make_error("latent dataset: a pose value is not finite");
  }
  for (double v : out.velocity) {
    if (!std::isfinite(v)) return make_error("latent dataset: a velocity value is not finite");
  }
  return out;
}

}  // namespace anima::bake::latent
