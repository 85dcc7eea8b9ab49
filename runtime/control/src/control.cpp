// Actions, rewards, value estimates and the greedy choice of a latent controller (control.h).
#include "anima/control/control.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <type_traits>
#include <glm/gtc/quaternion.hpp>

#include "anima/latent/pose_vector.h"

namespace anima::control {

const char* predictor_name(Predictor p) {
  return p == Predictor::kExact ? "exact" : p == Predictor::kSparse ? "sparse" : "local";
}


ControlWorkspace::ControlWorkspace(const Policy& policy) : latent_(policy.model()) {
  const latent::LatentModel& m = policy.model();
  samples_ = policy.sample_count();
  const int rows = std::max({m.frame_count(), m.velocity_rows(), m.dynamics_rows()});
  kvec_.assign(size_t(rows), 0.0);
  fbuf_.assign(size_t(samples_), 0.0f);
  pool_.assign(size_t(std::min(policy.local().sample_pool, samples_)), 0);
  pool_cols_.assign(pool_.size() * size_t(2 * policy.latent_dim()), 0.0f);
  const int vm = policy.velocity_anchors().m;
  anchor_cols_.assign(size_t(vm) * size_t(2 * policy.latent_dim()), 0.0);
}

bool ControlWorkspace::fits(const Policy& policy) const {
  const latent::LatentModel& m = policy.model();
  return latent_.fits(m) && samples_ == policy.sample_count() &&
         pool_cols_.size() == pool_.size() * size_t(2 * policy.latent_dim()) &&
         anchor_cols_.size() == size_t(policy.velocity_anchors().m) * size_t(2 * policy.latent_dim()) &&
         kvec_.size() >= size_t(std::max({m.frame_count(), m.velocity_rows(), m.dynamics_rows()}));
}

namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr int kMaxLocal = 512;

float wrap_angle(float a) { return std::remainder(a, 2.0f * kPi); }

double sq(double v) { return v * v; }

// Row loops over structure-of-arrays columns (Policy::sample_columns and the like): one lane per
// row, each row's sum over its coordinates in the same order as a loop over that row alone, so
// the results are bit-identical to the row-by-row loops they replace. Built for x86-64 AVX2
// beside the generic build, the loader picking one at run time (GCC emits no fused multiply-adds
// for either, so both give the same numbers).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define ANIMA_ROW_LANES __attribute__((target_clones("avx2", "default")))
#else
#define ANIMA_ROW_LANES
#endif
// exp(x) for x <= 0 (arguments below -708 give exp(-708)), within about 1 ulp of std::exp, with
// no calls and no branches: the kernel vectors' exponentials were a fifth of a step with
// std::exp. x = n ln2 + r, |r| <= ln2 / 2, exp(r) by its Taylor series to r^13 (truncation below
// 1e-17), 2^n from the exponent bits. One template (exp_in_place; exp_nonpositive is its scalar
// form) for a double and for four lanes of them (GCC vectors): the same operations in the same
// order, so every lane equals the scalar.
typedef double Lanes __attribute__((vector_size(32)));
typedef int64_t LaneBits __attribute__((vector_size(32)));
template <class D>
__attribute__((always_inline)) inline void exp_in_place(D& x) {
  constexpr bool kScalar = std::is_same_v<D, double>;
  using Bits = std::conditional_t<kScalar, int64_t, LaneBits>;
  const D lo = D{} - 708.0;
  x = x < lo ? lo : x;
  constexpr double kShift = 6755399441055744.0;  // 1.5 · 2^52: t's low mantissa bits hold n
  const D t = x * 1.4426950408889634 + kShift;
  const D n = t - kShift;
  const D r = (x - n * 0.6931471805598903) - n * 5.497923018708371e-14;
  D p = D{} + 1.0 / 6227020800.0;
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  const Bits e = __builtin_bit_cast(Bits, t) - __builtin_bit_cast(Bits, D{} + kShift);
  x = p * __builtin_bit_cast(D, (e + 1023) << 52);
}
inline double exp_nonpositive(double x) {
  exp_in_place(x);
  return x;
}

// v[i] = scale · exp(v[i]) for arguments <= 0, four lanes at a time.
ANIMA_ROW_LANES void scaled_exp(double* v, int n, double scale) {
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    Lanes x;
    std::memcpy(&x, v + i, sizeof x);
    exp_in_place(x);
    x = scale * x;
    std::memcpy(v + i, &x, sizeof x);
  }
  for (; i < n; ++i) v[i] = scale * exp_nonpositive(v[i]);
}

constexpr int kBlock = 64;  // rows per pass of a row loop (stack buffers)

// out[i] = Σ_c (query[c] - cols[c stride + i])² for i < len (<= kBlock), c from 0 up.
template <class T>
__attribute__((always_inline)) inline void column_distances_body(const T* cols, size_t stride,
                                                                 const T* query, int dims, int len,
                                                                 T* out) {
  T acc[kBlock];
  for (int i = 0; i < len; ++i) acc[i] = 0;
  for (int c = 0; c < dims; ++c) {
    const T qc = query[c];
    const T* col = cols + size_t(c) * stride;
    for (int i = 0; i < len; ++i) acc[i] += (qc - col[i]) * (qc - col[i]);
  }
  for (int i = 0; i < len; ++i) out[i] = acc[i];
}
ANIMA_ROW_LANES void column_distances(const float* cols, size_t stride, const float* query,
                                      int dims, int len, float* out) {
  column_distances_body(cols, stride, query, dims, len, out);
}
ANIMA_ROW_LANES void column_distances(const double* cols, size_t stride, const double* query,
                                      int dims, int len, double* out) {
  column_distances_body(cols, stride, query, dims, len, out);
}

