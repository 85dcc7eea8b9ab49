#include "anima/core/clip.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>

#if defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2)
#include <emmintrin.h>
#define ANIMA_CLIP_SSE2 1
#else
#define ANIMA_CLIP_SSE2 0
#endif

namespace anima {
namespace {

// The block stores and the AoS scatter below rely on Transform being ten packed floats.
static_assert(sizeof(Transform) == 10 * sizeof(float));
static_assert(offsetof(Transform, rotation) == 3 * sizeof(float));
static_assert(offsetof(Transform, scale) == 7 * sizeof(float));
static_assert(sizeof(glm::quat) == 4 * sizeof(float));

// Corrected nlerp (clip.h): fast path while |dot| >= cos(15 deg), i.e. keys <= 30 deg apart.
constexpr float kFastDot = 0.96592583f;

// Remapped lerp parameter for corrected nlerp: t + (W^2 / 3) t (t - 1) (t - 1/2), with
// W^2 = acos(d)^2 ~ 2x + x^2 / 3 + 4x^3 / 45, x = 1 - d (the next term, 2x^4 / 35, is 1.1e-6 of
// W^2 at W = 15 deg, which moves the result by under 1e-9 rad). Derivation: slerp's weights
// sin((1-t)W), sin(tW) normalised to sum 1 give t + W^2/6 * t (1-t) (1-2t) + O(W^4).
inline float corrected_t(float t, float d) {
  const float x = 1.0f - d;
  const float w2 = x * (2.0f + x * (1.0f / 3.0f + x * (4.0f / 45.0f)));
  return t + (w2 * (1.0f / 3.0f)) * (t * (t - 1.0f) * (t - 0.5f));
}

// Scalar twin of the SIMD kernel: shortest-arc corrected nlerp, or exact slerp past 30 degrees.
inline glm::quat sample_rotation(const glm::quat& a, const glm::quat& b, float t) {
  float d = glm::dot(a, b);
  const glm::quat bb = d < 0.0f ? -b : b;
  d = std::fabs(d);
  if (!(d >= kFastDot)) return quat_slerp(a, b, t);
  const float u = corrected_t(t, d);
  const glm::quat q = a + (bb - a) * u;
  return q * (1.0f / std::sqrt(glm::dot(q, q)));
}

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Frame index and blend weight for `time`, clamped or wrapped. Works in double so that the cycle
// count of a looping clip is exact for any time a float can hold, and clamps that count so a huge
// or hostile time never overflows an int.
void locate(const Clip& clip, float time, int& f0, int& f1, float& w, int& cycles) {
  cycles = 0;
  const int n = clip.frame_count();
  if (n <= 1 || !std::isfinite(time)) {
    f0 = f1 = 0;
    w = 0.0f;
    return;
  }
  // The float duration() callers see, so that time == duration() starts cycle 1.
  const double duration = clip.duration();
  double t = time;
  if (clip.looping()) {
    constexpr double kMaxCycles = 1 << 30;
    // Multiplying by the precomputed inverse can round floor(t / duration) off by one at a cycle
    // boundary; the remainder test puts it back, so that t lands in [0, duration).
    double c = std::floor(t * clip.inverse_duration());
    if (c > -kMaxCycles && c < kMaxCycles) {
      const double r = t - c * duration;
      if (r < 0.0) c -= 1.0;
      else if (r >= duration) c += 1.0;
    }
    c = std::clamp(c, -kMaxCycles, kMaxCycles);
    cycles = static_cast<int>(c);
    t -= c * duration;
  }
  t = std::clamp(t, 0.0, duration);
  const double x = t * clip.sample_rate();
  if (!std::isfinite(x)) {
    f0 = f1 = 0;
    w = 0.0f;
    return;
  }
  f0 = std::min(static_cast<int>(x), n - 1);
  f1 = std::min(f0 + 1, n - 1);
  w = static_cast<float>(std::clamp(x - f0, 0.0, 1.0));
}

// Rotation of a ground vector (x, z) about +Y by `yaw`, the same rotation as quat_from_yaw(yaw):
// x' = c*x + s*z, z' = -s*x + c*z (so +Z turns towards +X for positive yaw).
glm::dvec2 rotate_yaw(const glm::dvec2& v, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * v.x + s * v.y, -s * v.x + c * v.y};
}

}  // namespace

