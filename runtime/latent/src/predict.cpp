// Latent model predictions: plain loops over the precomputed weights; no allocation.
#include "anima/latent/predict.h"

#include <algorithm>
#include <cmath>

#include "workspace_access.h"

namespace anima::latent {


LatentWorkspace::LatentWorkspace(const LatentModel& model) {
  n_ = std::max({model.frame_count(), model.velocity_rows(), model.dynamics_rows(),
                 model.sparse_count()});
  q_ = model.latent_dim();
  d_ = std::max(model.pose_dim(), model.velocity_dim());
  const size_t n = static_cast<size_t>(n_), q = static_cast<size_t>(q_);
  k_.assign(n, 0.0);
  v_.assign(n, 0.0);
  k2_.assign(n, 0.0);
  v2_.assign(n, 0.0);
  y_.assign(static_cast<size_t>(d_), 0.0);
  y2_.assign(static_cast<size_t>(d_), 0.0);
  grad_.assign(n * q, 0.0);
  scratch_.assign(q * q + 8 * q, 0.0);
}

bool LatentWorkspace::fits(const LatentModel& model) const {
  return n_ >= std::max({model.frame_count(), model.velocity_rows(), model.dynamics_rows(),
                         model.sparse_count()}) &&
         q_ == model.latent_dim() && d_ >= std::max(model.pose_dim(), model.velocity_dim());
}

namespace {

using WA = WorkspaceAccess;

// k_i = a1 exp(-a2/2 |x - p_i|²) for the n rows of `points` (row-major, q columns).
void rbf_vector(std::span<const double> points, int n, int q, std::span<const float> x,
                double a1, double a2, double* k) {
  for (int i = 0; i < n; ++i) {
    const double* p = points.data() + static_cast<size_t>(i) * static_cast<size_t>(q);
    double d2 = 0.0;
    for (int c = 0; c < q; ++c) {
      const double d = static_cast<double>(x[static_cast<size_t>(c)]) - p[c];
      d2 += d * d;
    }
    k[i] = a1 * std::exp(-0.5 * a2 * d2);
  }
}

// kᵀ K⁻¹ k for symmetric K⁻¹ (row-major n x n); also writes v = K⁻¹ k when v != nullptr.
double quadratic(std::span<const double> kinv, int n, const double* k, double* v) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double* row = kinv.data() + static_cast<size_t>(i) * static_cast<size_t>(n);
    double acc = 0.0;
    for (int j = 0; j < n; ++j) acc += row[j] * k[j];
    if (v) v[i] = acc;
    s += k[i] * acc;
  }
  return s;
}

// y[channels[c]] = mean[channels[c]] + Σ_i k_i weights[i, c] for every modelled channel; the
// other entries of y are the mean. The sums run over the channels' contiguous prefix y[0, pc)
// (a loop over c that vectorises, AVX2 where the CPU has it) and are then moved to their
// channels; each channel's sum is the same additions in the same order as a direct scatter, so
// the result is bit-identical on every instruction set (no fused multiply-adds).
__attribute__((always_inline)) inline void weighted_rows(const double* k, int n, const double* w,
                                                         size_t pc, double* acc) {
  for (int i = 0; i < n; ++i) {
    const double ki = k[i];
    const double* wi = w + static_cast<size_t>(i) * pc;
    for (size_t c = 0; c < pc; ++c) acc[c] += ki * wi[c];
  }
}
void weighted_rows_generic(const double* k, int n, const double* w, size_t pc, double* acc) {
  weighted_rows(k, n, w, pc, acc);
}
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2"))) void weighted_rows_avx2(const double* k, int n, const double* w,
                                                        size_t pc, double* acc) {
  weighted_rows(k, n, w, pc, acc);
}
// A static initialiser may run before libgcc's own CPU probe: __builtin_cpu_init first.
const bool kHasAvx2 = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
#endif