// Adds d2[0, total) to the k smallest so far (count of them in index and best, ordered by
// (distance, index)); entry t is index ids[t], or base + t when ids is null.
void select_nearest(const float* d2, const int* ids, int base, int total, int k, int* index,
                    float* best, int& count) {
  float worst = count == k ? best[k - 1] : INFINITY;  // the bar to enter once full
  for (int t = 0; t < total; ++t) {
    const float d = d2[t];
    if (count == k && !(d < worst)) continue;
    const int i = ids ? ids[t] : base + t;
    int at = count < k ? count++ : k - 1;
    while (at > 0 && (best[at - 1] > d || (best[at - 1] == d && index[at - 1] > i))) {
      best[at] = best[at - 1];
      index[at] = index[at - 1];
      --at;
    }
    best[at] = d;
    index[at] = i;
    if (count == k) worst = best[k - 1];
  }
}

// kᵀ A k for the symmetric n x n matrix A packed as its upper triangle by rows: per row i,
// k_i (A_ii k_i + 2 Σ_{j>i} A_ij k_j) with the sum in four lanes (lane l takes columns
// i + 1 + l + 4m, the tail goes to lane 0, then (0 + 1) + (2 + 3)). Every instruction set does
// the same sums in the same order, so the AVX2 build below (no fused multiply-adds) gives
// bit-identical results to the generic one.
__attribute__((always_inline)) inline double packed_quadratic_body(const double* row, int n,
                                                                    const double* k) {
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const int len = n - i;  // row i holds columns i .. n-1
    const double* kj = k + i;
    Lanes acc = {0, 0, 0, 0};
    int j = 1;
    for (; j + 3 < len; j += 4) {
      Lanes a, v;
      std::memcpy(&a, row + j, sizeof a);
      std::memcpy(&v, kj + j, sizeof v);
      acc += a * v;
    }
    for (; j < len; ++j) acc[0] += row[j] * kj[j];
    s += k[i] * (row[0] * k[i] + 2.0 * ((acc[0] + acc[1]) + (acc[2] + acc[3])));
    row += len;
  }
  return s;
}
double packed_quadratic_generic(const double* row, int n, const double* k) {
  return packed_quadratic_body(row, n, k);
}
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2"))) double packed_quadratic_avx2(const double* row, int n, const double* k) {
  return packed_quadratic_body(row, n, k);
}
// A static initialiser may run before libgcc's own CPU probe: __builtin_cpu_init first.
const bool kHasAvx2 = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
#endif
double packed_quadratic(const double* row, int n, const double* k) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (kHasAvx2) return packed_quadratic_avx2(row, n, k);
#endif
  return packed_quadratic_generic(row, n, k);
}

// kᵀ A k for the symmetric m x m matrix A (row-major).
double quadratic(const double* a, int m, const double* k) {
  double s = 0;
  for (int i = 0; i < m; ++i) {
    const double* row = a + size_t(i) * size_t(m);
    double acc = 0;
    for (int j = 0; j < m; ++j) acc += row[j] * k[j];
    s += k[i] * acc;
  }
  return s;
}

// Exact dynamics mean f_x; variance by the local GP of the dynamics row nearest u.
double local_dynamics(const Policy& policy, const float* x, const float* xp, ControlWorkspace& ws,
                      float* mean) {
  const latent::LatentModel& model = policy.model();
  const latent::LatentModelDesc& d = model.desc();
  const int q = d.latent_dim, rows = model.dynamics_rows();
  const bool vel = d.dynamics_input == latent::DynamicsInput::kPreviousVelocity;
  double* k = ws.kvec_.data();
  double acc[latent::kMaxLatentDim] = {};
  double uq[2 * latent::kMaxLatentDim];
  for (int c = 0; c < q; ++c) {
    uq[c] = x[c];
    uq[q + c] = vel ? double(x[c]) - double(xp[c]) : double(xp[c]);
  }
  // |u - u_r|² of every row by Policy::dynamics_columns, a block at a time.
  const double* cols = policy.dynamics_columns().data();
  int nearest = 0;
  double best = INFINITY;
  for (int r0 = 0; r0 < rows; r0 += kBlock) {
    const int len = std::min(kBlock, rows - r0);
    column_distances(cols + r0, size_t(rows), uq, 2 * q, len, k + r0);
    for (int r = r0; r < r0 + len; ++r) {
      if (k[r] < best) {
        best = k[r];
        nearest = r;
      }
      k[r] = -0.5 * d.gamma[1] * k[r];
    }
  }
  scaled_exp(k, rows, d.gamma[0]);
  for (int r = 0; r < rows; ++r) {
    const double* w = d.dynamics_weights.data() + size_t(r * q);
    for (int c = 0; c < q; ++c) acc[c] += k[r] * w[c];
  }
  for (int c = 0; c < q; ++c) mean[c] = float(acc[c]);
  const Policy::Anchors& an = policy.dynamics_anchors();
  const int m = an.m;
  const int32_t* sel = an.rows.data() + size_t(nearest) * size_t(m);
  double kl[kMaxLocal];
  for (int i = 0; i < m; ++i) kl[i] = k[sel[i]];
  const double s = quadratic(an.data.data() + size_t(nearest) * size_t(m) * size_t(m), m, kl);
  return std::max(0.0, d.gamma[0] - s);
}

