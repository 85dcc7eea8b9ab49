// Brute-force references for the latent predictor, straight from the kernel formulas in
// anima/latent/model.h: build K from the model's own inputs (latent points, velocity rows,
// dynamics rows, inducing points) and hyperparameters, factor it (Cholesky, in double) and solve,
// never touching the K⁻¹ matrices the model stores. s²(x) = k(x,x) - kᵀ K⁻¹ k then checks the
// runtime's stored inverse, its kernel vector and its quadratic form all at once.
//
// O(N³) per call: for tests on models of at most a few hundred frames.
#pragma once

#include <doctest/doctest.h>

#include <cmath>
#include <span>
#include <vector>

#include "anima/latent/model.h"

namespace anima::test::latent_ref {

using anima::latent::DynamicsInput;
using anima::latent::LatentModel;

// Lower Cholesky factor of the symmetric positive definite n x n row-major matrix `a`.
inline std::vector<double> cholesky(std::vector<double> a, int n) {
  for (int j = 0; j < n; ++j) {
    double d = a[size_t(j * n + j)];
    for (int k = 0; k < j; ++k) d -= a[size_t(j * n + k)] * a[size_t(j * n + k)];
    REQUIRE_MESSAGE(d > 0.0, "reference kernel matrix is not positive definite at row " << j);
    const double l = std::sqrt(d);
    a[size_t(j * n + j)] = l;
    for (int i = j + 1; i < n; ++i) {
      double s = a[size_t(i * n + j)];
      for (int k = 0; k < j; ++k) s -= a[size_t(i * n + k)] * a[size_t(j * n + k)];
      a[size_t(i * n + j)] = s / l;
    }
    for (int k = j + 1; k < n; ++k) a[size_t(j * n + k)] = 0.0;
  }
  return a;
}

// kᵀ A⁻¹ k from the Cholesky factor L of A: |L⁻¹ k|².
inline double quad_form(const std::vector<double>& L, int n, const std::vector<double>& k) {
  std::vector<double> z(size_t(n), 0.0);
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    double acc = k[size_t(i)];
    for (int j = 0; j < i; ++j) acc -= L[size_t(i * n + j)] * z[size_t(j)];
    z[size_t(i)] = acc / L[size_t(i * n + i)];
    s += z[size_t(i)] * z[size_t(i)];
  }
  return s;
}

// aᵀ A⁻¹ b from the Cholesky factor L of A.
inline double bilinear(const std::vector<double>& L, int n, const std::vector<double>& a,
                       const std::vector<double>& b) {
  auto forward = [&](const std::vector<double>& k) {
    std::vector<double> z(size_t(n), 0.0);
    for (int i = 0; i < n; ++i) {
      double acc = k[size_t(i)];
      for (int j = 0; j < i; ++j) acc -= L[size_t(i * n + j)] * z[size_t(j)];
      z[size_t(i)] = acc / L[size_t(i * n + i)];
    }
    return z;
  };
  const auto za = forward(a), zb = forward(b);
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += za[size_t(i)] * zb[size_t(i)];
  return s;
}

inline double sq_dist(const double* a, const double* b, int dim) {
  double s = 0.0;
  for (int c = 0; c < dim; ++c) s += (a[c] - b[c]) * (a[c] - b[c]);
  return s;
}

inline std::vector<double> to_double(std::span<const float> x) {
  return std::vector<double>(x.begin(), x.end());
}

// Pose GP: K_ij = α1 exp(-α2/2 |x_i - x_j|²) + δ_ij / α3 over the model's latent points.
inline std::vector<double> pose_factor(const LatentModel& m) {
  const auto& d = m.desc();
  const int n = m.frame_count(), q = m.latent_dim();
  std::vector<double> K(static_cast<size_t>(n * n));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      K[size_t(i * n + j)] =
          d.alpha[0] * std::exp(-0.5 * d.alpha[1] * sq_dist(&d.x[size_t(i * q)], &d.x[size_t(j * q)], q)) +
          (i == j ? 1.0 / d.alpha[2] : 0.0);
    }
  }
  return cholesky(std::move(K), n);
}