void weighted_mean(const LatentModel& model, const double* k, double* y) {
  const LatentModelDesc& d = model.desc();
  const int n = model.frame_count();
  const size_t pc = d.pose_channels.size(), dim = d.pose_mean.size();
  for (size_t c = 0; c < pc; ++c) y[c] = d.pose_mean[size_t(d.pose_channels[c])];
#if defined(__x86_64__) && defined(__GNUC__)
  if (kHasAvx2) {
    weighted_rows_avx2(k, n, d.pose_weights.data(), pc, y);
  } else
#endif
  {
    weighted_rows_generic(k, n, d.pose_weights.data(), pc, y);
  }
  // Channels are increasing (channel[c] >= c): moving from the last down never overwrites a sum
  // not yet moved; the constant channels get the mean.
  size_t c = pc;
  for (size_t ch = dim; ch-- > 0;) {
    if (c > 0 && size_t(d.pose_channels[c - 1]) == ch) {
      y[ch] = y[--c];
    } else {
      y[ch] = d.pose_mean[ch];
    }
  }
}

bool pose_sizes_ok(const LatentModel& model, std::span<const float> x, LatentWorkspace& ws) {
  return ws.fits(model) && static_cast<int>(x.size()) == model.latent_dim();
}

}  // namespace

bool latent_pose_mean(const LatentModel& model, std::span<const float> x, LatentWorkspace& ws,
                      std::span<float> y) {
  if (!pose_sizes_ok(model, x, ws) || static_cast<int>(y.size()) != model.pose_dim()) {
    return false;
  }
  const LatentModelDesc& d = model.desc();
  std::vector<double>& k = WA::k(ws);
  rbf_vector(d.x, model.frame_count(), d.latent_dim, x, d.alpha[0], d.alpha[1], k.data());
  return latent_pose_mean_from_kernel(model, std::span<const double>(k.data(), size_t(model.frame_count())), ws, y);
}

bool latent_pose_mean_from_kernel(const LatentModel& model, std::span<const double> k,
                                  LatentWorkspace& ws, std::span<float> y) {
  if (!ws.fits(model) || static_cast<int>(k.size()) != model.frame_count() ||
      static_cast<int>(y.size()) != model.pose_dim()) {
    return false;
  }
  double* acc = WA::y(ws).data();
  weighted_mean(model, k.data(), acc);
  for (size_t c = 0; c < y.size(); ++c) y[c] = static_cast<float>(acc[c]);
  return true;
}

double latent_pose_variance(const LatentModel& model, std::span<const float> x,
                            LatentWorkspace& ws) {
  if (!pose_sizes_ok(model, x, ws)) return -1.0;
  const LatentModelDesc& d = model.desc();
  double* k = WA::k(ws).data();
  const int n = model.frame_count();
  rbf_vector(d.x, n, d.latent_dim, x, d.alpha[0], d.alpha[1], k);
  return std::max(0.0, d.alpha[0] - quadratic(d.pose_kinv, n, k, nullptr));
}

double latent_velocity(const LatentModel& model, std::span<const float> x,
                       std::span<const float> xdot, LatentWorkspace& ws, std::span<float> ydot,
                       int channels, bool want_variance) {
  const int q = model.latent_dim();
  const int full = model.velocity_dim();
  const int out = channels < 0 || channels > full ? full : channels;
  if (!ws.fits(model) || static_cast<int>(x.size()) != q || static_cast<int>(xdot.size()) != q ||
      static_cast<int>(ydot.size()) < out) {
    return -1.0;
  }
  const LatentModelDesc& d = model.desc();
  const int m = model.velocity_rows();
  for (int c = 0; c < out; ++c) ydot[static_cast<size_t>(c)] = 0.0f;
  if (m == 0) return 0.0;
  const double b1 = d.beta[0], b2 = d.beta[1], b3 = d.beta[2];
  const auto pos = model.velocity_positions();
  const auto step = model.velocity_steps();
  double* k = WA::k(ws).data();
  double xx = 0.0;
  for (int c = 0; c < q; ++c) xx += double(xdot[size_t(c)]) * double(xdot[size_t(c)]);
  for (int r = 0; r < m; ++r) {
    const double* p = pos.data() + static_cast<size_t>(r * q);
    const double* s = step.data() + static_cast<size_t>(r * q);
    double a2 = 0.0, v2 = 0.0, lin = 0.0;
    for (int c = 0; c < q; ++c) {
      const double xc = x[size_t(c)], vc = xdot[size_t(c)];
      a2 += (xc - p[c]) * (xc - p[c]);
      v2 += (vc - s[c]) * (vc - s[c]);
      lin += vc * s[c];
    }
    k[r] = b1 * lin * std::exp(-0.5 * b2 * a2 - 0.5 * b3 * v2);
  }
  // Channels are increasing, so the first `out` outputs come from a prefix of them.
  const size_t vc = d.velocity_channels.size();
  size_t used = 0;
  while (used < vc && d.velocity_channels[used] < out) ++used;
  double* acc = WA::y(ws).data();
  std::fill(acc, acc + used, 0.0);
  for (int r = 0; r < m; ++r) {
    const double* w = d.velocity_weights.data() + static_cast<size_t>(r) * vc;
    for (size_t c = 0; c < used; ++c) acc[c] += k[r] * w[c];
  }
  for (size_t c = 0; c < used; ++c) {
    ydot[static_cast<size_t>(d.velocity_channels[c])] = static_cast<float>(acc[c]);
  }
  if (!want_variance) return 0.0;
  return std::max(0.0, b1 * xx - quadratic(d.velocity_kinv, m, k, nullptr));
}

