// LatentModel validation, the LATM v1 section decoder (through the shared PayloadReader of
// anima/core/payload.h; layout in docs/latent-model.md) and the LATM section kind.
#include "anima/latent/model.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "anima/core/payload.h"
#include "anima/core/section_registry.h"
#include "anima/latent/pose_vector.h"

namespace anima::latent {

namespace {

Error model_error(const std::string& what) { return make_error("latent model: " + what); }

bool finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

bool increasing_in(const std::vector<int32_t>& v, int limit) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (v[i] < 0 || v[i] >= limit || (i > 0 && v[i] <= v[i - 1])) return false;
  }
  return true;
}

std::string sz(size_t v) { return std::to_string(v); }

Result<void> check_size(const std::vector<double>& v, size_t expected, const char* what) {
  if (v.size() != expected) {
    return model_error(std::string(what) + " has " + sz(v.size()) + " values, expected " +
                       sz(expected));
  }
  if (!finite(v)) return model_error(std::string(what) + " holds a non-finite value");
  return {};
}

}  // namespace

std::span<const double> LatentModel::latent_point(int frame) const {
  const size_t q = static_cast<size_t>(desc_.latent_dim);
  return std::span<const double>(desc_.x).subspan(static_cast<size_t>(frame) * q, q);
}