inline std::vector<double> pose_kvec(const LatentModel& m, const std::vector<double>& x) {
  const auto& d = m.desc();
  const int n = m.frame_count(), q = m.latent_dim();
  std::vector<double> k(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    k[size_t(i)] = d.alpha[0] * std::exp(-0.5 * d.alpha[1] * sq_dist(x.data(), &d.x[size_t(i * q)], q));
  }
  return k;
}

// Noise-free posterior covariance of the pose GP between latent points a and b.
inline double pose_covariance(const LatentModel& m, const std::vector<double>& L,
                              const std::vector<double>& a, const std::vector<double>& b) {
  const auto& d = m.desc();
  const double kab = d.alpha[0] * std::exp(-0.5 * d.alpha[1] * sq_dist(a.data(), b.data(), m.latent_dim()));
  return kab - bilinear(L, m.frame_count(), pose_kvec(m, a), pose_kvec(m, b));
}

inline double pose_variance(const LatentModel& m, const std::vector<double>& L,
                            const std::vector<double>& x) {
  return m.desc().alpha[0] - quad_form(L, m.frame_count(), pose_kvec(m, x));
}

// Velocity GP: k = β1 ẋᵀẋ' exp(-β2/2 |x - x'|² - β3/2 |ẋ - ẋ'|²) + δ / β4 over the velocity rows.
inline double velocity_kernel(const LatentModel& m, const double* x, const double* xd,
                              const double* x2, const double* xd2) {
  const auto& d = m.desc();
  const int q = m.latent_dim();
  double lin = 0.0;
  for (int c = 0; c < q; ++c) lin += xd[c] * xd2[c];
  return d.beta[0] * lin *
         std::exp(-0.5 * d.beta[1] * sq_dist(x, x2, q) - 0.5 * d.beta[2] * sq_dist(xd, xd2, q));
}

inline double velocity_variance(const LatentModel& m, const std::vector<double>& x,
                                const std::vector<double>& xd) {
  const int r = m.velocity_rows(), q = m.latent_dim();
  const auto P = m.velocity_positions();
  const auto S = m.velocity_steps();
  std::vector<double> K(static_cast<size_t>(r * r)), k(static_cast<size_t>(r));
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < r; ++j) {
      K[size_t(i * r + j)] = velocity_kernel(m, &P[size_t(i * q)], &S[size_t(i * q)],
                                             &P[size_t(j * q)], &S[size_t(j * q)]) +
                             (i == j ? m.velocity_noise() : 0.0);
    }
    k[size_t(i)] = velocity_kernel(m, x.data(), xd.data(), &P[size_t(i * q)], &S[size_t(i * q)]);
  }
  return velocity_kernel(m, x.data(), xd.data(), x.data(), xd.data()) -
         quad_form(cholesky(std::move(K), r), r, k);
}

// Dynamics GP: k(u, u') = γ1 exp(-γ2/2 |u - u'|²) + δ γ3 with u = [x_t, x_prev] (or
// [x_t, x_t - x_prev] for the velocity-input variant).
inline double dynamics_variance(const LatentModel& m, const std::vector<double>& x_t,
                                const std::vector<double>& x_prev) {
  const auto& d = m.desc();
  const int r = m.dynamics_rows(), q = m.latent_dim();
  const auto U = m.dynamics_inputs();
  std::vector<double> u(static_cast<size_t>(2 * q));
  for (int c = 0; c < q; ++c) {
    u[size_t(c)] = x_t[size_t(c)];
    u[size_t(q + c)] = d.dynamics_input == DynamicsInput::kPreviousVelocity
                           ? x_t[size_t(c)] - x_prev[size_t(c)]
                           : x_prev[size_t(c)];
  }
  std::vector<double> K(static_cast<size_t>(r * r)), k(static_cast<size_t>(r));
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < r; ++j) {
      K[size_t(i * r + j)] = d.gamma[0] * std::exp(-0.5 * d.gamma[1] *
                                                   sq_dist(&U[size_t(i * 2 * q)], &U[size_t(j * 2 * q)], 2 * q)) +
                             (i == j ? d.gamma[2] : 0.0);
    }
    k[size_t(i)] = d.gamma[0] * std::exp(-0.5 * d.gamma[1] * sq_dist(u.data(), &U[size_t(i * 2 * q)], 2 * q));
  }
  return d.gamma[0] - quad_form(cholesky(std::move(K), r), r, k);
}