// The pose and velocity anchors of the step: the training frame nearest f_x and the velocity row
// nearest (f_x, f_x - x) in the velocity kernel's metric.
void find_anchors(const Policy& policy, const float* fx, const float* step, ControlWorkspace& ws) {
  const latent::LatentModel& model = policy.model();
  const latent::LatentModelDesc& d = model.desc();
  const int q = d.latent_dim;
  double query[2 * latent::kMaxLatentDim];
  for (int c = 0; c < q; ++c) {
    query[c] = fx[c];
    query[q + c] = step[c];
  }
  double best = INFINITY, a2[kBlock], v2[kBlock];
  // The pose anchor only serves the local pose bound, which is skipped when uncapped.
  const int frames = policy.local().exact_pose_evaluations >= kMaxActions ? 0 : model.frame_count();
  const double* fcols = policy.frame_columns().data();
  for (int i0 = 0; i0 < frames; i0 += kBlock) {
    const int len = std::min(kBlock, frames - i0);
    column_distances(fcols + i0, size_t(frames), query, q, len, a2);
    for (int i = 0; i < len; ++i) {
      if (a2[i] < best) {
        best = a2[i];
        ws.pose_anchor_ = i0 + i;
      }
    }
  }
  // Velocity rows: positions in columns [0, q), steps in [q, 2q) of Policy::velocity_columns.
  const int rows = model.velocity_rows();
  const double* vcols = policy.velocity_columns().data();
  best = INFINITY;
  for (int r0 = 0; r0 < rows; r0 += kBlock) {
    const int len = std::min(kBlock, rows - r0);
    column_distances(vcols + r0, size_t(rows), query, q, len, a2);
    column_distances(vcols + size_t(q) * size_t(rows) + r0, size_t(rows), query + q, q, len, v2);
    for (int i = 0; i < len; ++i) {
      const double dist = d.beta[1] * a2[i] + d.beta[2] * v2[i];
      if (dist < best) {
        best = dist;
        ws.velocity_anchor_ = r0 + i;
      }
    }
  }
  // The anchor's local rows, column by column, for local_root_velocity's 17 candidates.
  const Policy::Anchors& an = policy.velocity_anchors();
  const int32_t* sel = an.rows.data() + size_t(ws.velocity_anchor_) * size_t(an.m);
  for (int c = 0; c < 2 * q; ++c) {
    for (int i = 0; i < an.m; ++i) {
      ws.anchor_cols_[size_t(c * an.m + i)] = vcols[size_t(c) * size_t(rows) + size_t(sel[i])];
    }
  }
}

double local_pose_variance(const Policy& policy, const float* x, const ControlWorkspace& ws) {
  const latent::LatentModelDesc& d = policy.model().desc();
  const Policy::Anchors& an = policy.pose_anchors();
  const int m = an.m, q = d.latent_dim;
  const int32_t* sel = an.rows.data() + size_t(ws.pose_anchor_) * size_t(m);
  double k[kMaxLocal];
  for (int i = 0; i < m; ++i) {
    const double* p = d.x.data() + size_t(sel[i] * q);
    double a2 = 0;
    for (int c = 0; c < q; ++c) a2 += sq(double(x[c]) - p[c]);
    k[i] = d.alpha[0] * std::exp(-0.5 * d.alpha[1] * a2);
  }
  const double s = quadratic(an.data.data() + size_t(ws.pose_anchor_) * size_t(m) * size_t(m), m, k);
  return std::max(0.0, d.alpha[0] - s);
}

// arg_i = -β1/2 |x - x_i|² - β2/2 |ẋ - ẋ_i|² and lin_i = ẋ·ẋ_i of m <= kMaxLocal rows whose
// positions then steps are the 2q columns `cols` (`stride` apart), each row's sums in the order
// of a loop over that row's coordinates.
ANIMA_ROW_LANES void velocity_kernel(const double* cols, size_t stride, int m, int q, const double* x,
                                     const double* xd, const double* beta, double* arg, double* lin) {
  double a2[kMaxLocal], v2[kMaxLocal];
  for (int i = 0; i < m; ++i) a2[i] = v2[i] = lin[i] = 0;
  for (int c = 0; c < q; ++c) {
    const double xc = x[c], vc = xd[c];
    const double* p = cols + size_t(c) * stride;
    const double* st = cols + size_t(q + c) * stride;
    for (int i = 0; i < m; ++i) {
      a2[i] += sq(xc - p[i]);
      v2[i] += sq(vc - st[i]);
      lin[i] += vc * st[i];
    }
  }
  for (int i = 0; i < m; ++i) arg[i] = -0.5 * beta[1] * a2[i] - 0.5 * beta[2] * v2[i];
}

void local_root_velocity(const Policy& policy, const float* x, const float* xd,
                         const ControlWorkspace& ws, float* root) {
  const Policy::Anchors& an = policy.velocity_anchors();
  const latent::LatentModel& model = policy.model();
  const latent::LatentModelDesc& d = model.desc();
  const int m = an.m, q = d.latent_dim;
  const double* w = an.data.data() + size_t(ws.velocity_anchor_) * size_t(m) * 3;
  // The velocity kernel β0 (ẋ·ẋ_r) exp(-β1/2 |x - x_r|² - β2/2 |ẋ - ẋ_r|²) of each local row
  // (find_anchors left the rows' columns in the workspace).
  double xq[latent::kMaxLatentDim], vq[latent::kMaxLatentDim];
  for (int c = 0; c < q; ++c) {
    xq[c] = x[c];
    vq[c] = xd[c];
  }
  double arg[kMaxLocal], lin[kMaxLocal];
  velocity_kernel(ws.anchor_cols_.data(), size_t(m), m, q, xq, vq, d.beta, arg, lin);
  scaled_exp(arg, m, d.beta[0]);
  double acc[3] = {};
  for (int i = 0; i < m; ++i) {
    const double k = lin[i] * arg[i];
    for (int c = 0; c < 3; ++c) acc[c] += k * w[i * 3 + c];
  }
  for (int c = 0; c < 3; ++c) root[c] = float(acc[c]);
}