Result<Clip> Clip::create(std::string name, float sample_rate, int joint_count,
                          std::vector<Transform> frames, std::vector<RootSample> root_track,
                          bool looping) {
  const std::string who = "clip '" + name + "'";
  if (!(sample_rate > 0.0f && sample_rate <= 1000.0f)) {
    return make_error(who + ": sample rate " + std::to_string(sample_rate) +
                      " Hz is outside (0, 1000]");
  }
  if (joint_count <= 0 || joint_count > Skeleton::kMaxJoints) {
    return make_error(who + ": joint count " + std::to_string(joint_count) + " is outside [1, " +
                      std::to_string(Skeleton::kMaxJoints) + "]");
  }
  if (frames.empty() || frames.size() % static_cast<size_t>(joint_count) != 0 ||
      frames.size() / joint_count > static_cast<size_t>(kMaxFrames)) {
    return make_error(who + ": " + std::to_string(frames.size()) +
                      " transforms is not a whole number of frames of " +
                      std::to_string(joint_count) + " joints (at most " +
                      std::to_string(kMaxFrames) + " frames)");
  }
  const int frame_count = static_cast<int>(frames.size() / joint_count);
  // A denormal rate passes the range check but overflows duration() to infinity, which would
  // turn the sampling arithmetic into NaN (found by fuzz-pack).
  if (!std::isfinite(static_cast<float>(frame_count - 1) / sample_rate)) {
    return make_error(who + ": sample rate is so small that " + std::to_string(frame_count) +
                      " frames last longer than a float can hold");
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    Transform& t = frames[i];
    const float len = glm::length(t.rotation);
    if (!finite(t.translation) || !finite(t.scale) || !std::isfinite(len) ||
        std::fabs(len - 1.0f) > 1e-3f) {
      return make_error(who + ": frame " + std::to_string(i / joint_count) + " joint " +
                        std::to_string(i % joint_count) +
                        " has a non-finite value or a non-unit rotation");
    }
    // Renormalize only what float rounding cannot explain, so that rebuilding a clip from an
    // existing one (the clip_* builders) keeps its rotations bit for bit.
    if (std::fabs(len - 1.0f) > 1e-6f) t.rotation /= len;
  }
  if (!root_track.empty()) {
    if (root_track.size() != frames.size() / joint_count) {
      return make_error(who + ": root track has " + std::to_string(root_track.size()) +
                        " samples for " + std::to_string(frame_count) + " frames");
    }
    for (const RootSample& r : root_track) {
      if (!std::isfinite(r.position.x) || !std::isfinite(r.position.y) || !std::isfinite(r.yaw)) {
        return make_error(who + ": root track has a non-finite sample");
      }
    }
  }
  Clip c;
  c.name_ = std::move(name);
  c.rate_ = sample_rate;
  c.frame_count_ = frame_count;
  c.joint_count_ = joint_count;
  c.looping_ = looping;
  c.duration_ = frame_count > 1 ? (frame_count - 1) / sample_rate : 0.0f;
  c.inv_duration_ = frame_count > 1 ? 1.0 / static_cast<double>(c.duration_) : 0.0;
  c.unit_scale_ = std::all_of(frames.begin(), frames.end(), [](const Transform& t) {
    return t.scale.x == 1.0f && t.scale.y == 1.0f && t.scale.z == 1.0f;
  });
  // Sampling layout: per frame, per block of four joints, one 4-lane row per component. Lanes past
  // the last joint hold the identity, so the kernel never branches on a partial block.
  const int blocks = (joint_count + 3) / 4;
  const int rows = c.unit_scale_ ? 7 : 10;
  c.soa_.assign(static_cast<size_t>(frame_count) * blocks * rows * 4, 0.0f);
  for (int f = 0; f < frame_count; ++f) {
    for (int b = 0; b < blocks; ++b) {
      float* block = c.soa_.data() + (static_cast<size_t>(f) * blocks + b) * rows * 4;
      for (int lane = 0; lane < 4; ++lane) {
        const int j = 4 * b + lane;
        const Transform t = j < joint_count ? frames[static_cast<size_t>(f) * joint_count + j]
                                            : Transform::identity();
        const float v[10] = {t.translation.x, t.translation.y, t.translation.z,
                             t.rotation.x,    t.rotation.y,    t.rotation.z,
                             t.rotation.w,    t.scale.x,       t.scale.y,
                             t.scale.z};
        for (int r = 0; r < rows; ++r) block[r * 4 + lane] = v[r];
      }
    }
  }
  c.frames_ = std::move(frames);
  c.root_ = std::move(root_track);
  return c;
}

std::span<const Transform> Clip::frame(int f) const {
  assert(f >= 0 && f < frame_count_);
  return std::span<const Transform>(frames_).subspan(static_cast<size_t>(f) * joint_count_,
                                                     joint_count_);
}