double latent_dynamics(const LatentModel& model, std::span<const float> x_t,
                       std::span<const float> x_prev, LatentWorkspace& ws,
                       std::span<float> x_next) {
  const int q = model.latent_dim();
  const int m = model.dynamics_rows();
  if (!ws.fits(model) || m == 0 || static_cast<int>(x_t.size()) != q ||
      static_cast<int>(x_prev.size()) != q || static_cast<int>(x_next.size()) != q) {
    return -1.0;
  }
  const LatentModelDesc& d = model.desc();
  const bool velocity = d.dynamics_input == DynamicsInput::kPreviousVelocity;
  const auto u = model.dynamics_inputs();
  double* k = WA::k(ws).data();
  for (int r = 0; r < m; ++r) {
    const double* ur = u.data() + static_cast<size_t>(r) * 2 * static_cast<size_t>(q);
    double d2 = 0.0;
    for (int c = 0; c < q; ++c) {
      const double a = x_t[size_t(c)], b = x_prev[size_t(c)];
      const double e1 = a - ur[c];
      const double e2 = (velocity ? a - b : b) - ur[q + c];
      d2 += e1 * e1 + e2 * e2;
    }
    k[r] = d.gamma[0] * std::exp(-0.5 * d.gamma[1] * d2);
  }
  double* acc = WA::y(ws).data();
  std::fill(acc, acc + q, 0.0);
  for (int r = 0; r < m; ++r) {
    const double* w = d.dynamics_weights.data() + static_cast<size_t>(r * q);
    for (int c = 0; c < q; ++c) acc[c] += k[r] * w[c];
  }
  for (int c = 0; c < q; ++c) x_next[size_t(c)] = static_cast<float>(acc[c]);
  return std::max(0.0, d.gamma[0] - quadratic(d.dynamics_kinv, m, k, nullptr));
}

namespace {
// Gain and conditional variance from the 2x2 Σ of §6.2.
PoseCovariance covariance_of(const LatentModelDesc& d, double s11, double s12, double s22) {
  // Σ22 > 0 for any x_prev because K⁻¹ includes the noise; the floor only guards rounding.
  const double floor = 1e-12 * d.alpha[0];
  PoseCovariance out;
  out.ok = true;
  out.gain = s22 > floor ? s12 / s22 : 0.0;
  out.variance = std::max(0.0, s22 > floor ? s11 - s12 * s12 / s22 : s11);
  return out;
}
}  // namespace

PoseCovariance latent_pose_covariance(const LatentModel& model, std::span<const float> x_t,
                                      std::span<const float> x_prev, LatentWorkspace& ws) {
  PoseCovariance out;
  if (!pose_sizes_ok(model, x_t, ws) || static_cast<int>(x_prev.size()) != model.latent_dim()) {
    return out;
  }
  const LatentModelDesc& d = model.desc();
  const int n = model.frame_count(), q = d.latent_dim;
  double* k1 = WA::k(ws).data();
  double* k2 = WA::k2(ws).data();
  double* v2 = WA::v2(ws).data();
  rbf_vector(d.x, n, q, x_t, d.alpha[0], d.alpha[1], k1);
  rbf_vector(d.x, n, q, x_prev, d.alpha[0], d.alpha[1], k2);
  const double s22 = d.alpha[0] - quadratic(d.pose_kinv, n, k2, v2);
  double s12 = 0.0, d2 = 0.0;
  for (int i = 0; i < n; ++i) s12 += k1[i] * v2[i];
  for (int c = 0; c < q; ++c) {
    const double e = double(x_t[size_t(c)]) - double(x_prev[size_t(c)]);
    d2 += e * e;
  }
  s12 = d.alpha[0] * std::exp(-0.5 * d.alpha[1] * d2) - s12;
  const double s11 = d.alpha[0] - quadratic(d.pose_kinv, n, k1, nullptr);
  return covariance_of(d, s11, s12, s22);
}

