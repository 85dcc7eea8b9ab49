// Connectivity prior Φ_C (Levine et al. 2012, §4.2 and Appendix B).
//
// w_ij = b_ij (|x_i - x_j|² + ε)^(-p/2) (b_ij the optional temporal-neighbour bonus, w_ii = 0),
// T = diag(Σ_j w_ij), H = T^-½ W T^-½ - I, K_d = exp(β H) = U e^{βΛ} Uᵀ, Φ_C = w_c Σ ln K_d.
//
// Reverse mode: with A = w_c / K_d (0 where clamped) and
// Q_ij = (e^{βλ_i} - e^{βλ_j}) / (λ_i - λ_j) (Q_ii = β e^{βλ_i}), dΦ/dH = U ((Uᵀ A U) ∘ Q) Uᵀ.
// Eigenpairs whose e^{βλ} is far below the clamp contribute nothing to K_d, and their mutual Q is
// below β e^{βλ_max of the pair}, so only the rows of Q belonging to the k significant eigenpairs
// are formed: the products cost O(N² k) instead of O(N³); the eigendecomposition stays O(N³)
// (see symmetric_eigen for the solver; with OpenBLAS only its tridiagonalisation is O(N³)).
//
// Row i of Q needs every eigenpair, but only through the function q_i(λ) = Q_iλ of the spectrum:
// Gᵀ's column i is q_i(H) A u_i. With OpenBLAS (ObjectiveOptions::partial_eigensystem), the
// eigensolver returns only the eigenpairs down to kChebyshevGap / β below the significant ones
// (MRRR on a subset: O(N k)), and q_i on the rest of the spectrum, where it is smooth, is applied
// as a Chebyshev expansion in the tridiagonal T (O(N k) per degree). The full eigenvector matrix
// (O(N²) in MRRR, and two N x N x k products) is never formed: 2-3x faster at N = 1,773, the same
// gradient to ~1e-12 of its largest entry.
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "terms.h"

#if defined(ANIMA_HAVE_OPENBLAS)
extern "C" {
void dsyevd_(const char* jobz, const char* uplo, const int* n, double* a, const int* lda,
             double* w, double* work, const int* lwork, int* iwork, const int* liwork, int* info);
void dsytrd_(const char* uplo, const int* n, double* a, const int* lda, double* d, double* e,
             double* tau, double* work, const int* lwork, int* info);
void dormtr_(const char* side, const char* uplo, const char* trans, const int* m, const int* n,
             const double* a, const int* lda, const double* tau, double* c, const int* ldc,
             double* work, const int* lwork, int* info);
}
#endif
#if defined(ANIMA_HAVE_LAPACK)
extern "C" void dstemr_(const char* jobz, const char* range, const int* n, double* d, double* e,
                        const double* vl, const double* vu, const int* il, const int* iu, int* m,
                        double* w, double* z, const int* ldz, const int* nzc, int* isuppz,
                        int* tryrac, double* work, const int* lwork, int* iwork,
                        const int* liwork, int* info);
#endif