// Sparse (subset of regressors) variance over the m inducing points Xm, the bake's definition
// (bake/latent/src/model_build.cpp): s² = k(x,x) - kᵀ K_mm⁻¹ k + kᵀ Σ k with
// K_mm = k(Xm, Xm) + 1e-6 α1 I and Σ = (K_mm + α3 K_mn K_nm)⁻¹.
inline double sparse_variance(const LatentModel& m, const std::vector<double>& x) {
  const auto& d = m.desc();
  const int s = m.sparse_count(), n = m.frame_count(), q = m.latent_dim();
  const auto rbf = [&](const double* a, const double* b) {
    return d.alpha[0] * std::exp(-0.5 * d.alpha[1] * sq_dist(a, b, q));
  };
  std::vector<double> Kmm(static_cast<size_t>(s * s)), A(static_cast<size_t>(s * s)), Kmn(static_cast<size_t>(s * n)), k(static_cast<size_t>(s));
  for (int i = 0; i < s; ++i) {
    for (int t = 0; t < n; ++t) Kmn[size_t(i * n + t)] = rbf(&d.sparse_points[size_t(i * q)], &d.x[size_t(t * q)]);
    k[size_t(i)] = rbf(x.data(), &d.sparse_points[size_t(i * q)]);
  }
  for (int i = 0; i < s; ++i) {
    for (int j = 0; j < s; ++j) {
      Kmm[size_t(i * s + j)] = rbf(&d.sparse_points[size_t(i * q)], &d.sparse_points[size_t(j * q)]) +
                               (i == j ? 1e-6 * d.alpha[0] : 0.0);
      double acc = 0.0;
      for (int t = 0; t < n; ++t) acc += Kmn[size_t(i * n + t)] * Kmn[size_t(j * n + t)];
      A[size_t(i * s + j)] = Kmm[size_t(i * s + j)] + d.alpha[2] * acc;
    }
  }
  return d.alpha[0] - quad_form(cholesky(Kmm, s), s, k) + quad_form(cholesky(A, s), s, k);
}

// The inversion objective of §6.3 (runtime/latent/src/invert.cpp's header):
// E(x) = |W (y - g_y(x))|² / (2 S) + d/2 ln S, S = s²(x) + 1/α3, over the d modelled channels,
// with g_y(x) = b + Σ_i k_i(x) w_i from the model's weights and s² from the reference factor L.
inline double inversion_objective(const LatentModel& m, const std::vector<double>& L,
                                  std::span<const float> y, const std::vector<double>& x) {
  const auto& d = m.desc();
  const size_t pc = d.pose_channels.size();
  const auto k = pose_kvec(m, x);
  double rr = 0.0;
  for (size_t c = 0; c < pc; ++c) {
    double g = 0.0;
    for (int i = 0; i < m.frame_count(); ++i) g += k[size_t(i)] * d.pose_weights[size_t(i) * pc + c];
    const int ch = d.pose_channels[c];
    const double r = d.pose_scale[c] * (double(y[size_t(ch)]) - d.pose_mean[size_t(ch)] - g);
    rr += r * r;
  }
  const double S = std::max(pose_variance(m, L, x), 0.0) + m.pose_noise();
  return 0.5 * rr / S + 0.5 * double(pc) * std::log(S);
}

// Central-difference gradient of inversion_objective (step h in latent units).
inline std::vector<double> inversion_gradient_fd(const LatentModel& m, const std::vector<double>& L,
                                                 std::span<const float> y, std::vector<double> x,
                                                 double h) {
  std::vector<double> g(x.size());
  for (size_t c = 0; c < x.size(); ++c) {
    const double x0 = x[c];
    x[c] = x0 + h;
    const double fp = inversion_objective(m, L, y, x);
    x[c] = x0 - h;
    const double fm = inversion_objective(m, L, y, x);
    x[c] = x0;
    g[c] = (fp - fm) / (2.0 * h);
  }
  return g;
}

inline double norm(const std::vector<double>& v) {
  double s = 0.0;
  for (double e : v) s += e * e;
  return std::sqrt(s);
}

}  // namespace anima::test::latent_ref