PosePointTerms::PosePointTerms(const LatentModel& model)
    : x(size_t(model.latent_dim()), 0.0f), k(size_t(model.frame_count()), 0.0), v(k) {}

bool PosePointTerms::set(const LatentModel& model, std::span<const float> point) {
  const LatentModelDesc& d = model.desc();
  const int n = model.frame_count();
  valid = false;
  if (point.size() != x.size() || int(k.size()) != n || int(x.size()) != d.latent_dim) return false;
  std::copy(point.begin(), point.end(), x.begin());
  rbf_vector(d.x, n, d.latent_dim, point, d.alpha[0], d.alpha[1], k.data());
  kv = quadratic(d.pose_kinv, n, k.data(), v.data());
  valid = true;
  return true;
}

PoseCovariance latent_pose_covariance(const LatentModel& model, const PosePointTerms& t,
                                      const PosePointTerms& prev) {
  const LatentModelDesc& d = model.desc();
  const size_t n = size_t(model.frame_count());
  if (!t.valid || !prev.valid || t.k.size() != n || prev.v.size() != n || t.x.size() != prev.x.size()) {
    return {};
  }
  double s12 = 0.0, d2 = 0.0;
  for (size_t i = 0; i < n; ++i) s12 += t.k[i] * prev.v[i];
  for (size_t c = 0; c < t.x.size(); ++c) {
    const double e = double(t.x[c]) - double(prev.x[c]);
    d2 += e * e;
  }
  s12 = d.alpha[0] * std::exp(-0.5 * d.alpha[1] * d2) - s12;
  return covariance_of(d, d.alpha[0] - t.kv, s12, d.alpha[0] - prev.kv);
}

double latent_pose_conditional(const LatentModel& model, std::span<const float> x_t,
                               std::span<const float> x_prev, std::span<const float> y_prev,
                               LatentWorkspace& ws, std::span<float> y) {
  const int dim = model.pose_dim();
  if (static_cast<int>(y_prev.size()) != dim || static_cast<int>(y.size()) != dim) return -1.0;
  const PoseCovariance cov = latent_pose_covariance(model, x_t, x_prev, ws);
  if (!cov.ok) return -1.0;
  // The kernel vectors of x_t and x_prev are still in the workspace.
  double* g1 = WA::y(ws).data();
  double* g2 = WA::y2(ws).data();
  weighted_mean(model, WA::k(ws).data(), g1);
  weighted_mean(model, WA::k2(ws).data(), g2);
  for (int c = 0; c < dim; ++c) {
    y[size_t(c)] = static_cast<float>(g1[c] + cov.gain * (double(y_prev[size_t(c)]) - g2[c]));
  }
  return cov.variance;
}

double latent_pose_sparse(const LatentModel& model, std::span<const float> x,
                          LatentWorkspace& ws, std::span<float> y, bool want_variance) {
  const int m = model.sparse_count();
  if (m == 0 || !pose_sizes_ok(model, x, ws) || static_cast<int>(y.size()) != model.pose_dim()) {
    return -1.0;
  }
  const LatentModelDesc& d = model.desc();
  double* k = WA::k(ws).data();
  rbf_vector(d.sparse_points, m, d.latent_dim, x, d.alpha[0], d.alpha[1], k);
  const size_t pc = d.pose_channels.size();
  double* acc = WA::y(ws).data();
  for (size_t c = 0; c < d.pose_mean.size(); ++c) acc[c] = d.pose_mean[c];
  for (int i = 0; i < m; ++i) {
    const double* w = d.sparse_weights.data() + static_cast<size_t>(i) * pc;
    for (size_t c = 0; c < pc; ++c) acc[d.pose_channels[c]] += k[i] * w[c];
  }
  for (size_t c = 0; c < y.size(); ++c) y[c] = static_cast<float>(acc[c]);
  if (!want_variance) return 0.0;
  return std::max(0.0, d.alpha[0] - quadratic(d.sparse_vinv, m, k, nullptr));
}

}  // namespace anima::latent