Result<LatentModel> LatentModel::create(LatentModelDesc d) {
  const int q = d.latent_dim;
  if (q < 1 || q > kMaxLatentDim) return model_error("latent_dim " + std::to_string(q) +
                                                     " is outside [1, 16]");
  if (d.joint_count < 1 || d.joint_count > 1024) return model_error("joint_count out of range");
  if (!(d.sample_rate > 0.0f) || d.sample_rate > 1000.0f) return model_error("bad sample_rate");
  if (d.x.size() % static_cast<size_t>(q) != 0) return model_error("x is not frames x latent_dim");
  const size_t n = d.x.size() / static_cast<size_t>(q);
  if (n < 2 || n > static_cast<size_t>(kMaxLatentFrames)) {
    return model_error("frame count " + sz(n) + " is outside [2, 20000]");
  }
  if (!finite(d.x)) return model_error("x holds a non-finite value");
  // Clips tile the frames.
  if (d.clips.empty()) return model_error("no clips");
  int32_t next = 0;
  for (const LatentClipRange& c : d.clips) {
    if (c.start != next || c.count < 1 || c.count > static_cast<int32_t>(n) - next) {
      return model_error("clip '" + c.name + "' does not continue the tiling at frame " +
                         std::to_string(next));
    }
    next += c.count;
  }
  if (next != static_cast<int32_t>(n)) return model_error("clips do not cover every frame");

  const int pose_dim = pose_vector_size(d.joint_count);
  const int vel_dim = velocity_vector_size(d.joint_count);
  if (auto r = check_size(d.pose_mean, static_cast<size_t>(pose_dim), "pose_mean"); !r) {
    return r.error();
  }
  if (d.pose_channels.empty() || !increasing_in(d.pose_channels, pose_dim)) {
    return model_error("pose_channels must be non-empty, increasing and below " +
                       std::to_string(pose_dim));
  }
  const size_t pc = d.pose_channels.size();
  for (int i = 0; i < 3; ++i) {
    if (!(d.alpha[i] > 0.0) || !std::isfinite(d.alpha[i])) return model_error("alpha must be > 0");
    if (!(d.gamma[i] > 0.0) || !std::isfinite(d.gamma[i])) return model_error("gamma must be > 0");
  }
  for (int i = 0; i < 4; ++i) {
    if (!(d.beta[i] > 0.0) || !std::isfinite(d.beta[i])) return model_error("beta must be > 0");
  }
  if (!std::isfinite(d.mu_sigma) || d.mu_sigma < 0.0) return model_error("bad mu_sigma");
  for (auto r : {check_size(d.pose_scale, pc, "pose_scale"),
                 check_size(d.pose_weights, n * pc, "pose_weights"),
                 check_size(d.pose_kinv, n * n, "pose_kinv")}) {
    if (!r) return r.error();
  }
  for (double w : d.pose_scale) {
    if (!(w > 0.0)) return model_error("pose_scale must be positive");
  }

  // Velocity rows pair (t - 1, t) inside one clip.
  std::vector<int32_t> clip_of(n);
  for (size_t k = 0; k < d.clips.size(); ++k) {
    for (int32_t t = d.clips[k].start; t < d.clips[k].start + d.clips[k].count; ++t) {
      clip_of[static_cast<size_t>(t)] = static_cast<int32_t>(k);
    }
  }
  const size_t m = d.velocity_frames.size();
  for (int32_t t : d.velocity_frames) {
    if (t < 1 || t >= static_cast<int32_t>(n) || clip_of[size_t(t)] != clip_of[size_t(t - 1)]) {
      return model_error("velocity frame " + std::to_string(t) + " is not the second frame of a "
                         "pair inside one clip");
    }
  }
  if (!increasing_in(d.velocity_channels, vel_dim) || (m > 0) != !d.velocity_channels.empty()) {
    return model_error("velocity_channels must be increasing, below " + std::to_string(vel_dim) +
                       " and present exactly when there are velocity rows");
  }
  const size_t vc = d.velocity_channels.size();
  for (auto r : {check_size(d.velocity_scale, vc, "velocity_scale"),
                 check_size(d.velocity_weights, m * vc, "velocity_weights"),
                 check_size(d.velocity_kinv, m * m, "velocity_kinv")}) {
    if (!r) return r.error();
  }

  if (d.dynamics_input != DynamicsInput::kPreviousTwo &&
      d.dynamics_input != DynamicsInput::kPreviousVelocity) {
    return model_error("unknown dynamics_input " +
                       std::to_string(static_cast<int32_t>(d.dynamics_input)));
  }
  const size_t md = d.dynamics_frames.size();
  for (int32_t t : d.dynamics_frames) {
    if (t < 2 || t >= static_cast<int32_t>(n) || clip_of[size_t(t)] != clip_of[size_t(t - 2)]) {
      return model_error("dynamics frame " + std::to_string(t) + " has no two predecessors in "
                         "its clip");
    }
  }
  for (auto r : {check_size(d.dynamics_weights, md * static_cast<size_t>(q), "dynamics_weights"),
                 check_size(d.dynamics_kinv, md * md, "dynamics_kinv")}) {
    if (!r) return r.error();
  }

  if (d.sparse_points.size() % static_cast<size_t>(q) != 0) {
    return model_error("sparse_points is not m x latent_dim");
  }
  const size_t sm = d.sparse_points.size() / static_cast<size_t>(q);
  if (sm > n) return model_error("more sparse points than frames");
  for (auto r : {check_size(d.sparse_points, sm * static_cast<size_t>(q), "sparse_points"),
                 check_size(d.sparse_weights, sm * pc, "sparse_weights"),
                 check_size(d.sparse_vinv, sm * sm, "sparse_vinv")}) {
    if (!r) return r.error();
  }

  LatentModel model;
  model.n_ = static_cast<int>(n);
  model.velocity_dim_ = vel_dim;
  const size_t uq = static_cast<size_t>(q);
  model.vel_pos_.resize(m * uq);
  model.vel_step_.resize(m * uq);
  for (size_t r = 0; r < m; ++r) {
    const size_t t = static_cast<size_t>(d.velocity_frames[r]);
    for (size_t k = 0; k < uq; ++k) {
      model.vel_pos_[r * uq + k] = d.x[t * uq + k];
      model.vel_step_[r * uq + k] = d.x[t * uq + k] - d.x[(t - 1) * uq + k];
    }
  }
  model.dyn_u_.resize(md * 2 * uq);
  for (size_t r = 0; r < md; ++r) {
    const size_t t = static_cast<size_t>(d.dynamics_frames[r]);
    for (size_t k = 0; k < uq; ++k) {
      const double a = d.x[(t - 1) * uq + k], b = d.x[(t - 2) * uq + k];
      model.dyn_u_[r * 2 * uq + k] = a;
      model.dyn_u_[r * 2 * uq + uq + k] =
          d.dynamics_input == DynamicsInput::kPreviousTwo ? b : a - b;
    }
  }
  model.pose_var_scale_.assign(static_cast<size_t>(pose_dim), 0.0);
  for (size_t c = 0; c < pc; ++c) {
    model.pose_var_scale_[static_cast<size_t>(d.pose_channels[c])] =
        1.0 / (d.pose_scale[c] * d.pose_scale[c]);
  }
  // Reconstructions g_y(x_i) of the training frames (for latent_invert's starting point):
  // O(N² d) once at load.
  model.recon_.assign(n * pc, 0.0);
  std::vector<double> k(n);
  for (size_t f = 0; f < n; ++f) {
    for (size_t i = 0; i < n; ++i) {
      double d2 = 0.0;
      for (size_t c = 0; c < uq; ++c) {
        const double e = d.x[f * uq + c] - d.x[i * uq + c];
        d2 += e * e;
      }
      k[i] = d.alpha[0] * std::exp(-0.5 * d.alpha[1] * d2);
    }
    double* z = model.recon_.data() + f * pc;
    for (size_t i = 0; i < n; ++i) {
      const double* w = d.pose_weights.data() + i * pc;
      for (size_t c = 0; c < pc; ++c) z[c] += k[i] * w[c];
    }
    for (size_t c = 0; c < pc; ++c) z[c] *= d.pose_scale[c];
  }
  model.desc_ = std::move(d);
  return model;
}