// Exact s²(x) of the pose GP from the policy's packed upper triangle of K⁻¹: the same number as
// latent_pose_variance, at half the multiply-adds and with four independent sums per row.
double exact_pose_variance(const Policy& policy, const float* x, ControlWorkspace& ws) {
  const latent::LatentModelDesc& d = policy.model().desc();
  const int n = policy.model().frame_count(), q = d.latent_dim;
  double* k = ws.kvec_.data();
  const double h = -0.5 * d.alpha[1];
  for (int i = 0; i < n; ++i) {
    const double* p = d.x.data() + size_t(i * q);
    double a2 = 0;
    for (int c = 0; c < q; ++c) a2 += sq(double(x[c]) - p[c]);
    k[i] = h * a2;
  }
  scaled_exp(k, n, d.alpha[0]);
  return std::max(0.0, d.alpha[0] - packed_quadratic(policy.pose_kinv_upper().data(), n, k));
}

// The expansion anchor of the step: the PoseExpansion anchor nearest f_x.
void find_expansion_anchor(const Policy& policy, const float* fx, ControlWorkspace& ws) {
  const int q = policy.latent_dim();
  const std::span<const double> pts = policy.expansion_points();
  const int anchors = int(pts.size()) / q;
  double best = INFINITY;
  for (int a = 0; a < anchors; ++a) {
    const double* p = pts.data() + size_t(a) * size_t(q);
    double d2 = 0;
    for (int c = 0; c < q; ++c) d2 += sq(double(fx[c]) - p[c]);
    if (d2 < best) {
      best = d2;
      ws.expansion_anchor_ = a;
    }
  }
}

// s²(x) from the step's anchor's polynomial (policy.h, PoseExpansion) when x lies within its
// radius, else the exact s² (counted in ws.pose_fallbacks_).
double expansion_pose_variance(const Policy& policy, const float* x, ControlWorkspace& ws) {
  const PoseExpansion& pe = policy.desc().pose_expansion;
  const int q = policy.latent_dim(), a = ws.expansion_anchor_;
  const double* p = policy.expansion_points().data() + size_t(a) * size_t(q);
  const double inv = 1.0 / double(pe.radius);
  double u[latent::kMaxLatentDim], u2 = 0;
  for (int c = 0; c < q; ++c) {
    u[c] = (double(x[c]) - p[c]) * inv;
    u2 += u[c] * u[c];
  }
  if (u2 > 1.0) {
    ++ws.pose_fallbacks_;
    return exact_pose_variance(policy, x, ws);
  }
  const size_t terms = pe.coefficients.size() / pe.anchors.size();
  return std::max(0.0, pose_expansion_value(q, pe.degree, u, pe.coefficients.data() + size_t(a) * terms));
}

// kSparse: s²(x) of the subset GP over the policy's inducing rows (O(M²)); the exact s² when the
// policy has none (Policy::inducing_rows).
double sparse_pose_variance(const Policy& policy, const float* x, ControlWorkspace& ws) {
  const latent::LatentModelDesc& d = policy.model().desc();
  const std::span<const int32_t> rows = policy.inducing_rows();
  if (rows.empty()) return exact_pose_variance(policy, x, ws);
  const int m = int(rows.size()), q = d.latent_dim;
  double* k = ws.kvec_.data();
  const double h = -0.5 * d.alpha[1];
  for (int u = 0; u < m; ++u) {
    const double* p = d.x.data() + size_t(rows[size_t(u)] * q);
    double a2 = 0;
    for (int c = 0; c < q; ++c) a2 += sq(double(x[c]) - p[c]);
    k[u] = h * a2;
  }
  scaled_exp(k, m, d.alpha[0]);
  return std::max(0.0, d.alpha[0] - packed_quadratic(policy.inducing_kinv_upper().data(), m, k));
}

// The sample pool nearest the scaled point (x, s ẋ) (also the ring directions' source).
void find_pool(const Policy& policy, const float* x, const float* xd, ControlWorkspace& ws) {
  const int q = policy.latent_dim(), s = policy.sample_count();
  const float vs = policy.params().velocity_scale;
  float qv[2 * latent::kMaxLatentDim];
  for (int c = 0; c < q; ++c) {
    qv[c] = x[c];
    qv[q + c] = vs * xd[c];
  }
  // Distances a block of rows at a time, then bounded insertion: after the first m points most
  // are rejected by one comparison.
  const int m = int(ws.pool_.size());
  const float* cols = policy.sample_columns().data();
  float* best = ws.fbuf_.data();
  int* idx = ws.pool_.data();
  int count = 0;
  float d2[kBlock];
  for (int i0 = 0; i0 < s; i0 += kBlock) {
    const int len = std::min(kBlock, s - i0);
    column_distances(cols + i0, size_t(s), qv, 2 * q, len, d2);
    select_nearest(d2, nullptr, i0, len, m, idx, best, count);
  }
  // The pool's own columns, for the estimator's 17 queries (estimate_value).
  for (int c = 0; c < 2 * q; ++c) {
    for (int j = 0; j < m; ++j) ws.pool_cols_[size_t(c * m + j)] = cols[size_t(c) * size_t(s) + size_t(idx[j])];
  }
  ws.pool_count_ = m;
}

}  // namespace

