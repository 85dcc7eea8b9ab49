// PCA initialisation and the L-BFGS loop.
#include "anima/bake/latent/train.h"

#include <Eigen/Dense>
#include <LBFGS.h>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <limits>
#include <random>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace anima::bake::latent {

namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Clock = std::chrono::steady_clock;

// Portable normal deviates: Box-Muller over mt19937_64 (std::normal_distribution differs
// between standard libraries).
struct Normal {
  std::mt19937_64 g;
  explicit Normal(uint64_t seed) : g(seed) {}
  double uniform() { return (static_cast<double>(g() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double operator()() {
    return std::sqrt(-2.0 * std::log(uniform())) * std::cos(6.283185307179586 * uniform());
  }
};

}  // namespace

std::vector<double> initial_parameters(const Objective& objective, const InitOptions& o) {
  const ParameterLayout& L = objective.layout();
  const ObjectiveData& data = objective.data();
  const int n = L.frame_count, q = L.latent_dim;
  std::vector<double> p(static_cast<size_t>(L.size), 0.0);

  const Mat Y = Eigen::Map<const RowMat>(data.pose.data(), n, L.pose_dim);
  Vec sd = (Y.colwise().squaredNorm() / n).transpose().cwiseSqrt();
  for (Eigen::Index c = 0; c < sd.size(); ++c) sd(c) = sd(c) > 1e-12 ? sd(c) : 1.0;
  Mat Z = Y * sd.cwiseInverse().asDiagonal();
  if (o.clip_centred) {
    for (const Segment& g : data.segments) {
      auto rows = Z.middleRows(g.start, g.count);
      rows.rowwise() -= rows.colwise().mean();
    }
  }
  // PCA through the d x d covariance (d is small next to N).
  const Mat C = Z.transpose() * Z / n;
  const Eigen::SelfAdjointEigenSolver<Mat> es(C);
  Mat X = Mat::Zero(n, q);
  const int avail = std::min<int>(q, static_cast<int>(C.rows()));
  for (int k = 0; k < avail; ++k) {
    Vec v = es.eigenvectors().col(C.rows() - 1 - k);
    // Sign convention: largest-magnitude loading positive, so the result does not depend on
    // the eigensolver's arbitrary sign.
    Eigen::Index at = 0;
    v.cwiseAbs().maxCoeff(&at);
    if (v(at) < 0.0) v = -v;
    X.col(k) = Z * v;
  }
  const double sd0 = std::sqrt(X.col(0).squaredNorm() / n);
  X *= sd0 > 1e-12 ? o.init_scale / sd0 : 0.0;
  Normal rng(o.seed);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < q; ++k) X(i, k) += o.jitter * o.init_scale * rng();
  }
  Eigen::Map<RowMat>(p.data(), n, q) = X;

  // α: unit signal variance (W whitens the channels), length scale ~ the latent spread, noise
  // precision 100 (1% of the signal).
  const double spread2 = std::max(1e-12, X.squaredNorm() / n);
  p[static_cast<size_t>(L.alpha_offset + 0)] = 0.0;
  p[static_cast<size_t>(L.alpha_offset + 1)] = std::log(1.0 / spread2);
  p[static_cast<size_t>(L.alpha_offset + 2)] = std::log(100.0);
  // β: linear factor ~ 1 / mean |ẋ|², the same length scale for x, |ẋ| scale for ẋ.
  double step2 = 0.0;
  int steps = 0;
  for (const Segment& s : data.segments) {
    for (int t = s.start + 1; t < s.start + s.count; ++t, ++steps) {
      step2 += (X.row(t) - X.row(t - 1)).squaredNorm();
    }
  }
  step2 = steps > 0 ? std::max(1e-12, step2 / steps) : spread2;
  p[static_cast<size_t>(L.beta_offset + 0)] = std::log(1.0 / step2);
  p[static_cast<size_t>(L.beta_offset + 1)] = std::log(1.0 / spread2);
  p[static_cast<size_t>(L.beta_offset + 2)] = std::log(1.0 / step2);
  p[static_cast<size_t>(L.beta_offset + 3)] = std::log(100.0);
  for (int c = 0; c < L.pose_dim; ++c) p[static_cast<size_t>(L.w_offset + c)] = -std::log(sd(c));
  if (L.velocity_dim > 0 && data.velocity_rows() > 0) {
    const Mat V = Eigen::Map<const RowMat>(data.velocity.data(), data.velocity_rows(),
                                           L.velocity_dim);
    for (int c = 0; c < L.velocity_dim; ++c) {
      const double rms = std::sqrt(V.col(c).squaredNorm() / V.rows());
      p[static_cast<size_t>(L.wv_offset + c)] = -std::log(rms > 1e-12 ? rms : 1.0);
    }
  }
  return p;
}

namespace {

// LBFGS++ minimises; this functor returns the negative log posterior. It remembers the best point
// so a line-search failure still returns the best model seen, and it reports accepted iterations
// through MonitoredLineSearch.
struct Functor {
  const Objective& objective;
  const TrainOptions& options;
  Clock::time_point start;
  Vec scale;  // optimiser variable z = params / scale, so X and the log-hyperparameters are O(1)
  Vec params;
  int evaluations = 0;
  int iterations = 0;
  double best = std::numeric_limits<double>::infinity();
  Vec best_x;
  std::vector<double> history;
  std::vector<double> grad;

