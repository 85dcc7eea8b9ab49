// Pose GP, velocity GP and GPDM dynamics terms of the latent objective (Levine et al. 2012, §4.1)
// and their gradients (Grochow et al. 2004; Wang et al. 2008).
#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "terms.h"

namespace anima::bake::latent::detail {

Mat fresh_matrix(Eigen::Index rows, Eigen::Index cols) {
  Mat m(rows, cols);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t begin = reinterpret_cast<uintptr_t>(m.data());
  const uintptr_t end = begin + static_cast<uintptr_t>(m.size()) * sizeof(double);
  const uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1), last = end & ~(kHuge - 1);
  if (last > first && end - begin >= 2 * kHuge) {
    madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);  // advice only
  }
#endif
  return m;
}

Structure make_structure(const std::vector<Segment>& segments, int frame_count) {
  Structure s;
  s.segment_of.assign(static_cast<size_t>(frame_count), 0);
  for (size_t k = 0; k < segments.size(); ++k) {
    const Segment& g = segments[k];
    for (int t = g.start; t < g.start + g.count; ++t) {
      s.segment_of[static_cast<size_t>(t)] = static_cast<int>(k);
      const int local = t - g.start;
      if (local >= 1) s.velocity_t.push_back(t);
      if (local >= 2) s.dynamics_t.push_back(t);
      if (local <= 1) s.first_frames.push_back(t);
    }
  }
  return s;
}

#if defined(ANIMA_HAVE_OPENBLAS)
// With OpenBLAS (bake/latent/CMakeLists.txt): LAPACK's blocked Cholesky, solve and inverse, about
// 10x Eigen's without -march at N = 900-1800 (docs/benchmarks.md).
extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             double* b, const int* ldb, int* info);
void dpotri_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void openblas_set_num_threads(int threads);
}

namespace {
// OpenBLAS's kernels run on the calling thread only, from the moment this library is loaded.
// The objective already overlaps the connectivity term with the GP terms on two threads;
// OpenBLAS's own pool on top of that oversubscribes two cores (on a loaded machine it spun: 110 s
// wall for 3 s of CPU), and its multi-threaded results depend on thread timing, which broke
// training's determinism (tests/bake/latent/train_test.cpp).
const bool kBlasSingleThreaded = (openblas_set_num_threads(1), true);
}  // namespace

bool gp_marginal(const Mat& K, const Mat& Z, bool want_gradient, GpMarginal& out) {
  const int n = static_cast<int>(K.rows());
  Mat L = fresh_matrix(n, n);
  L = K;
  int info = 0;
  dpotrf_("L", &n, L.data(), &n, &info);
  if (info != 0) return false;
  double logdet = 0.0;
  for (int i = 0; i < n; ++i) {
    const double v = L(i, i);
    if (!(v > 0.0) || !std::isfinite(v)) return false;
    logdet += 2.0 * std::log(v);
  }
  out.alpha = Z;
  const int nrhs = static_cast<int>(Z.cols());
  dpotrs_("L", &n, &nrhs, L.data(), &n, out.alpha.data(), &n, &info);
  if (info != 0) return false;
  out.inner = Z.cwiseProduct(out.alpha).colwise().sum().transpose();
  const double d = static_cast<double>(Z.cols());
  out.value = -0.5 * out.inner.sum() - 0.5 * d * logdet;
  if (!std::isfinite(out.value)) return false;
  if (want_gradient) {
    dpotri_("L", &n, L.data(), &n, &info);  // K⁻¹ in the lower triangle
    if (info != 0) return false;
    L.triangularView<Eigen::Lower>() *= -0.5 * d;  // the upper triangle is never read
    L.selfadjointView<Eigen::Lower>().rankUpdate(out.alpha, 0.5);  // dsyrk
    out.dK = fresh_matrix(n, n);
    out.dK = L.selfadjointView<Eigen::Lower>();
  }
  return true;
}
#else
bool gp_marginal(const Mat& K, const Mat& Z, bool want_gradient, GpMarginal& out) {
  const Eigen::LLT<Mat> llt(K);
  if (llt.info() != Eigen::Success) return false;
  const auto& L = llt.matrixLLT();
  double logdet = 0.0;
  for (Eigen::Index i = 0; i < L.rows(); ++i) {
    const double v = L(i, i);
    if (!(v > 0.0) || !std::isfinite(v)) return false;
    logdet += 2.0 * std::log(v);
  }
  out.alpha = llt.solve(Z);
  out.inner = Z.cwiseProduct(out.alpha).colwise().sum().transpose();
  const double d = static_cast<double>(Z.cols());
  out.value = -0.5 * out.inner.sum() - 0.5 * d * logdet;
  if (!std::isfinite(out.value)) return false;
  if (want_gradient) {
    // K⁻¹ = L⁻ᵀ L⁻¹ by a triangular inversion and a symmetric rank update, which costs half
    // of the general product llt.solve(I) amounts to.
    Mat linv = Mat::Identity(K.rows(), K.cols());
    llt.matrixL().solveInPlace(linv);
    Mat kinv = Mat::Zero(K.rows(), K.cols());
    kinv.selfadjointView<Eigen::Lower>().rankUpdate(linv.transpose(), -0.5 * d);
    kinv.selfadjointView<Eigen::Lower>().rankUpdate(out.alpha, 0.5);
    out.dK = kinv.selfadjointView<Eigen::Lower>();
  }
  return true;
}
#endif