bool build_actions(const Policy& policy, std::span<const float> x, std::span<const float> x_prev,
                   Predictor predictor, ControlWorkspace& ws, ActionSet& out) {
  const latent::LatentModel& model = policy.model();
  const int q = model.latent_dim();
  if (int(x.size()) != q || int(x_prev.size()) != q || !ws.fits(policy)) return false;
  const latent::LatentModelDesc& d = model.desc();
  const PolicyParams& p = policy.params();
  // 1. Dynamics mean and variance.
  double var = 0;
  if (predictor == Predictor::kExact) {
    var = latent::latent_dynamics(model, x, x_prev, ws.latent(), std::span<float>(out.mean, size_t(q)));
    if (var < 0) return false;
  } else {
    var = local_dynamics(policy, x.data(), x_prev.data(), ws, out.mean);
  }
  out.dynamics_variance = var + d.gamma[2] + double(p.dynamics_floor);
  out.radius = float(std::sqrt(out.dynamics_variance * std::log(1.0 / double(p.rho))));
  float step[latent::kMaxLatentDim];
  double step2 = 0;
  for (int c = 0; c < q; ++c) {
    step[c] = out.mean[c] - x[size_t(c)];
    step2 += double(step[c]) * step[c];
  }
  // 2. Ring directions toward the samples nearest (f_x, f_x - x).
  find_pool(policy, out.mean, step, ws);
  int count = 0;
  Candidate& mean = out.actions[count++];
  std::copy(out.mean, out.mean + q, mean.x);
  const double inv_step = step2 > 1e-24 ? 1.0 / std::sqrt(step2) : 0.0;
  for (int j = 0; j < ws.pool_count_ && count < kMaxActions; ++j) {
    const float* sj = policy.sample(ws.pool_[size_t(j)]).data();
    double v[latent::kMaxLatentDim], dot = 0, n2 = 0;
    for (int c = 0; c < q; ++c) {
      v[c] = double(sj[c]) - out.mean[c];
      dot += v[c] * step[c] * inv_step;
    }
    for (int c = 0; c < q; ++c) {
      v[c] -= dot * step[c] * inv_step;
      n2 += v[c] * v[c];
    }
    if (n2 < 1e-20) continue;
    const double scale = out.radius / std::sqrt(n2);
    Candidate& a = out.actions[count++];
    for (int c = 0; c < q; ++c) a.x[c] = float(out.mean[c] + scale * v[c]);
  }
  out.count = count;
  // 3. Root motion, pose variance and R_Q of every action.
  if (predictor != Predictor::kExact) find_anchors(policy, out.mean, step, ws);
  const bool expand = predictor == Predictor::kLocal && policy.pose_expansion_active();
  ws.pose_fallbacks_ = 0;
  if (expand) find_expansion_anchor(policy, out.mean, ws);
  for (int a = 0; a < count; ++a) {
    Candidate& c = out.actions[a];
    float xd[latent::kMaxLatentDim];
    double dev = 0;
    for (int i = 0; i < q; ++i) {
      xd[i] = c.x[i] - x[size_t(i)];
      dev += sq(double(c.x[i]) - out.mean[i]);
    }
    double pv = 0;
    if (predictor == Predictor::kExact) {
      const std::span<const float> cx(c.x, size_t(q));
      latent::latent_velocity(model, cx, std::span<const float>(xd, size_t(q)), ws.latent(),
                              std::span<float>(c.root, 3), latent::kRootVelocityChannels);
      pv = latent::latent_pose_variance(model, cx, ws.latent());
    } else {
      local_root_velocity(policy, c.x, xd, ws, c.root);
      // Uncapped, choose_action evaluates every candidate that can win exactly, so the local
      // bound would only decide among losers: skipped (0, the optimistic bound).
      // With a PoseExpansion every candidate gets its (near-exact) s² here instead.
      pv = expand ? expansion_pose_variance(policy, c.x, ws)
           : policy.local().exact_pose_evaluations >= kMaxActions ? 0.0 : local_pose_variance(policy, c.x, ws);
    }
    c.pose_variance = float(pv);
    c.quality = float(-double(p.c_x) * dev / out.dynamics_variance - double(p.c_y) * pv);
  }
  task_features(policy, x, ws, out);
  return true;
}

bool exact_root_velocity(const Policy& policy, std::span<const float> x, std::span<const float> xdot,
                         float* root) {
  const latent::LatentModel& model = policy.model();
  const latent::LatentModelDesc& d = model.desc();
  const int q = d.latent_dim, rows = model.velocity_rows();
  if (int(x.size()) != q || int(xdot.size()) != q) return false;
  // latent_velocity's sums: k_r = β0 (ẋ·ẋ_r) exp(...), then Σ_r k_r W_r over the root channels.
  const size_t vc = d.velocity_channels.size();
  size_t used = 0;
  while (used < vc && d.velocity_channels[used] < latent::kRootVelocityChannels) ++used;
  double xq[latent::kMaxLatentDim], vq[latent::kMaxLatentDim], acc[latent::kRootVelocityChannels] = {};
  for (int c = 0; c < q; ++c) {
    xq[c] = x[size_t(c)];
    vq[c] = xdot[size_t(c)];
  }
  const double* cols = policy.velocity_columns().data();
  double arg[kBlock], lin[kBlock];
  for (int r0 = 0; r0 < rows; r0 += kBlock) {
    const int len = std::min(kBlock, rows - r0);
    velocity_kernel(cols + r0, size_t(rows), len, q, xq, vq, d.beta, arg, lin);
    scaled_exp(arg, len, 1.0);
    for (int i = 0; i < len; ++i) {
      const double k = d.beta[0] * lin[i] * arg[i];
      const double* w = d.velocity_weights.data() + size_t(r0 + i) * vc;
      for (size_t c = 0; c < used; ++c) acc[c] += k * w[c];
    }
  }
  for (int c = 0; c < latent::kRootVelocityChannels; ++c) root[c] = 0.0f;
  for (size_t c = 0; c < used; ++c) root[d.velocity_channels[c]] = float(acc[c]);
  return true;
}