namespace anima::bake::latent::detail {

namespace {

// The eigensystem H = U Λ Uᵀ (λ ascending), U either explicit or, with OpenBLAS, implicit as
// U = Q Z: Q the Householder reflectors of LAPACK's tridiagonalisation (dsytrd, kept in the
// lower triangle of `reflectors` with `tau`), Z the tridiagonal problem's eigenvectors by MRRR
// (dstemr, O(N²)). The gradient needs U only in products with N x k blocks (k the significant
// eigenpairs), so Q is applied to those blocks (dormtr, O(N² k)) instead of forming U: that
// saves dsyevd's back-transformation (2N³) and its divide and conquer.
//
// Partial form (OpenBLAS, when few eigenvalues lie above the threshold `vl`): lam and Z hold only
// the eigenpairs of T above vl, and the tridiagonal T (td, te) is kept so that functions of T on
// the remaining spectrum can be applied to vectors (connectivity_term's Chebyshev part).
struct Eigensystem {
  Vec lam;
  Mat U;  // explicit
  Mat Z, reflectors;
  Vec tau;
  Vec td, te;  // T's diagonal and sub-diagonal (implicit form)
  bool implicit = false;
  bool partial = false;
  double threshold = 0.0;  // partial: every eigenvalue left out is at most this
};

#if defined(ANIMA_HAVE_LAPACK)
// Tridiagonal eigenpairs by MRRR (reference LAPACK or OpenBLAS's LAPACK); false on failure. All
// of them, or with `vl` finite only those above vl, and then only if they are at most
// `max_count` (the caller falls back to all of them otherwise).
bool tridiagonal_eigen(Vec d, Vec e, Vec& lam, Mat& Z,
                       double vl = -std::numeric_limits<double>::infinity(), int max_count = 0) {
  const int n = static_cast<int>(d.size());
  const bool all = !std::isfinite(vl);
  const char* range = all ? "A" : "V";
  // (vl, vu] with vu above Gershgorin's bound on the spectrum.
  double vu = 0.0;
  for (int i = 0; i < n; ++i) {
    vu = std::max(vu, std::abs(d(i)) + (i > 0 ? std::abs(e(i - 1)) : 0.0) + std::abs(e(i)));
  }
  vu = 2.0 * vu + 1.0;
  int m = 0, info = 0, tryrac = 1, nzc = -1, lwork = -1, liwork = -1, il = 0, iu = 0;
  std::vector<int> isuppz(static_cast<size_t>(2 * n));
  double wq = 0.0, count = 0.0;
  int iwq = 0;
  lam.resize(n);
  // Workspace and (nzc = -1) column count query.
  dstemr_("V", range, &n, d.data(), e.data(), &vl, &vu, &il, &iu, &m, lam.data(), &count, &n,
          &nzc, isuppz.data(), &tryrac, &wq, &lwork, &iwq, &liwork, &info);
  if (info != 0) return false;
  nzc = all ? n : static_cast<int>(count);
  if (!all && (nzc < 1 || nzc > max_count)) return false;
  Z.resize(n, nzc);
  lwork = static_cast<int>(wq);
  liwork = iwq;
  std::vector<double> work(static_cast<size_t>(std::max(1, lwork)));
  std::vector<int> iwork(static_cast<size_t>(std::max(1, liwork)));
  dstemr_("V", range, &n, d.data(), e.data(), &vl, &vu, &il, &iu, &m, lam.data(), Z.data(), &n,
          &nzc, isuppz.data(), &tryrac, work.data(), &lwork, iwork.data(), &liwork, &info);
  if (info != 0 || (all && m != n) || m < 1 || m > nzc) return false;
  lam.conservativeResize(m);
  if (m < nzc) Z.conservativeResize(n, m);
  return lam.allFinite() && Z.allFinite();
}
#endif

#if defined(ANIMA_HAVE_OPENBLAS)
// C <- Q C or Qᵀ C for the reflectors of dsytrd.
bool apply_q(const Eigensystem& es, Mat& C, bool transpose) {
  const int n = static_cast<int>(es.reflectors.rows()), cols = static_cast<int>(C.cols());
  if (cols == 0) return true;
  int info = 0, lwork = -1;
  double wq = 0.0;
  const char* t = transpose ? "T" : "N";
  dormtr_("L", "L", t, &n, &cols, es.reflectors.data(), &n, es.tau.data(), C.data(), &n, &wq,
          &lwork, &info);
  if (info != 0) return false;
  lwork = std::max(1, static_cast<int>(wq));
  std::vector<double> work(static_cast<size_t>(lwork));
  dormtr_("L", "L", t, &n, &cols, es.reflectors.data(), &n, es.tau.data(), C.data(), &n,
          work.data(), &lwork, &info);
  return info == 0;
}
#endif

// U B and Uᵀ B.
Mat times_u(const Eigensystem& es, const Mat& B) {
  if (!es.implicit) return es.U * B;
  Mat C = es.Z * B;
#if defined(ANIMA_HAVE_OPENBLAS)
  if (!apply_q(es, C, false)) C.setConstant(std::numeric_limits<double>::quiet_NaN());
#endif
  return C;
}
Mat times_ut(const Eigensystem& es, Mat B) {
  if (!es.implicit) return es.U.transpose() * B;
#if defined(ANIMA_HAVE_OPENBLAS)
  if (!apply_q(es, B, true)) B.setConstant(std::numeric_limits<double>::quiet_NaN());
#endif
  return es.Z.transpose() * B;
}
// The last k columns of U.
Mat last_columns(const Eigensystem& es, Eigen::Index k) {
  if (!es.implicit) return es.U.rightCols(k);
  Mat C = es.Z.rightCols(k);
#if defined(ANIMA_HAVE_OPENBLAS)
  if (!apply_q(es, C, false)) C.setConstant(std::numeric_limits<double>::quiet_NaN());
#endif
  return C;
}

// Eigenvalues (ascending) and eigenvectors of the symmetric H = make_h(). LAPACK overwrites H, so
// a fallback asks make_h for it again (rare) instead of every call keeping a copy. With OpenBLAS the
// implicit form above, else (dstemr failing) LAPACK's dsyevd. Otherwise, with reference LAPACK
// (optional at build time) the tridiagonal problem is solved by MRRR (dstemr, O(N²)) between
// Eigen's Householder tridiagonalisation and back-transformation: about 2.5x faster than Eigen's
// implicit QR at N = 900 and 3x at 1800, eigenvectors orthogonal to ~1e-12. Without LAPACK, or
// if dstemr fails, Eigen's SelfAdjointEigenSolver.
//
// With OpenBLAS and `vl` finite, first tries the partial form: only the eigenpairs above vl, if
// they are at most a third of all (else, or on failure, all of them as above).
bool symmetric_eigen(const std::function<Mat()>& make_h, Eigensystem& es,
                     double vl = -std::numeric_limits<double>::infinity()) {
  Vec& lam = es.lam;
  Mat& U = es.U;
  es.implicit = false;
  es.partial = false;
  Mat H = make_h();
#if defined(ANIMA_HAVE_OPENBLAS)
  {
    const int n = static_cast<int>(H.rows());
    Vec d(n), e = Vec::Zero(n);
    es.tau = Vec::Zero(std::max(1, n - 1));
    int info = 0, lwork = -1;
    double wq = 0.0;
    dsytrd_("L", &n, H.data(), &n, d.data(), e.data(), es.tau.data(), &wq, &lwork, &info);
    if (info == 0) {
      lwork = std::max(1, static_cast<int>(wq));
      std::vector<double> work(static_cast<size_t>(lwork));
      dsytrd_("L", &n, H.data(), &n, d.data(), e.data(), es.tau.data(), work.data(), &lwork,
              &info);
    }
    if (info == 0 && std::isfinite(vl) && tridiagonal_eigen(d, e, lam, es.Z, vl, n / 3)) {
      es.partial = true;
      es.threshold = vl;
    } else if (!(info == 0 && tridiagonal_eigen(d, e, lam, es.Z))) {
      info = -1;
    }
    if (info == 0) {
      es.reflectors = std::move(H);
      es.td = std::move(d);
      es.te = std::move(e);
      es.implicit = true;
      return true;
    }
    H = make_h();
  }
  {
    const int n = static_cast<int>(H.rows());
    lam.resize(n);
    int info = 0, lwork = -1, liwork = -1, iwq = 0;
    double wq = 0.0;
    dsyevd_("V", "L", &n, H.data(), &n, lam.data(), &wq, &lwork, &iwq, &liwork, &info);
    if (info == 0) {
      lwork = static_cast<int>(wq);
      liwork = iwq;
      std::vector<double> work(static_cast<size_t>(std::max(1, lwork)));
      std::vector<int> iwork(static_cast<size_t>(std::max(1, liwork)));
      dsyevd_("V", "L", &n, H.data(), &n, lam.data(), work.data(), &lwork, iwork.data(), &liwork,
              &info);
    }
    if (info == 0 && lam.allFinite() && H.allFinite()) {
      U = std::move(H);
      return true;
    }
    H = make_h();
  }
#elif defined(ANIMA_HAVE_LAPACK)
  {
    const Eigen::Tridiagonalization<Mat> tri(H);
    Vec e = Vec::Zero(H.rows());
    if (H.rows() > 1) e.head(H.rows() - 1) = tri.subDiagonal();
    Mat Z;
    if (tridiagonal_eigen(tri.diagonal(), e, lam, Z)) {
      U = tri.matrixQ() * Z;
      return U.allFinite();
    }
  }
#endif
  const Eigen::SelfAdjointEigenSolver<Mat> solver(H);
  if (solver.info() != Eigen::Success) return false;
  lam = solver.eigenvalues();
  U = solver.eigenvectors();
  return true;
}

// (e^a - e^b) / (a - b), stable for a ≈ b and for very negative arguments.
double exp_divided_difference(double a, double b) {
  const double m = std::max(a, b);
  const double d = std::abs(a - b);
  if (d < 1e-12) return std::exp(m);
  return std::exp(m) * (-std::expm1(-d)) / d;
}

// Chebyshev part of the partial gradient: the tridiagonal T's spectrum below the explicit
// eigenpairs lies in [a, b] (a Gershgorin bound, b the partial form's threshold), where
// q_i(λ) = β (e^{βλ_i} - e^{βλ}) / (βλ_i - βλ) is smooth: λ_i is at least kChebyshevGap / β above
// b. kChebyshevGap = 100 keeps the interpolants short (degree ~60 at β = 1000) and their values
// beyond b (at the explicit eigenvalues, projected out afterwards) small.
constexpr double kChebyshevGap = 100.0;
constexpr int kChebyshevNodes = 256;

// Y(:, i) = q_i(T) X(:, i) for T's spectrum in [a, b], each q_i by its Chebyshev interpolant at
// kChebyshevNodes nodes, truncated where its coefficients fall below 1e-14 of their largest (the
// node sums' rounding floor is ~1e-15), by Clenshaw's recurrence on the whole block. False if an
// interpolant does not converge.
bool chebyshev_block(const Vec& td, const Vec& te, double a, double b, const Vec& lam_i,
                     double beta, const Mat& X, Mat& Y) {
  const Eigen::Index n = X.rows(), k = X.cols();
  const int m = kChebyshevNodes;
  if (!(b > a)) return false;
  static const Mat cosines = [] {  // cos(π j (l + ½) / m), the same for every call
    Mat c(kChebyshevNodes, kChebyshevNodes);
    for (int j = 0; j < kChebyshevNodes; ++j) {
      for (int l = 0; l < kChebyshevNodes; ++l) {
        c(j, l) = std::cos(std::numbers::pi * j * (l + 0.5) / kChebyshevNodes);
      }
    }
    return c;
  }();
  Mat f(m, k);  // q_i at the nodes
  for (Eigen::Index i = 0; i < k; ++i) {
    for (int l = 0; l < m; ++l) {
      const double lam = 0.5 * (a + b) + 0.5 * (b - a) * cosines(1, l);
      f(l, i) = beta * exp_divided_difference(beta * lam_i(i), beta * lam);
    }
  }
  Mat coef = (2.0 / m) * (cosines * f);
  coef.row(0) *= 0.5;
  int degree = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    const double largest = coef.col(i).cwiseAbs().maxCoeff();
    int d = m - 1;
    while (d > 0 && std::abs(coef(d, i)) <= 1e-14 * largest) --d;
    if (d > m - 16) return false;  // not converged: the caller uses all eigenpairs
    degree = std::max(degree, d);
  }
  // T̂ = (2T - (a + b)) / (b - a); b_j = c_j x + 2 T̂ b_{j+1} - b_{j+2}; y = c_0 x + T̂ b_1 - b_2.
  const double s = 2.0 / (b - a), c0 = -(a + b) / (b - a);
  auto t_hat = [&](const Mat& B, Mat& out, double scale) {  // out = scale · T̂ B
    for (Eigen::Index c = 0; c < k; ++c) {
      for (Eigen::Index r = 0; r < n; ++r) {
        double v = (s * td(r) + c0) * B(r, c);
        if (r > 0) v += s * te(r - 1) * B(r - 1, c);
        if (r + 1 < n) v += s * te(r) * B(r + 1, c);
        out(r, c) = scale * v;
      }
    }
  };
  Mat b1 = Mat::Zero(n, k), b2 = Mat::Zero(n, k), t(n, k);
  for (int j = degree; j >= 1; --j) {
    t_hat(b1, t, 2.0);
    t -= b2;
    t += X * coef.row(j).head(k).asDiagonal();
    b2.swap(b1);
    b1.swap(t);
  }
  t_hat(b1, Y, 1.0);
  Y -= b2;
  Y += X * coef.row(0).head(k).asDiagonal();
  return Y.allFinite();
}

#if defined(ANIMA_HAVE_OPENBLAS)
// Gᵀ for the partial eigensystem: in T's basis (W = Qᵀ A U_k), the explicit eigenpairs E give
// Z_E ((Z_Eᵀ W) ∘ q(λ_E)) exactly; the rest of the spectrum gives q_i(T) applied to W's part
// orthogonal to Z_E (projected again afterwards: rounding leaves a little in Z_E's span). Pairs
// of two eigenpairs outside the significant k are left out, as with all eigenpairs. Gᵀ = Q (…).
bool partial_gradient(const Eigensystem& es, const Vec& lam, Eigen::Index first, double beta,
                      const Mat& AUk, Mat& Gt, Mat& Ckk) {
  const Eigen::Index k = AUk.cols(), ne = lam.size(), n = AUk.rows();
  Mat W = AUk;
  if (!apply_q(es, W, true)) return false;
  const Mat& Z = es.Z;
  Mat YE = Z.transpose() * W;  // YE(e, i) = u_eᵀ A u_i
  Mat WR = W;
  WR.noalias() -= Z * YE;
  W.resize(0, 0);
  for (Eigen::Index i = 0; i < k; ++i) {
    for (Eigen::Index e = 0; e < ne; ++e) {
      YE(e, i) *= beta * exp_divided_difference(beta * lam(first + i), beta * lam(e));
    }
  }
  Ckk = YE.bottomRows(k);  // C_kkᵀ
  double a = 0.0;  // Gershgorin's lower bound of T's spectrum
  for (Eigen::Index r = 0; r < n; ++r) {
    a = std::min(a, es.td(r) - (r > 0 ? std::abs(es.te(r - 1)) : 0.0) -
                        (r + 1 < n ? std::abs(es.te(r)) : 0.0));
  }
  Gt.resize(n, k);
  if (!chebyshev_block(es.td, es.te, a, es.threshold, lam.tail(k), beta, WR, Gt)) {
    return false;
  }
  Gt.noalias() -= Z * (Z.transpose() * Gt);
  Gt.noalias() += Z * YE;
  return apply_q(es, Gt, false);
}
#endif

enum class Outcome { kOk, kFailed, kRetryWithAllEigenpairs };

Outcome connectivity(const Mat& X, const Structure& s, const ObjectiveOptions& o, double& value,
                     Mat* gX, ConnectivityInfo* info, bool allow_partial) {
  constexpr Outcome kOk = Outcome::kOk, kFail = Outcome::kFailed;
  const Eigen::Index n = X.rows();
  const double p = o.connectivity_power;
  const double beta = o.diffusion_rate;
  const double wc = o.connectivity_weight;
  value = 0.0;
  if (n < 2) return kOk;

  Mat D2 = squared_distances(X);
  D2.array() += o.distance_epsilon;
  Mat Wm = fresh_matrix(n, n);
  if (p == 4.0) {
    Wm = D2.cwiseProduct(D2).cwiseInverse();
  } else {
    Wm = D2.array().pow(-0.5 * p).matrix();
  }
  Wm.diagonal().setZero();
  if (o.neighbor_bonus != 1.0) {
    for (Eigen::Index t = 0; t + 1 < n; ++t) {
      if (s.segment_of[static_cast<size_t>(t)] != s.segment_of[static_cast<size_t>(t + 1)]) continue;
      Wm(t, t + 1) *= o.neighbor_bonus;
      Wm(t + 1, t) *= o.neighbor_bonus;
    }
  }
  const Vec T = Wm.rowwise().sum();
  if (!(T.minCoeff() > 0.0) || !T.allFinite()) return kFail;
  const Vec S = T.cwiseSqrt().cwiseInverse();
  const auto make_h = [&] {
    Mat H = fresh_matrix(n, n);
    H = S.asDiagonal() * Wm * S.asDiagonal();  // P = S W S (zero diagonal); H = P - I
    H.diagonal().array() -= 1.0;
    return H;
  };

  // Keep eigenpairs with β λ above ln(clamp) - 14: the rest add < 1e-6 clamp to any entry. The
  // gradient's Chebyshev part (below) needs the eigenpairs down to kChebyshevGap lower.
  const double cut = std::log(o.kd_clamp) - 14.0;
  const auto t0 = std::chrono::steady_clock::now();
  Eigensystem es;
  if (!symmetric_eigen(make_h, es, allow_partial && beta > 0.0
                                 ? (cut - kChebyshevGap) / beta
                                 : -std::numeric_limits<double>::infinity())) {
    return kFail;
  }
  const Vec& lam = es.lam;  // ascending; all N, or (partial) those above the Chebyshev interval
  const Eigen::Index ne = lam.size();
  const auto t1 = std::chrono::steady_clock::now();

  Eigen::Index first = ne;
  while (first > 0 && beta * lam(first - 1) > cut) --first;
  const Eigen::Index k = ne - first;
  if (info) {
    info->significant = static_cast<int>(k);
    info->eig_seconds = std::chrono::duration<double>(t1 - t0).count();
  }
  if (k == 0) return kFail;
  const Mat Uk = last_columns(es, k);
  if (!Uk.allFinite()) return kFail;
  // K_d = B Bᵀ with B = U_k e^{βΛ_k/2}: a symmetric rank-k update (dsyrk), lower triangle only;
  // A = w_c / K_d is symmetric too and is kept in its lower triangle.
  Mat B = Uk;
  for (Eigen::Index i = 0; i < k; ++i) B.col(i) *= std::exp(0.5 * beta * lam(first + i));
  Mat Kd = fresh_matrix(n, n);
  Kd.setZero();
  Kd.selfadjointView<Eigen::Lower>().rankUpdate(B);
  B.resize(0, 0);

  const double clamp = o.kd_clamp, log_clamp = std::log(clamp);
  Mat A = fresh_matrix(n, n);
  double sum_log = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    double column = 0.0;
    for (Eigen::Index i = j; i < n; ++i) {
      const double v = Kd(i, j);
      double l = log_clamp;
      if (v > clamp) {
        l = std::log(v);
        A(i, j) = wc / v;
      } else {
        A(i, j) = 0.0;
      }
      column += i == j ? l : 2.0 * l;
    }
    if (!std::isfinite(column)) return kFail;
    sum_log += column;
  }
  value = wc * sum_log;
  if (info) info->kd = Kd.selfadjointView<Eigen::Lower>();
  if (!gX) return kOk;
  Kd.resize(0, 0);