// ---------------------------------------------------------------------------------------------
// LATM v1 decoder.

Result<LatentModel> decode_latent_model(const PackSection& section) {
  if (auto ok = check_section_kind(section, kSectionLatentModel, kLatentModelSectionVersion); !ok) {
    return ok.error();
  }
  PayloadReader r(section);
  uint32_t h[12];
  static const char* const kNames[12] = {
      "joint count",    "latent dim",    "frame count",    "pose dim",
      "pose channels",  "velocity dim",  "velocity channels", "velocity rows",
      "dynamics rows",  "dynamics input", "clip count",     "sparse count"};
  for (int i = 0; i < 12; ++i) {
    if (!r.u32(h[i], kNames[i])) return r.error();
  }
  const uint32_t joints = h[0], q = h[1], n = h[2], pose_dim = h[3], pc = h[4], vel_dim = h[5],
                 vc = h[6], m = h[7], md = h[8], clips = h[10], sm = h[11];
  auto range = [&](uint32_t v, uint32_t lo, uint32_t hi, int field) -> bool {
    return v >= lo && v <= hi ? true : (r.fail(std::string(kNames[field]) + " " +
                                               std::to_string(v) + " at payload byte " +
                                               std::to_string(4 * field) + " is outside [" +
                                               std::to_string(lo) + ", " + std::to_string(hi) +
                                               "]"),
                                        false);
  };
  if (!range(joints, 1, 1024, 0) || !range(q, 1, kMaxLatentDim, 1) ||
      !range(n, 2, kMaxLatentFrames, 2) ||
      !range(pose_dim, uint32_t(pose_vector_size(int(joints))),
             uint32_t(pose_vector_size(int(joints))), 3) ||
      !range(pc, 1, pose_dim, 4) ||
      !range(vel_dim, uint32_t(velocity_vector_size(int(joints))),
             uint32_t(velocity_vector_size(int(joints))), 5) ||
      !range(vc, 0, vel_dim, 6) || !range(m, 0, n - 1, 7) || !range(md, 0, n - 1, 8) ||
      !range(h[9], 0, 1, 9) || !range(clips, 1, n, 10) || !range(sm, 0, n, 11)) {
    return r.error();
  }
  LatentModelDesc d;
  d.joint_count = static_cast<int32_t>(joints);
  d.latent_dim = static_cast<int32_t>(q);
  d.dynamics_input = static_cast<DynamicsInput>(h[9]);
  if (!r.f32(d.sample_rate, "sample rate")) return r.error();
  for (int i = 0; i < 3; ++i) {
    if (!r.zero_u32("reserved field")) return r.error();
  }
  double* scalars[11] = {&d.alpha[0], &d.alpha[1], &d.alpha[2], &d.beta[0], &d.beta[1],
                         &d.beta[2],  &d.beta[3],  &d.gamma[0], &d.gamma[1], &d.gamma[2],
                         &d.mu_sigma};
  for (double* s : scalars) {
    if (!r.f64(*s, "hyperparameters")) return r.error();
  }
  uint64_t reserved = 0;
  const size_t reserved_at = r.offset();
  if (!r.u64(reserved, "reserved field")) return r.error();
  if (reserved != 0) {
    return r.fail("reserved field at payload byte " + sz(reserved_at) + " is not 0");
  }
  if (!r.string(d.skeleton, "skeleton name") || !r.align()) return r.error();
  // Every array is followed by zero padding to 16 bytes.
  const auto f64s = [&r](std::vector<double>& out, uint64_t count, const char* what) {
    return r.f64s(out, count, what) && r.align();
  };
  const auto i32s = [&r](std::vector<int32_t>& out, uint64_t count, const char* what) {
    return r.i32s(out, count, what) && r.align();
  };
  const uint64_t N = n, Q = q;
  if (!f64s(d.x, N * Q, "latent points") ||
      !f64s(d.pose_mean, pose_dim, "pose mean") ||
      !i32s(d.pose_channels, pc, "pose channels") ||
      !f64s(d.pose_scale, pc, "pose scale") ||
      !f64s(d.pose_weights, N * pc, "pose weights") ||
      !f64s(d.pose_kinv, N * N, "pose inverse kernel") ||
      !i32s(d.velocity_frames, m, "velocity frames") ||
      !i32s(d.velocity_channels, vc, "velocity channels") ||
      !f64s(d.velocity_scale, vc, "velocity scale") ||
      !f64s(d.velocity_weights, uint64_t(m) * vc, "velocity weights") ||
      !f64s(d.velocity_kinv, uint64_t(m) * m, "velocity inverse kernel") ||
      !i32s(d.dynamics_frames, md, "dynamics frames") ||
      !f64s(d.dynamics_weights, uint64_t(md) * Q, "dynamics weights") ||
      !f64s(d.dynamics_kinv, uint64_t(md) * md, "dynamics inverse kernel")) {
    return r.error();
  }
  if (!r.fits(clips, 16, "clip")) return r.error();  // 16 bytes per clip at least
  d.clips.resize(clips);
  for (LatentClipRange& c : d.clips) {
    uint32_t start = 0, count = 0, mirrored = 0;
    const size_t at = r.offset();
    if (!r.string(c.name, "clip name") || !r.u32(start, "clip start") ||
        !r.u32(count, "clip frame count") || !r.u32(mirrored, "clip mirrored flag")) {
      return r.error();
    }
    if (start > n || count > n || mirrored > 1) {
      return r.fail("clip '" + c.name + "' at payload byte " + sz(at) + " has start " +
                    std::to_string(start) + ", count " + std::to_string(count) + ", mirrored " +
                    std::to_string(mirrored));
    }
    c.start = static_cast<int32_t>(start);
    c.count = static_cast<int32_t>(count);
    c.mirrored = mirrored != 0;
  }
  if (!r.align() || !f64s(d.sparse_points, uint64_t(sm) * Q, "sparse points") ||
      !f64s(d.sparse_weights, uint64_t(sm) * pc, "sparse weights") ||
      !f64s(d.sparse_vinv, uint64_t(sm) * sm, "sparse variance matrix") || !r.end()) {
    return r.error();
  }
  auto model = LatentModel::create(std::move(d));
  if (!model) return r.fail(model.error().message);
  return model;
}