bool exact_pose_mean(const Policy& policy, std::span<const float> x, ControlWorkspace& ws,
                     std::span<float> y) {
  const latent::LatentModel& model = policy.model();
  const latent::LatentModelDesc& d = model.desc();
  const int q = d.latent_dim, n = model.frame_count();
  if (int(x.size()) != q || ws.kvec_.size() < size_t(n)) return false;
  // latent_pose_mean's kernel k_i = α0 exp(-α1/2 |x - x_i|²) by Policy::frame_columns.
  double xq[latent::kMaxLatentDim];
  for (int c = 0; c < q; ++c) xq[c] = x[size_t(c)];
  double* k = ws.kvec_.data();
  const double* cols = policy.frame_columns().data();
  for (int i0 = 0; i0 < n; i0 += kBlock) {
    const int len = std::min(kBlock, n - i0);
    column_distances(cols + i0, size_t(n), xq, q, len, k + i0);
    for (int i = i0; i < i0 + len; ++i) k[i] = -0.5 * d.alpha[1] * k[i];
  }
  scaled_exp(k, n, d.alpha[0]);
  return latent::latent_pose_mean_from_kernel(model, std::span<const double>(k, size_t(n)), ws.latent(), y);
}

bool strike_joint_position(const Policy& policy, std::span<const float> x, ControlWorkspace& ws,
                           float* position) {
  const latent::LatentModel& model = policy.model();
  const latent::LatentModelDesc& d = model.desc();
  const std::span<const int32_t> channels = policy.strike_channels(), columns = policy.strike_columns();
  const int q = d.latent_dim, n = model.frame_count(), nc = int(channels.size());
  if (nc == 0 || int(x.size()) != q || ws.kvec_.size() < size_t(n)) return false;
  // The chain's channels of g_y(x) = b + Σ_i k(x, x_i) W_i, only those FK needs.
  double v[5 + 7 * kMaxStrikeChain];
  for (int c = 0; c < nc; ++c) v[c] = d.pose_mean[size_t(channels[size_t(c)])];
  const size_t pc = d.pose_channels.size();
  for (int i = 0; i < n; ++i) {
    const double* p = d.x.data() + size_t(i) * size_t(q);
    double a2 = 0;
    for (int c = 0; c < q; ++c) a2 += sq(double(x[size_t(c)]) - p[c]);
    const double k = d.alpha[0] * std::exp(-0.5 * d.alpha[1] * a2);
    const double* w = d.pose_weights.data() + size_t(i) * pc;
    for (int c = 0; c < nc; ++c) {
      if (columns[size_t(c)] >= 0) v[c] += k * w[columns[size_t(c)]];
    }
  }
  // Forward kinematics: the root at (0, height, 0) with its tilt, then each chain joint's local
  // translation and rotation (pose_vector.h), in the order Policy::strike_channels lists them.
  auto quat = [](const double* c) {
    const glm::quat r{static_cast<float>(c[3]), static_cast<float>(c[0]), static_cast<float>(c[1]),
                      static_cast<float>(c[2])};  // (w, x, y, z)
    const float len = glm::length(r);
    return len > 1e-8f ? r / len : glm::quat(1, 0, 0, 0);
  };
  glm::vec3 at(0.0f, float(v[0]), 0.0f);
  glm::quat rot = quat(v + 1);
  const int joints = int(policy.desc().strike_chain.size());
  for (int j = 1; j < joints; ++j) {
    const double* c = v + 5 + 7 * (j - 1);
    at += rot * glm::vec3(float(c[4]), float(c[5]), float(c[6]));
    rot = rot * quat(c);
  }
  position[0] = at.x;
  position[1] = at.y;
  position[2] = at.z;
  return true;
}

void strike_theta(glm::vec2 target, glm::vec2 root, float yaw, float* theta) {
  const glm::vec2 d = target - root;
  const float c = std::cos(yaw), s = std::sin(yaw);
  const glm::vec2 local(c * d.x - s * d.y, s * d.x + c * d.y);
  theta[0] = glm::length(local);
  theta[1] = std::atan2(local.x, local.y);
}

float strike_speed_gate(float speed, float v_min) {
  if (!(v_min > 0.0f)) return 1.0f;
  return std::clamp((speed - 0.5f * v_min) / (0.5f * v_min), 0.0f, 1.0f);
}

void task_features(const Policy& policy, std::span<const float> x, ControlWorkspace& ws,
                   ActionSet& actions) {
  if (policy.desc().task != TaskKind::kStrike) return;
  const float rate = policy.params().step_rate;
  float from[3];
  if (!strike_joint_position(policy, x, ws, from)) return;
  for (int a = 0; a < actions.count; ++a) {
    Candidate& c = actions.actions[a];
    float p[3];
    strike_joint_position(policy, std::span<const float>(c.x, x.size()), ws, p);
    // Into the heading frame of the step's start: rotate by the step's yaw, add its translation.
    const float yaw = c.root[2] / rate, cs = std::cos(yaw), sn = std::sin(yaw);
    c.joint[0] = c.root[0] / rate + cs * p[0] + sn * p[2];
    c.joint[1] = p[1];
    c.joint[2] = c.root[1] / rate - sn * p[0] + cs * p[2];
    const float dx = c.joint[0] - from[0], dy = c.joint[1] - from[1], dz = c.joint[2] - from[2];
    c.joint_speed = std::sqrt(dx * dx + dy * dy + dz * dz) * rate;
  }
}

float task_reward(const Policy& policy, std::span<const float> theta, const Candidate& c) {
  const PolicyParams& p = policy.params();
  if (policy.desc().task == TaskKind::kStrike) {
    const float dx = c.joint[0] - theta[0] * std::sin(theta[1]);
    const float dz = c.joint[2] - theta[0] * std::cos(theta[1]);
    return std::exp(-p.kappa * std::sqrt(dx * dx + dz * dz)) *
           strike_speed_gate(c.joint_speed, policy.desc().strike_speed);
  }
  const float speed2 = c.root[0] * c.root[0] + c.root[1] * c.root[1];
  const float error = speed2 > 1e-8f ? std::fabs(wrap_angle(std::atan2(c.root[0], c.root[1]) - theta[0]))
                                     : kPi;
  return std::exp(-p.kappa * error);
}