Mat squared_distances(const Mat& A) {
  const Vec sq = A.rowwise().squaredNorm();
  Mat D = fresh_matrix(A.rows(), A.rows());
  D.noalias() = -2.0 * (A * A.transpose());
  D.colwise() += sq;
  D.rowwise() += sq.transpose();
  D = D.cwiseMax(0.0);
  D.diagonal().setZero();
  return D;
}

namespace {

// Adds to gU the input gradient of an RBF block: with P = G ∘ (a1 E), dL/du_i = -2 a2 Σ_j P_ij
// (u_i - u_j), which is -2 a2 (diag(P 1) U - P U).
void rbf_input_gradient(const Mat& U, const Mat& P, double a2, Mat& gU) {
  const Vec rows = P.rowwise().sum();
  gU.noalias() -= 2.0 * a2 * (rows.asDiagonal() * U);
  gU.noalias() += 2.0 * a2 * (P * U);
}

}  // namespace

bool pose_term(const Mat& X, const double la[3], const Mat& Y, const Vec& lw, double& value,
               Mat* gX, double* gla, Vec* glw) {
  const double a1 = std::exp(la[0]), a2 = std::exp(la[1]), a3 = std::exp(la[2]);
  const Eigen::Index n = X.rows();
  const Mat D2 = squared_distances(X);
  Mat E = fresh_matrix(n, n);
  E = (-0.5 * a2 * D2).array().exp().matrix() * a1;  // a1 exp(-a2/2 r²)
  Mat K = fresh_matrix(n, n);
  K = E;
  K.diagonal().array() += 1.0 / a3;
  const Vec w = lw.array().exp().matrix();
  const Mat Z = Y * w.asDiagonal();
  const bool want = gX || gla || glw;
  GpMarginal gp;
  if (!gp_marginal(K, Z, want, gp)) return false;
  value = gp.value + static_cast<double>(n) * lw.sum();
  if (!want) return true;
  E = gp.dK.cwiseProduct(E);  // P
  const Mat& P = E;
  if (gX) rbf_input_gradient(X, P, a2, *gX);
  if (gla) {
    gla[0] += P.sum();
    gla[1] += -0.5 * a2 * P.cwiseProduct(D2).sum();
    gla[2] += -gp.dK.trace() / a3;
  }
  if (glw) *glw += (Vec::Constant(lw.size(), static_cast<double>(n)) - gp.inner);
  return true;
}