namespace {

#if ANIMA_CLIP_SSE2
// Interpolates one block of four joints from the SoA rows at a and b (weight w) into `dst`, four
// packed Transforms. Returns a lane mask of the joints whose keys are over 30 degrees apart, which
// the caller redoes with the exact slerp.
inline int sample_block(const float* a, const float* b, bool unit_scale, __m128 w, __m128 u_coef,
                        Transform* dst) {
  const __m128 sign_mask = _mm_set1_ps(-0.0f);
  const __m128 one = _mm_set1_ps(1.0f);
  auto lerp = [&](int row) {
    const __m128 x = _mm_loadu_ps(a + 4 * row);
    const __m128 y = _mm_loadu_ps(b + 4 * row);
    return _mm_add_ps(x, _mm_mul_ps(_mm_sub_ps(y, x), w));
  };
  const __m128 tx = lerp(0), ty = lerp(1), tz = lerp(2);
  const __m128 ax = _mm_loadu_ps(a + 12), ay = _mm_loadu_ps(a + 16);
  const __m128 az = _mm_loadu_ps(a + 20), aw = _mm_loadu_ps(a + 24);
  __m128 bx = _mm_loadu_ps(b + 12), by = _mm_loadu_ps(b + 16);
  __m128 bz = _mm_loadu_ps(b + 20), bw = _mm_loadu_ps(b + 24);
  __m128 d = _mm_add_ps(_mm_add_ps(_mm_mul_ps(ax, bx), _mm_mul_ps(ay, by)),
                        _mm_add_ps(_mm_mul_ps(az, bz), _mm_mul_ps(aw, bw)));
  // Shortest arc: flip b's sign where the dot is negative (no branch), then |d|.
  const __m128 flip = _mm_and_ps(d, sign_mask);
  bx = _mm_xor_ps(bx, flip);
  by = _mm_xor_ps(by, flip);
  bz = _mm_xor_ps(bz, flip);
  bw = _mm_xor_ps(bw, flip);
  d = _mm_andnot_ps(sign_mask, d);
  const int slow = _mm_movemask_ps(_mm_cmplt_ps(d, _mm_set1_ps(kFastDot)));
  // u = corrected_t(w, d) = w + (W^2 / 3) * u_coef, u_coef = w (w - 1) (w - 1/2).
  const __m128 x = _mm_sub_ps(one, d);
  __m128 w2 = _mm_add_ps(_mm_set1_ps(1.0f / 3.0f), _mm_mul_ps(x, _mm_set1_ps(4.0f / 45.0f)));
  w2 = _mm_mul_ps(x, _mm_add_ps(_mm_set1_ps(2.0f), _mm_mul_ps(x, w2)));
  const __m128 u = _mm_add_ps(w, _mm_mul_ps(_mm_mul_ps(w2, _mm_set1_ps(1.0f / 3.0f)), u_coef));
  __m128 qx = _mm_add_ps(ax, _mm_mul_ps(_mm_sub_ps(bx, ax), u));
  __m128 qy = _mm_add_ps(ay, _mm_mul_ps(_mm_sub_ps(by, ay), u));
  __m128 qz = _mm_add_ps(az, _mm_mul_ps(_mm_sub_ps(bz, az), u));
  __m128 qw = _mm_add_ps(aw, _mm_mul_ps(_mm_sub_ps(bw, aw), u));
  const __m128 len2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(qx, qx), _mm_mul_ps(qy, qy)),
                                 _mm_add_ps(_mm_mul_ps(qz, qz), _mm_mul_ps(qw, qw)));
  // IEEE sqrt and division (not rsqrt, whose bits differ between CPU vendors).
  const __m128 inv = _mm_div_ps(one, _mm_sqrt_ps(len2));
  qx = _mm_mul_ps(qx, inv);
  qy = _mm_mul_ps(qy, inv);
  qz = _mm_mul_ps(qz, inv);
  qw = _mm_mul_ps(qw, inv);
  __m128 sx = one, sy = one, sz = one;
  if (!unit_scale) {
    sx = lerp(7);
    sy = lerp(8);
    sz = lerp(9);
  }
  // SoA rows to four packed Transforms (10 floats each): transpose (tx ty tz qx), (qy qz qw sx)
  // and (sy sz - -), then store 4 + 4 + 2 floats per joint.
  __m128 r0 = tx, r1 = ty, r2 = tz, r3 = qx;
  _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
  __m128 p0 = qy, p1 = qz, p2 = qw, p3 = sx;
  _MM_TRANSPOSE4_PS(p0, p1, p2, p3);
  const __m128 lo = _mm_unpacklo_ps(sy, sz);  // sy0 sz0 sy1 sz1
  const __m128 hi = _mm_unpackhi_ps(sy, sz);  // sy2 sz2 sy3 sz3
  // Each joint's ten floats are addressed through its own Transform.
  float* d0 = reinterpret_cast<float*>(&dst[0]);
  float* d1 = reinterpret_cast<float*>(&dst[1]);
  float* d2 = reinterpret_cast<float*>(&dst[2]);
  float* d3 = reinterpret_cast<float*>(&dst[3]);
  _mm_storeu_ps(d0, r0);
  _mm_storeu_ps(d0 + 4, p0);
  _mm_storel_pi(reinterpret_cast<__m64*>(d0 + 8), lo);
  _mm_storeu_ps(d1, r1);
  _mm_storeu_ps(d1 + 4, p1);
  _mm_storeh_pi(reinterpret_cast<__m64*>(d1 + 8), lo);
  _mm_storeu_ps(d2, r2);
  _mm_storeu_ps(d2 + 4, p2);
  _mm_storel_pi(reinterpret_cast<__m64*>(d2 + 8), hi);
  _mm_storeu_ps(d3, r3);
  _mm_storeu_ps(d3 + 4, p3);
  _mm_storeh_pi(reinterpret_cast<__m64*>(d3 + 8), hi);
  return slow;
}
#endif

}  // namespace