  // dΦ/dH = M = U_k C Uᵀ + (U_k C Uᵀ)ᵀ - U_k C_kk U_kᵀ with C = (U_kᵀ A U) ∘ Q_k (k x N; the
  // k x k block counted once; A symmetric: U_kᵀ A = (A U_k)ᵀ, dsymm). C_kk is symmetric, so
  // M = F + Fᵀ with F = U_k G, G = C Uᵀ - ½ C_kk U_kᵀ: one N x N product fewer. Column i of Gᵀ
  // is q_i(H) A u_i with q_i(λ) = β (e^{βλ_i} - e^{βλ}) / (βλ_i - βλ).
  const Mat AUk = A.selfadjointView<Eigen::Lower>() * Uk;
  A.resize(0, 0);
  Mat Gt;
  Mat Ckk(k, k);  // C_kk (symmetric)
#if defined(ANIMA_HAVE_OPENBLAS)
  if (es.partial) {
    if (!partial_gradient(es, lam, first, beta, AUk, Gt, Ckk)) {
      return Outcome::kRetryWithAllEigenpairs;
    }
  } else
#endif
  {
    // All eigenpairs: rows of Q for the significant ones, all columns.
    Mat Ck = times_ut(es, AUk).transpose();
    for (Eigen::Index j = 0; j < ne; ++j) {
      for (Eigen::Index i = 0; i < k; ++i) {
        Ck(i, j) *= beta * exp_divided_difference(beta * lam(first + i), beta * lam(j));
      }
    }
    Ckk = Ck.rightCols(k);
    Gt = times_u(es, Ck.transpose());
  }
  Gt.noalias() -= 0.5 * (Uk * Ckk.transpose());
  es = Eigensystem{};
  Mat F = fresh_matrix(n, n);
  F.noalias() = Uk * Gt.transpose();
  Gt.resize(0, 0);
  Mat M = fresh_matrix(n, n);
  M = F + F.transpose();