void advance_task(const Policy& policy, std::span<const float> theta, const Candidate& c,
                  std::span<float> theta_next) {
  const float rate = policy.params().step_rate;
  if (policy.desc().task == TaskKind::kStrike) {
    // The target in the new root frame: undo the step's translation, then its yaw.
    const float tx = theta[0] * std::sin(theta[1]) - c.root[0] / rate;
    const float tz = theta[0] * std::cos(theta[1]) - c.root[1] / rate;
    const float yaw = c.root[2] / rate, cs = std::cos(yaw), sn = std::sin(yaw);
    const float nx = cs * tx - sn * tz, nz = sn * tx + cs * tz;
    theta_next[0] = std::sqrt(nx * nx + nz * nz);
    theta_next[1] = std::atan2(nx, nz);
    return;
  }
  theta_next[0] = wrap_angle(theta[0] - c.root[2] / rate);
}

int grid_weights(const PolicyDesc& d, std::span<const float> theta, int* cell, float* weight) {
  int i0[kMaxTaskDims] = {0, 0}, i1[kMaxTaskDims] = {0, 0};
  float f[kMaxTaskDims] = {0, 0};
  for (int k = 0; k < d.task_dims; ++k) {
    const int g = d.grid[size_t(k)];
    const float lo = d.grid_min[size_t(k)], hi = d.grid_max[size_t(k)];
    float t = std::isfinite(theta[size_t(k)]) ? theta[size_t(k)] : lo;
    if (d.periodic[size_t(k)]) {
      const float u = (t - lo) / (hi - lo) * float(g);
      const float fl = std::floor(u);
      f[k] = u - fl;
      int i = int(std::fmod(double(fl), double(g)));
      if (i < 0) i += g;
      i0[k] = i;
      i1[k] = (i + 1) % g;
    } else {
      const float u = std::clamp((t - lo) / (hi - lo) * float(g - 1), 0.0f, float(g - 1));
      const int i = std::min(int(u), g - 2);
      i0[k] = i;
      i1[k] = i + 1;
      f[k] = u - float(i);
    }
  }
  if (d.task_dims == 1) {
    cell[0] = i0[0];
    weight[0] = 1.0f - f[0];
    cell[1] = i1[0];
    weight[1] = f[0];
    return 2;
  }
  const int g0 = d.grid[0];
  cell[0] = i0[0] + g0 * i0[1];
  weight[0] = (1 - f[0]) * (1 - f[1]);
  cell[1] = i1[0] + g0 * i0[1];
  weight[1] = f[0] * (1 - f[1]);
  cell[2] = i0[0] + g0 * i1[1];
  weight[2] = (1 - f[0]) * f[1];
  cell[3] = i1[0] + g0 * i1[1];
  weight[3] = f[0] * f[1];
  return 4;
}

int nearest_samples(const Policy& policy, std::span<const float> query,
                    std::span<const int> candidates, int k, int* index, float* weight) {
  const int q2 = 2 * policy.latent_dim();
  const int total = candidates.empty() ? policy.sample_count() : int(candidates.size());
  k = std::min({k, total, kMaxNeighbours});
  float best[kMaxNeighbours], d2[kBlock];
  int count = 0;
  if (candidates.empty()) {
    // Every sample: a block of rows of Policy::sample_columns at a time.
    const float* cols = policy.sample_columns().data();
    for (int i0 = 0; i0 < total; i0 += kBlock) {
      const int len = std::min(kBlock, total - i0);
      column_distances(cols + i0, size_t(total), query.data(), q2, len, d2);
      select_nearest(d2, nullptr, i0, len, k, index, best, count);
    }
  } else {
    const float* pts = policy.scaled_samples().data();
    for (int t = 0; t < total; ++t) {
      const float* p = pts + size_t(candidates[size_t(t)]) * size_t(q2);
      float d = 0;
      for (int c = 0; c < q2; ++c) d += (query[size_t(c)] - p[c]) * (query[size_t(c)] - p[c]);
      select_nearest(&d, candidates.data() + t, 0, 1, k, index, best, count);
    }
  }
  inverse_square_weights(best, count, weight);
  return count;
}

void inverse_square_weights(const float* d2, int k, float* weight) {
  float sum = 0;
  for (int j = 0; j < k; ++j) {
    weight[j] = 1.0f / (d2[j] + 1e-12f);
    sum += weight[j];
  }
  for (int j = 0; j < k; ++j) weight[j] /= sum;
}

float estimate_value(const Policy& policy, std::span<const float> x, std::span<const float> xdot,
                     std::span<const float> theta, Predictor predictor, ControlWorkspace& ws) {
  const int q = policy.latent_dim();
  const float vs = policy.params().velocity_scale;
  float qv[2 * latent::kMaxLatentDim];
  for (int c = 0; c < q; ++c) {
    qv[c] = x[size_t(c)];
    qv[q + c] = vs * xdot[size_t(c)];
  }
  int index[kMaxNeighbours];
  float weight[kMaxNeighbours];
  int k = 0;
  if (predictor != Predictor::kExact) {
    // The pool build_actions left, by its columns (the same distances as nearest_samples).
    const int m = ws.pool_count_;
    k = std::min({policy.params().neighbours, m, kMaxNeighbours});
    float d2[kBlock], best[kMaxNeighbours];
    int count = 0;
    for (int j0 = 0; j0 < m; j0 += kBlock) {
      const int len = std::min(kBlock, m - j0);
      column_distances(ws.pool_cols_.data() + j0, size_t(m), qv, 2 * q, len, d2);
      select_nearest(d2, ws.pool_.data() + j0, 0, len, k, index, best, count);
    }
    inverse_square_weights(best, count, weight);
    k = count;
  } else {
    k = nearest_samples(policy, std::span<const float>(qv, size_t(2 * q)), {},
                        policy.params().neighbours, index, weight);
  }
  int cell[4];
  float cw[4];
  const int cells = grid_weights(policy.desc(), theta, cell, cw);
  const size_t stride = size_t(policy.desc().cells());
  const float* values = policy.desc().values.data();
  float v = 0;
  for (int j = 0; j < k; ++j) {
    const float* row = values + size_t(index[j]) * stride;
    float s = 0;
    for (int g = 0; g < cells; ++g) s += cw[g] * row[cell[g]];
    v += weight[j] * s;
  }
  return v;
}