void clip_sample(const Clip& clip, float time, std::span<Transform> out) {
  assert(out.size() == static_cast<size_t>(clip.joint_count()));
  const size_t joints = std::min(out.size(), static_cast<size_t>(clip.joint_count()));
  // A release build handed a longer span fills the rest with the identity (no out-of-bounds read).
  for (size_t j = joints; j < out.size(); ++j) out[j] = Transform::identity();
  if (joints == 0) return;
  int f0, f1, cycles;
  float w;
  locate(clip, time, f0, f1, w, cycles);
  const auto a = clip.frame(f0);
  const auto b = clip.frame(f1);
#if ANIMA_CLIP_SSE2
  const size_t stride = static_cast<size_t>(clip.sample_frame_stride());
  const size_t block_floats = static_cast<size_t>(clip.sample_block_floats());
  const float* sa = clip.sample_stream().data() + static_cast<size_t>(f0) * stride;
  const float* sb = clip.sample_stream().data() + static_cast<size_t>(f1) * stride;
  const bool unit_scale = clip.unit_scale();
  const __m128 w4 = _mm_set1_ps(w);
  const __m128 u_coef = _mm_set1_ps(w * (w - 1.0f) * (w - 0.5f));
  const size_t full = joints / 4;
  for (size_t blk = 0; blk < full; ++blk) {
    const int slow = sample_block(sa + blk * block_floats, sb + blk * block_floats, unit_scale,
                                  w4, u_coef, out.data() + blk * 4);
    if (slow != 0) [[unlikely]] {
      for (size_t lane = 0; lane < 4; ++lane) {
        const size_t j = blk * 4 + lane;
        if (slow & (1 << lane)) out[j].rotation = quat_slerp(a[j].rotation, b[j].rotation, w);
      }
    }
  }
  if (const size_t rest = joints - full * 4; rest != 0) {
    Transform tail[4];
    const int slow = sample_block(sa + full * block_floats, sb + full * block_floats, unit_scale,
                                  w4, u_coef, tail);
    for (size_t lane = 0; lane < rest; ++lane) {
      const size_t j = full * 4 + lane;
      out[j] = tail[lane];
      if (slow & (1 << lane)) out[j].rotation = quat_slerp(a[j].rotation, b[j].rotation, w);
    }
  }
#else
  for (size_t j = 0; j < joints; ++j) {
    out[j].translation = a[j].translation + (b[j].translation - a[j].translation) * w;
    out[j].rotation = sample_rotation(a[j].rotation, b[j].rotation, w);
    out[j].scale = a[j].scale + (b[j].scale - a[j].scale) * w;
  }
#endif
}