Result<LatentModel> read_latent_model(const Pack& pack, std::string_view name) {
  const PackSection* s = pack.find(kSectionLatentModel, name);
  if (!s) {
    return make_error("pack: no LATM section" +
                      (name.empty() ? std::string() : " named '" + std::string(name) + "'"));
  }
  return decode_latent_model(*s);
}

namespace {

constexpr const char* kLatentTitle = "latent model";

Result<void> validate_latent_model(const Pack&, const PackSection& s) {
  auto m = decode_latent_model(s);
  if (!m) return m.error();
  return {};
}

void describe_values(const char* what, const std::vector<double>& v, size_t row, std::string& out) {
  append_printf(out, "  %s (%zu values):\n", what, v.size());
  for (size_t i = 0; i < v.size(); i += row) {
    out += "   ";
    for (size_t k = i; k < std::min(v.size(), i + row); ++k) append_printf(out, " %.9g", v[k]);
    out += '\n';
  }
}

void describe_latent_model(const Pack&, const PackSection& s, const DescribeOptions& o,
                           std::string& out) {
  auto m = decode_latent_model(s);
  if (!m) {
    append_printf(out, "%s\n  error: %s\n", kLatentTitle, m.error().message.c_str());
    return;
  }
  const LatentModelDesc& d = m->desc();
  append_printf(out, "%s for skeleton '%s', latent dim %d, %d frames at %.3f Hz, %zu clips\n",
                kLatentTitle, d.skeleton.c_str(), d.latent_dim, m->frame_count(),
                double(d.sample_rate), d.clips.size());
  append_printf(out, "  joints %d, pose vector %d channels (%zu modelled), velocity vector %d "
                "channels (%zu modelled)\n",
                d.joint_count, m->pose_dim(), d.pose_channels.size(), m->velocity_dim(),
                d.velocity_channels.size());
  append_printf(out, "  pose GP      alpha = (%.6g, %.6g, %.6g), noise variance %.6g, mean "
                "variance %.6g\n",
                d.alpha[0], d.alpha[1], d.alpha[2], m->pose_noise(), d.mu_sigma);
  append_printf(out, "  velocity GP  beta = (%.6g, %.6g, %.6g, %.6g), %d rows\n", d.beta[0],
                d.beta[1], d.beta[2], d.beta[3], m->velocity_rows());
  append_printf(out, "  dynamics GP  gamma = (%.6g, %.6g, %.6g), input %s, %d rows\n",
                d.gamma[0], d.gamma[1], d.gamma[2],
                d.dynamics_input == DynamicsInput::kPreviousTwo ? "previous_two"
                                                                : "previous_velocity",
                m->dynamics_rows());
  append_printf(out, "  sparse predictor: %d inducing points\n", m->sparse_count());
  const size_t doubles = d.x.size() + d.pose_mean.size() + d.pose_scale.size() +
                         d.pose_weights.size() + d.pose_kinv.size() + d.velocity_scale.size() +
                         d.velocity_weights.size() + d.velocity_kinv.size() +
                         d.dynamics_weights.size() + d.dynamics_kinv.size() +
                         d.sparse_points.size() + d.sparse_weights.size() + d.sparse_vinv.size();
  append_printf(out, "  sizes: %zu doubles (%zu bytes) in a %zu-byte payload; inverse kernels "
                "%dx%d (pose), %dx%d (velocity), %dx%d (dynamics)\n",
                doubles, doubles * 8, s.data.size(), m->frame_count(), m->frame_count(),
                m->velocity_rows(), m->velocity_rows(), m->dynamics_rows(), m->dynamics_rows());
  size_t width = 4;
  for (const LatentClipRange& c : d.clips) width = std::max(width, c.name.size());
  append_printf(out, "  %-*s  %6s  %6s  %s\n", int(width), "clip", "start", "frames",
                "mirrored");
  for (const LatentClipRange& c : d.clips) {
    append_printf(out, "  %-*s  %6d  %6d  %s\n", int(width), c.name.c_str(), c.start, c.count,
                  c.mirrored ? "yes" : "no");
  }
  if (!o.full) return;
  const size_t q = size_t(d.latent_dim);
  describe_values("latent points x (one frame per row)", d.x, q, out);
  describe_values("pose mean", d.pose_mean, 8, out);
  describe_values("pose scale W", d.pose_scale, 8, out);
  describe_values("velocity scale W_v", d.velocity_scale, 8, out);
}

constexpr SectionKind kLatentKinds[] = {
    {kSectionLatentModel, kLatentModelSectionVersion, kLatentTitle, validate_latent_model,
     describe_latent_model},
};

}  // namespace

std::span<const SectionKind> section_kinds() { return kLatentKinds; }

}  // namespace anima::latent