bool velocity_term(const Mat& X, const Structure& s, const double lb[4], const Mat& Ydot,
                   const Vec& lwv, double& value, Mat* gX, double* glb, Vec* glwv) {
  const Eigen::Index m = static_cast<Eigen::Index>(s.velocity_t.size());
  const Eigen::Index q = X.cols();
  if (m == 0 || Ydot.cols() == 0) {
    value = 0.0;
    return true;
  }
  const double b1 = std::exp(lb[0]), b2 = std::exp(lb[1]), b3 = std::exp(lb[2]),
               b4 = std::exp(lb[3]);
  Mat P(m, q), V(m, q);
  for (Eigen::Index r = 0; r < m; ++r) {
    const int t = s.velocity_t[static_cast<size_t>(r)];
    P.row(r) = X.row(t);
    V.row(r) = X.row(t) - X.row(t - 1);
  }
  Mat lin = fresh_matrix(m, m);
  lin.noalias() = V * V.transpose();
  const Mat A2 = squared_distances(P);
  const Mat B2 = squared_distances(V);
  Mat E = fresh_matrix(m, m);
  E = (-0.5 * b2 * A2 - 0.5 * b3 * B2).array().exp().matrix();
  Mat K = fresh_matrix(m, m);
  K = b1 * lin.cwiseProduct(E);
  K.diagonal().array() += 1.0 / b4;
  const Vec w = lwv.array().exp().matrix();
  const Mat Z = Ydot * w.asDiagonal();
  const bool want = gX || glb || glwv;
  GpMarginal gp;
  if (!gp_marginal(K, Z, want, gp)) return false;
  value = gp.value + static_cast<double>(m) * lwv.sum();
  if (!want) return true;
  Mat F = fresh_matrix(m, m);
  F = gp.dK.cwiseProduct(E);
  Mat FL = fresh_matrix(m, m);
  FL = F.cwiseProduct(lin);
  if (glb) {
    glb[0] += b1 * FL.sum();
    glb[1] += -0.5 * b1 * b2 * FL.cwiseProduct(A2).sum();
    glb[2] += -0.5 * b1 * b3 * FL.cwiseProduct(B2).sum();
    glb[3] += -gp.dK.trace() / b4;
  }
  if (glwv) *glwv += (Vec::Constant(lwv.size(), static_cast<double>(m)) - gp.inner);
  if (gX) {
    // Position input: the RBF factor only. Velocity input: the linear factor and its RBF.
    Mat gP = Mat::Zero(m, q);
    rbf_input_gradient(P, b1 * FL, b2, gP);
    const Vec fl_rows = FL.rowwise().sum();
    Mat gV = 2.0 * b1 * (F * V);
    gV.noalias() -= 2.0 * b1 * b3 * (fl_rows.asDiagonal() * V);
    gV.noalias() += 2.0 * b1 * b3 * (FL * V);
    for (Eigen::Index r = 0; r < m; ++r) {
      const int t = s.velocity_t[static_cast<size_t>(r)];
      gX->row(t) += gP.row(r) + gV.row(r);
      gX->row(t - 1) -= gV.row(r);
    }
  }
  return true;
}

bool dynamics_term(const Mat& X, const Structure& s, const ObjectiveOptions& o, double& value,
                   Mat* gX) {
  const Eigen::Index q = X.cols();
  const double g1 = o.dynamics_gamma[0], g2 = o.dynamics_gamma[1], g3 = o.dynamics_gamma[2];
  const double prior_var =
      o.first_frames_variance > 0.0 ? o.first_frames_variance : g1 + g3;
  value = 0.0;
  for (int t : s.first_frames) {
    value += -0.5 * X.row(t).squaredNorm() / prior_var;
    if (gX) gX->row(t) -= X.row(t) / prior_var;
  }
  const Eigen::Index m = static_cast<Eigen::Index>(s.dynamics_t.size());
  if (m == 0) return true;
  const bool velocity_input = o.dynamics_input == DynamicsInput::kPreviousVelocity;
  Mat U(m, 2 * q), Out(m, q);
  for (Eigen::Index r = 0; r < m; ++r) {
    const int t = s.dynamics_t[static_cast<size_t>(r)];
    U.row(r).head(q) = X.row(t - 1);
    U.row(r).tail(q) = velocity_input ? Mat(X.row(t - 1) - X.row(t - 2)) : Mat(X.row(t - 2));
    Out.row(r) = X.row(t);
  }
  const Mat D2 = squared_distances(U);
  Mat E = fresh_matrix(m, m);
  E = (-0.5 * g2 * D2).array().exp().matrix() * g1;
  Mat K = fresh_matrix(m, m);
  K = E;
  K.diagonal().array() += g3;
  GpMarginal gp;
  if (!gp_marginal(K, Out, gX != nullptr, gp)) return false;
  value += gp.value;
  if (!gX) return true;
  Mat gU = Mat::Zero(m, 2 * q);
  rbf_input_gradient(U, gp.dK.cwiseProduct(E), g2, gU);
  for (Eigen::Index r = 0; r < m; ++r) {
    const int t = s.dynamics_t[static_cast<size_t>(r)];
    gX->row(t) -= gp.alpha.row(r);  // d/dZ of -1/2 tr(Zᵀ K⁻¹ Z)
    gX->row(t - 1) += gU.row(r).head(q);
    if (velocity_input) {
      gX->row(t - 1) += gU.row(r).tail(q);
      gX->row(t - 2) -= gU.row(r).tail(q);
    } else {
      gX->row(t - 2) += gU.row(r).tail(q);
    }
  }
  return true;
}

}  // namespace anima::bake::latent::detail