namespace {

// The root track interpolated inside one cycle (cycle 0).
RootSample root_in_cycle(std::span<const RootSample> track, int f0, int f1, float w) {
  RootSample r;
  r.position = glm::mix(track[f0].position, track[f1].position, w);
  r.yaw = track[f0].yaw + (track[f1].yaw - track[f0].yaw) * w;
  return r;
}

// The in-cycle heading frame r moved on by n whole cycles (n may be negative).
RootSample root_after_cycles(std::span<const RootSample> track, RootSample r, double n) {
  // One loop is a rigid ground motion D = F^-1 L, where F and L are the heading frames of the
  // first and last samples. n cycles later the in-cycle frame H becomes F D^n F^-1 H: rotated by
  // n*dyaw about F's position and offset by the n-fold travel. As complex numbers (ground
  // rotations commute), the travel of D^n seen in world axes is the geometric series
  //   d * sum_{i<n} e^{i*k*dyaw} = d * sin(n*dyaw/2) / sin(dyaw/2) * e^{i*(n-1)*dyaw/2},
  // with d the world displacement of one loop. The formula holds for negative n as well (time
  // before the start runs the loop backwards) and needs no loop, so any cycle count costs O(1).
  // It is evaluated in double: a cycle count up to 2^30 times a yaw step would lose every digit
  // in float.
  const RootSample& first = track.front();
  const RootSample& last = track.back();
  const double dyaw = static_cast<double>(last.yaw) - first.yaw;
  const glm::dvec2 d = glm::dvec2(last.position) - glm::dvec2(first.position);
  const double half_sin = std::sin(0.5 * dyaw);
  const double gain = half_sin == 0.0 ? n : std::sin(0.5 * n * dyaw) / half_sin;
  const glm::dvec2 travel = gain * rotate_yaw(d, 0.5 * (n - 1.0) * dyaw);
  const glm::dvec2 rel = glm::dvec2(r.position) - glm::dvec2(first.position);
  const glm::dvec2 pos = glm::dvec2(first.position) + travel + rotate_yaw(rel, n * dyaw);
  r.position = glm::vec2(pos);
  r.yaw = static_cast<float>(static_cast<double>(r.yaw) + n * dyaw);
  return r;
}

}  // namespace

RootSample clip_sample_root(const Clip& clip, float time) {
  if (!clip.has_root_motion()) return {};
  int f0, f1, cycles;
  float w;
  locate(clip, time, f0, f1, w, cycles);
  const auto track = clip.root_track();
  const RootSample r = root_in_cycle(track, f0, f1, w);
  return cycles == 0 ? r : root_after_cycles(track, r, cycles);
}

RootDelta clip_root_delta(const Clip& clip, float t0, float t1) {
  if (!clip.has_root_motion()) return {};
  int a0, a1, ac, b0, b1, bc;
  float aw, bw;
  locate(clip, t0, a0, a1, aw, ac);
  locate(clip, t1, b0, b1, bw, bc);
  // The n-cycle motion is a rigid map of heading frames, M^n H = G_n H with G_{m+n} = G_m G_n, so
  // the displacement from G_m A to G_n B seen from G_m A equals that from A to G_{n-m} B: only
  // the cycle difference matters, which is 0 or 1 for a per-frame step and costs no trigonometry
  // when 0. (Same result as composing both samples in full, and free of the large-coordinate
  // rounding that composing many cycles gives.)
  const auto track = clip.root_track();
  const RootSample a = root_in_cycle(track, a0, a1, aw);
  RootSample b = root_in_cycle(track, b0, b1, bw);
  const double k = static_cast<double>(bc) - static_cast<double>(ac);
  if (k != 0.0) b = root_after_cycles(track, b, k);
  const glm::vec2 d = b.position - a.position;
  // World (x, z) into the heading frame at a: rotate by -yaw about +Y.
  const float c = std::cos(a.yaw), s = std::sin(a.yaw);
  RootDelta out;
  out.translation = glm::vec2(c * d.x - s * d.y, s * d.x + c * d.y);
  out.yaw = b.yaw - a.yaw;
  return out;
}

Clip clip_from_rest_pose(const Skeleton& skeleton, std::string name, int frames, float rate) {
  // Out-of-range arguments are clamped rather than rejected: this is a convenience for tests and
  // tools, and Clip::create must not fail on what it is handed here.
  frames = std::clamp(frames, 1, Clip::kMaxFrames);
  if (!(rate > 0.0f && rate <= 1000.0f)) rate = Clip::kDefaultSampleRate;
  const auto rest = skeleton.rest_pose();
  if (rest.empty()) return {};
  std::vector<Transform> data;
  data.reserve(static_cast<size_t>(frames) * rest.size());
  for (int f = 0; f < frames; ++f) data.insert(data.end(), rest.begin(), rest.end());
  Result<Clip> clip = Clip::create(std::move(name), rate, skeleton.joint_count(), std::move(data));
  return clip.ok() ? std::move(clip).value() : Clip{};
}

}  // namespace anima