  double operator()(const Vec& z, Vec& g) {
    ++evaluations;
    params = z.cwiseProduct(scale);
    grad.resize(static_cast<size_t>(z.size()));
    const double v =
        objective.evaluate(std::span<const double>(params.data(), size_t(params.size())), grad);
    if (!std::isfinite(v)) {
      g.setZero();
      return std::numeric_limits<double>::max();  // line search backs off
    }
    for (Eigen::Index i = 0; i < z.size(); ++i) g(i) = -grad[static_cast<size_t>(i)] * scale(i);
    if (-v < best) {
      best = -v;
      best_x = params;
    }
    return -v;
  }

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start).count(); }

  // After every accepted step.
  void accepted(double fx, const Vec& g) {
    ++iterations;
    history.push_back(-fx);
    if (options.progress) {
      TrainProgress pr;
      pr.iteration = iterations;
      pr.max_iterations = options.max_iterations;
      pr.evaluations = evaluations;
      pr.objective = -fx;
      pr.gradient_norm = g.norm();
      pr.elapsed_seconds = elapsed();
      options.progress(pr);
    }
  }
};

struct TimeLimit {};

template <class Scalar>
class MonitoredLineSearch {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  template <class Foo>
  static void LineSearch(Foo& f, Scalar& fx, Vector& x, Vector& grad, Scalar& step,
                         const Vector& drt, const Vector& xp,
                         const LBFGSpp::LBFGSParam<Scalar>& param) {
    LBFGSpp::LineSearchBacktracking<Scalar>::LineSearch(f, fx, x, grad, step, drt, xp, param);
    f.accepted(fx, grad);
    if (f.options.max_seconds > 0.0 && f.elapsed() > f.options.max_seconds) throw TimeLimit{};
  }
};

}  // namespace

Result<TrainResult> train(const Objective& objective, std::vector<double> params,
                          const TrainOptions& options) {
  const ParameterLayout& L = objective.layout();
  if (params.size() != static_cast<size_t>(L.size)) {
    return make_error("latent train: parameter vector has " + std::to_string(params.size()) +
                      " values, the objective " + std::to_string(L.size));
  }
  if (options.max_iterations < 0) return make_error("latent train: max_iterations < 0");
  TrainResult result;
  const double v0 = objective.evaluate(params, {}, kTermAll, &result.initial_terms);
  if (!std::isfinite(v0)) {
    return make_error("latent train: the objective is not finite at the initial parameters "
                      "(a kernel matrix is not positive definite)");
  }
#if defined(__GLIBC__)
  // Every evaluation allocates a few dozen N x N matrices; above glibc's default threshold each
  // is a fresh mmap whose pages fault in again (about a fifth of the time at N = 900). Serve
  // them from the heap instead (32 MB is glibc's largest threshold).
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
#endif
  const std::clock_t cpu0 = std::clock();
  Functor f{objective, options, Clock::now()};
  f.history.push_back(v0);
  f.best = -v0;
  const Vec p0 = Eigen::Map<const Vec>(params.data(), static_cast<Eigen::Index>(params.size()));
  f.best_x = p0;
  f.scale = Vec::Ones(p0.size());
  const Eigen::Index nx = L.frame_count * L.latent_dim;
  const double x_rms = std::sqrt(p0.head(nx).squaredNorm() / static_cast<double>(nx));
  if (x_rms > 1e-12) f.scale.head(nx).setConstant(x_rms);
  Vec x = p0.cwiseQuotient(f.scale);

  LBFGSpp::LBFGSParam<double> lp;
  lp.m = 8;
  lp.epsilon = 0.0;
  lp.epsilon_rel = options.gradient_tolerance;
  lp.past = 10;
  lp.delta = options.function_tolerance;
  lp.max_iterations = options.max_iterations;
  lp.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_WOLFE;
  lp.max_linesearch = 40;
  result.stop_reason = "converged";
  if (options.max_iterations > 0) {
    LBFGSpp::LBFGSSolver<double, MonitoredLineSearch> solver(lp);
    double fx = 0.0;
    try {
      solver.minimize(f, x, fx);
      if (f.iterations >= options.max_iterations) result.stop_reason = "iteration limit";
    } catch (const TimeLimit&) {
      result.stop_reason = "time limit";
    } catch (const std::exception& e) {
      // Line-search failures near the optimum are normal: keep the best point seen.
      result.stop_reason = std::string("line search stopped: ") + e.what();
    }
  } else {
    result.stop_reason = "no iterations requested";
  }
  result.params.assign(f.best_x.data(), f.best_x.data() + f.best_x.size());
  result.iterations = f.iterations;
  result.evaluations = f.evaluations + 1;
  result.seconds = f.elapsed();
  result.cpu_seconds = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  result.history = std::move(f.history);
  objective.evaluate(result.params, {}, kTermAll, &result.final_terms);
  return result;
}

void retain_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace anima::bake::latent