  // dΦ/dW_kl = S_k M_kl S_l + c_k with c_k = -(1/T_k) Σ_l M_kl P_kl = -(S_k/T_k) Σ_l M_kl W_kl S_l;
  // both orientations of an edge; dw_kl/dx_k = -p w_kl / (r² + ε) (x_k - x_l). M becomes the
  // per-pair force matrix in place.
  const Vec c = -S.cwiseQuotient(T).cwiseProduct(M.cwiseProduct(Wm) * S);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      M(i, j) = i == j ? 0.0
                       : (2.0 * S(i) * M(i, j) * S(j) + c(i) + c(j)) * Wm(i, j) / D2(i, j) * p;
    }
  }
  const Vec rows = M.rowwise().sum();
  gX->noalias() -= rows.asDiagonal() * X;
  gX->noalias() += M * X;
  return kOk;
}

}  // namespace

bool connectivity_term(const Mat& X, const Structure& s, const ObjectiveOptions& o,
                       double& value, Mat* gX, ConnectivityInfo* info) {
  // A retry comes before gX is touched.
  Outcome r = connectivity(X, s, o, value, gX, info, o.partial_eigensystem);
  if (r == Outcome::kRetryWithAllEigenpairs) r = connectivity(X, s, o, value, gX, info, false);
  return r == Outcome::kOk;
}

}  // namespace anima::bake::latent::detail