Choice choose_action(const Policy& policy, std::span<const float> x, const ActionSet& actions,
                     std::span<const float> theta, Predictor predictor, ControlWorkspace& ws) {
  const int q = policy.latent_dim();
  const float gamma = policy.params().discount;
  const float cy = policy.params().c_y;
  // Scores with the candidates' pose variances (exact, or kLocal's local GP); kLocal also keeps
  // the optimistic score without the pose term.
  float score[kMaxActions], optimistic[kMaxActions], reward[kMaxActions], value[kMaxActions];
  float next[kMaxTaskDims];
  for (int a = 0; a < actions.count; ++a) {
    const Candidate& c = actions.actions[a];
    float xd[latent::kMaxLatentDim];
    for (int i = 0; i < q; ++i) xd[i] = c.x[i] - x[size_t(i)];
    reward[a] = task_reward(policy, theta, c);
    advance_task(policy, theta, c, std::span<float>(next, size_t(policy.desc().task_dims)));
    value[a] = estimate_value(policy, std::span<const float>(c.x, size_t(q)),
                              std::span<const float>(xd, size_t(q)),
                              std::span<const float>(next, size_t(policy.desc().task_dims)),
                              predictor, ws);
    score[a] = reward[a] + c.quality + gamma * value[a];
    optimistic[a] = score[a] + cy * c.pose_variance;
  }
  Choice best;
  best.score = -INFINITY;
  // kExact, and kLocal with a PoseExpansion: every candidate's s² is already in its quality.
  const bool expanded = predictor == Predictor::kLocal && policy.pose_expansion_active();
  if (predictor == Predictor::kExact || expanded) {
    for (int a = 0; a < actions.count; ++a) {
      if (score[a] > best.score) best = {a, score[a], reward[a], value[a], actions.actions[a].pose_variance};
    }
    if (expanded) ws.exact_evaluations_ = ws.pose_fallbacks_;
    return best;
  }
  // kLocal: the local pose variance only bounds the exact one from above (a local GP conditions
  // on fewer rows), and R_Q's c_y is large (0.04/μσ), so its errors reorder the candidates. The
  // exact variance is evaluated lazily (branch and bound): candidates in order of their score
  // without the pose term (an upper bound of the exact score, since s² >= 0), until no remaining
  // candidate can beat the best exact score. The choice is then the one the exact pose variance
  // gives, at a few O(N²) evaluations instead of 17.
  int order[kMaxActions];
  for (int a = 0; a < actions.count; ++a) order[a] = a;
  std::sort(order, order + actions.count, [&](int u, int v) {
    return optimistic[u] > optimistic[v] || (optimistic[u] == optimistic[v] && u < v);
  });
  // Candidates left unevaluated (at the cap) keep their local-GP score, a lower bound.
  ws.exact_evaluations_ = 0;
  const int cap = policy.local().exact_pose_evaluations;
  float exact_best = -INFINITY, exact[kMaxActions];
  for (int a = 0; a < actions.count; ++a) exact[a] = actions.actions[a].pose_variance;
  // LocalOptions::kernel_bound: s = sqrt(s²) is 1-Lipschitz in the kernel metric,
  // |s(x) - s(y)| <= d_k(x, y) = sqrt(2 α0 (1 - exp(-α1/2 |x - y|²))) (the posterior covariance
  // operator lies between 0 and I), so every evaluated candidate e bounds the others from below,
  // s(c) >= s(e) - d_k(c, e). A candidate whose score with that bound is already below the best
  // exact score cannot win and is skipped. The slack covers the rounding of s² near 0.
  const latent::LatentModelDesc& md = policy.model().desc();
  const bool bound = policy.local().kernel_bound;
  const double slack = 1e-5 * std::sqrt(md.alpha[0]);
  double root_s2[kMaxActions];
  int evaluated[kMaxActions], evaluated_count = 0;
  for (int i = 0; i < actions.count && ws.exact_evaluations_ < cap; ++i) {
    const int a = order[i];
    if (!(optimistic[a] > exact_best)) break;
    const Candidate& c = actions.actions[a];
    if (bound && evaluated_count > 0) {
      double lower = 0;
      for (int j = 0; j < evaluated_count; ++j) {
        const float* e = actions.actions[evaluated[j]].x;
        double d2 = 0;
        for (int k = 0; k < q; ++k) d2 += sq(double(c.x[k]) - e[k]);
        const double dk = std::sqrt(-2.0 * md.alpha[0] * std::expm1(-0.5 * md.alpha[1] * d2));
        lower = std::max(lower, root_s2[evaluated[j]] - dk - slack);
      }
      if (optimistic[a] - float(double(cy) * lower * lower) < exact_best) {
        score[a] = -INFINITY;  // provably below the best: never chosen
        continue;
      }
    }
    const double pv = predictor == Predictor::kSparse ? sparse_pose_variance(policy, c.x, ws)
                                                      : exact_pose_variance(policy, c.x, ws);
    ++ws.exact_evaluations_;
    score[a] = optimistic[a] - float(double(cy) * pv);
    exact[a] = float(pv);
    exact_best = std::max(exact_best, score[a]);
    root_s2[a] = std::sqrt(pv);
    evaluated[evaluated_count++] = a;
  }
  for (int a = 0; a < actions.count; ++a) {
    if (score[a] > best.score) best = {a, score[a], reward[a], value[a], exact[a]};
  }
  return best;
}

}  // namespace anima::control
