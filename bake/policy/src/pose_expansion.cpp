// The pose-variance expansion fit (policy_bake.h, fit_pose_expansion; control::PoseExpansion).
#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>

#include "anima/bake/policy/policy_bake.h"
#include "anima/core/random.h"
#include "parallel.h"

#if defined(ANIMA_HAVE_OPENBLAS)
extern "C" void openblas_set_num_threads(int threads);
namespace {
// dgemm on the calling thread only: the fit runs its own threads (as bake/latent's gp_terms.cpp).
const bool kBlasSingleThreaded = (openblas_set_num_threads(1), true);
}  // namespace
#endif

namespace anima::bake::policy {
namespace {

using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;

double now() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

// `count` points uniform in the q-dimensional unit ball (rejection from the cube: no
// transcendental functions, so every platform draws the same points), columns of a q x count.
Mat ball_points(int q, int count, uint64_t seed) {
  Mat u(q, count);
  SplitMix64 rng{seed};
  for (int s = 0; s < count;) {
    double n2 = 0;
    for (int c = 0; c < q; ++c) {
      u(c, s) = 2.0 * rng.uniform() - 1.0;
      n2 += u(c, s) * u(c, s);
    }
    if (n2 <= 1.0) ++s;
  }
  return u;
}

}  // namespace

Result<control::PoseExpansion> fit_pose_expansion(const control::Policy& policy,
                                                  const PolicyBakeOptions& o,
                                                  std::span<const float> states, int threads,
                                                  ExpansionStat& stat,
                                                  const std::function<void(int, int)>& progress) {
  const double t0 = now();
  const latent::LatentModel& model = policy.model();
  const latent::LatentModelDesc& md = model.desc();
  const int q = model.latent_dim(), n = model.frame_count();
  control::PoseExpansion pe;
  const int terms = control::pose_expansion_terms(q, o.pose_degree);
  if (o.pose_degree < 1 || terms == 0) {
    return make_error("policy bake: pose_degree " + std::to_string(o.pose_degree) + " in " +
                      std::to_string(q) + " latent dims has more than " +
                      std::to_string(control::kMaxExpansionTerms) + " terms");
  }
  pe.degree = o.pose_degree;
  // Anchors: every frame, or kSparse's farthest-point rows (Policy::inducing_rows) in frame order.
  if (o.pose_anchors > 0 && o.pose_anchors < n) {
    control::LocalOptions lo;
    lo.inducing_points = o.pose_anchors;
    auto fp = control::Policy::create(model, policy.desc(), "bake", lo);
    if (!fp) return fp.error();
    if (fp->inducing_rows().empty()) {
      return make_error("policy bake: pose_anchors: the kernel matrix of the farthest-point frames "
                        "is not positive definite (use more or fewer anchors, or 0 for every frame)");
    }
    pe.anchors.assign(fp->inducing_rows().begin(), fp->inducing_rows().end());
    std::sort(pe.anchors.begin(), pe.anchors.end());
  } else {
    for (int i = 0; i < n; ++i) pe.anchors.push_back(i);
  }
  const int anchors = int(pe.anchors.size());
  auto nearest_anchor = [&](const float* x) {
    int best = 0;
    double bd = INFINITY;
    for (int a = 0; a < anchors; ++a) {
      const double* p = md.x.data() + size_t(pe.anchors[size_t(a)]) * size_t(q);
      double d2 = 0;
      for (int c = 0; c < q; ++c) d2 += (double(x[c]) - p[c]) * (double(x[c]) - p[c]);
      if (d2 < bd) {
        bd = d2;
        best = a;
      }
    }
    return best;
  };
  // Radius: the quantile of candidate -> anchor distances over the states' actions, as the
  // runtime builds them (kLocal; the anchor is the one nearest the dynamics mean).
  const int samples = int(states.size()) / (2 * q);
  std::vector<float> dist(size_t(samples) * size_t(control::kMaxActions), -1.0f);
  parallel_for(samples, threads, [&](int begin, int end) {
    control::ControlWorkspace ws(policy);
    control::ActionSet acts;
    for (int i = begin; i < end; ++i) {
      const float* si = states.data() + size_t(i) * size_t(2 * q);
      float xp[latent::kMaxLatentDim];
      for (int c = 0; c < q; ++c) xp[c] = si[c] - si[q + c];
      control::build_actions(policy, std::span<const float>(si, size_t(q)),
                             std::span<const float>(xp, size_t(q)), control::Predictor::kLocal, ws, acts);
      const double* p = md.x.data() + size_t(pe.anchors[size_t(nearest_anchor(acts.mean))]) * size_t(q);
      for (int a = 0; a < acts.count; ++a) {
        double d2 = 0;
        for (int c = 0; c < q; ++c) d2 += (double(acts.actions[a].x[c]) - p[c]) * (double(acts.actions[a].x[c]) - p[c]);
        dist[size_t(i) * size_t(control::kMaxActions) + size_t(a)] = float(std::sqrt(d2));
      }
    }
  });
  dist.erase(std::remove(dist.begin(), dist.end(), -1.0f), dist.end());
  std::sort(dist.begin(), dist.end());
  if (dist.empty()) return make_error("policy bake: no candidate actions to size the pose expansion");
  const size_t at = std::min(dist.size() - 1, size_t(std::floor(o.pose_radius_quantile * double(dist.size() - 1))));
  stat.distance_quantile = dist[at];
  stat.distance_max = dist.back();
  const double radius = o.pose_radius > 0 ? o.pose_radius : o.pose_radius_margin * stat.distance_quantile;
  if (!(radius > 0) || !std::isfinite(radius)) {
    return make_error("policy bake: the pose expansion's radius is not > 0 (set pose_radius)");
  }
  pe.radius = float(radius);
  // The shared design: fit points in the unit ball, their basis rows, one QR for every anchor;
  // held-out points (another seed) for the reported error.
  const int fit = std::max(terms + 1, int(std::ceil(o.pose_oversample * terms)));
  const int held = std::max(16, terms / 4);
  const Mat u = ball_points(q, fit, 0x5eed0001ull), uh = ball_points(q, held, 0x5eed0002ull);
  Mat v(fit, terms), vh(held, terms);
  {
    std::vector<double> row(static_cast<size_t>(terms));
    for (int s = 0; s < fit; ++s) {
      control::pose_expansion_basis(q, pe.degree, u.col(s).data(), row.data());
      for (int j = 0; j < terms; ++j) v(s, j) = row[size_t(j)];
    }
    for (int s = 0; s < held; ++s) {
      control::pose_expansion_basis(q, pe.degree, uh.col(s).data(), row.data());
      for (int j = 0; j < terms; ++j) vh(s, j) = row[size_t(j)];
    }
  }
  const Eigen::ColPivHouseholderQR<Mat> qr(v);
  if (qr.rank() < terms) return make_error("policy bake: the pose expansion's fit points are degenerate");
  // Per anchor: the exact s² at its fit and held-out points as one product K⁻¹ K* (N x N by
  // N x S), then the coefficients by the shared QR.
  const Eigen::Map<const Mat> kinv(md.pose_kinv.data(), n, n);  // symmetric: row- = column-major
  const Eigen::Map<const Mat> xs(md.x.data(), q, n);            // frame i = column i
  const int points = fit + held;
  pe.coefficients.assign(size_t(anchors) * size_t(terms), 0.0);
  std::vector<double> err_sum(size_t(anchors), 0.0), err_max(size_t(anchors), 0.0);
  std::atomic<int> done{0};
  std::mutex report;
  const double cy = policy.params().c_y;
  parallel_for(anchors, threads, [&](int begin, int end) {
    Mat ks(n, points), m(n, points), y(fit, 1);
    Eigen::VectorXd s2(points);
    for (int a = begin; a < end; ++a) {
      const Eigen::VectorXd xa = xs.col(pe.anchors[size_t(a)]);
      for (int s = 0; s < points; ++s) {
        const Eigen::VectorXd x = xa + radius * (s < fit ? u.col(s) : uh.col(s - fit));
        for (int i = 0; i < n; ++i) ks(i, s) = -0.5 * md.alpha[1] * (xs.col(i) - x).squaredNorm();
      }
      ks = md.alpha[0] * ks.array().exp();
      m.noalias() = kinv * ks;
      s2 = (md.alpha[0] - (ks.array() * m.array()).colwise().sum()).transpose();
      y.col(0) = s2.head(fit);
      const Eigen::VectorXd c = qr.solve(y).col(0);
      std::copy(c.data(), c.data() + terms, pe.coefficients.data() + size_t(a) * size_t(terms));
      const Eigen::VectorXd e = ((vh * c).array().max(0.0) - s2.tail(held).array()).abs() * cy;
      err_sum[size_t(a)] = e.sum();
      err_max[size_t(a)] = e.maxCoeff();
      const int k = ++done;
      if (progress && (k % 16 == 0 || k == anchors)) {
        std::lock_guard<std::mutex> lock(report);
        progress(k, anchors);
      }
    }
  });
  double sum = 0, mx = 0;
  for (int a = 0; a < anchors; ++a) {
    sum += err_sum[size_t(a)];
    mx = std::max(mx, err_max[size_t(a)]);
  }
  for (double c : pe.coefficients) {
    if (!std::isfinite(c)) return make_error("policy bake: the pose expansion's fit is not finite");
  }
  stat.degree = pe.degree;
  stat.terms = terms;
  stat.anchors = anchors;
  stat.fit_points = fit;
  stat.radius = radius;
  stat.heldout_mean_error = sum / (double(anchors) * held);
  stat.heldout_max_error = mx;
  stat.seconds = now() - t0;
  return pe;
}

}  // namespace anima::bake::policy
