// Objective: parameter layout, validation and the sum of the terms (Eq. 4).
#include "anima/bake/latent/objective.h"

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

#include "terms.h"

namespace anima::bake::latent {

using detail::Mat;
using detail::Vec;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Objective::Impl {
  ObjectiveData data;
  ObjectiveOptions options;
  ParameterLayout layout;
  detail::Structure structure;
  Mat Y;
  Mat Ydot;
};

Result<void> ObjectiveOptions::validate() const {
  auto bad = [](const std::string& what) { return make_error("latent options: " + what); };
  if (latent_dim < 1 || latent_dim > 16) return bad("latent_dim must be in [1, 16]");
  for (double g : dynamics_gamma) {
    if (!(g > 0.0) || !std::isfinite(g)) return bad("dynamics_gamma values must be positive");
  }
  if (!std::isfinite(first_frames_variance)) return bad("first_frames_variance must be finite");
  if (!(connectivity_weight >= 0.0) || !std::isfinite(connectivity_weight)) {
    return bad("connectivity_weight must be >= 0");
  }
  if (!(connectivity_power > 0.0) || connectivity_power > 16.0) {
    return bad("connectivity_power must be in (0, 16]");
  }
  if (!(diffusion_rate > 0.0) || !std::isfinite(diffusion_rate)) {
    return bad("diffusion_rate must be positive");
  }
  if (!(kd_clamp > 0.0) || kd_clamp > 1e-3) return bad("kd_clamp must be in (0, 1e-3]");
  if (!(distance_epsilon > 0.0) || distance_epsilon > 1.0) {
    return bad("distance_epsilon must be in (0, 1]");
  }
  if (!(neighbor_bonus > 0.0) || !std::isfinite(neighbor_bonus)) {
    return bad("neighbor_bonus must be positive");
  }
  if (threads < 1 || threads > 2) return bad("threads must be 1 or 2");
  return {};
}

Objective::Objective(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Objective::Objective(Objective&&) noexcept = default;
Objective& Objective::operator=(Objective&&) noexcept = default;
Objective::~Objective() = default;

Result<Objective> Objective::create(ObjectiveData data, const ObjectiveOptions& options) {
  if (auto v = options.validate(); !v) return v.error();
  auto bad = [](const std::string& what) { return make_error("latent data: " + what); };
  const int n = data.frame_count;
  if (n < 2 || n > 20000) return bad("frame_count must be in [2, 20000]");
  if (data.pose_dim < 1 || data.pose_dim > 100000) return bad("pose_dim must be positive");
  if (data.velocity_dim < 0 || data.velocity_dim > 100000) return bad("velocity_dim negative");
  if (data.pose.size() != static_cast<size_t>(n) * static_cast<size_t>(data.pose_dim)) {
    return bad("pose has " + std::to_string(data.pose.size()) + " values, expected " +
               std::to_string(static_cast<size_t>(n) * data.pose_dim));
  }
  if (data.segments.empty()) return bad("no segments");
  int next = 0;
  for (size_t k = 0; k < data.segments.size(); ++k) {
    const Segment& s = data.segments[k];
    if (s.start != next || s.count < 1 || s.count > n - next) {
      return bad("segment " + std::to_string(k) + " does not continue the tiling at frame " +
                 std::to_string(next));
    }
    next += s.count;
  }
  if (next != n) return bad("segments cover " + std::to_string(next) + " of " +
                            std::to_string(n) + " frames");
  const size_t rows = static_cast<size_t>(data.velocity_rows());
  if (data.velocity.size() != rows * static_cast<size_t>(data.velocity_dim)) {
    return bad("velocity has " + std::to_string(data.velocity.size()) + " values, expected " +
               std::to_string(rows * data.velocity_dim));
  }
  for (double v : data.pose) {
    if (!std::isfinite(v)) return bad("pose holds a non-finite value");
  }
  for (double v : data.velocity) {
    if (!std::isfinite(v)) return bad("velocity holds a non-finite value");
  }

  auto impl = std::make_unique<Impl>();
  impl->options = options;
  ParameterLayout& L = impl->layout;
  L.frame_count = n;
  L.latent_dim = options.latent_dim;
  L.pose_dim = data.pose_dim;
  L.velocity_dim = data.velocity_dim;
  L.x_offset = 0;
  L.alpha_offset = n * options.latent_dim;
  L.beta_offset = L.alpha_offset + 3;
  L.w_offset = L.beta_offset + 4;
  L.wv_offset = L.w_offset + data.pose_dim;
  L.size = L.wv_offset + data.velocity_dim;
  impl->structure = detail::make_structure(data.segments, n);
  impl->Y = Eigen::Map<const RowMat>(data.pose.data(), n, data.pose_dim);
  impl->Ydot = Eigen::Map<const RowMat>(data.velocity.data(), static_cast<Eigen::Index>(rows),
                                        data.velocity_dim);
  impl->data = std::move(data);
  return Objective(std::move(impl));
}

const ParameterLayout& Objective::layout() const { return impl_->layout; }
const ObjectiveOptions& Objective::options() const { return impl_->options; }
const ObjectiveData& Objective::data() const { return impl_->data; }

double Objective::evaluate(std::span<const double> params, std::span<double> gradient,
                           unsigned terms, TermValues* values) const {
  const Impl& m = *impl_;
  const ParameterLayout& L = m.layout;
  const ObjectiveOptions& o = m.options;
  constexpr double kFail = -std::numeric_limits<double>::infinity();
  const bool want = !gradient.empty();
  if (params.size() != static_cast<size_t>(L.size)) return kFail;
  if (want && gradient.size() != static_cast<size_t>(L.size)) return kFail;
  for (double v : params) {
    if (!std::isfinite(v)) return kFail;
  }
  const int n = L.frame_count, q = L.latent_dim;
  const Mat X = Eigen::Map<const RowMat>(params.data() + L.x_offset, n, q);
  const double* la = params.data() + L.alpha_offset;
  const double* lb = params.data() + L.beta_offset;
  const Vec lw = Eigen::Map<const Vec>(params.data() + L.w_offset, L.pose_dim);
  const Vec lwv = Eigen::Map<const Vec>(params.data() + L.wv_offset, L.velocity_dim);

  Mat gX;
  Vec glw, glwv;
  double gla[3] = {0, 0, 0}, glb[4] = {0, 0, 0, 0};
  if (want) {
    gX = Mat::Zero(n, q);
    glw = Vec::Zero(L.pose_dim);
    glwv = Vec::Zero(L.velocity_dim);
  }
  TermValues tv;
  // With two threads the connectivity term (one O(N³) tridiagonalisation) and the dynamics term
  // each run on a thread of their own beside the pose and velocity terms (about 0.45 / 0.2 /
  // 0.4 s at N = 1,773: three threads share two cores better than the fixed pairs). Every term
  // adds into its own buffer and the buffers are summed in the one-thread order, so the results
  // do not depend on the threads.
  const bool connectivity = (terms & kTermConnectivity) && o.connectivity_weight > 0.0;
  const bool dynamics = (terms & kTermDynamics) && o.dynamics_term;
  Mat gXc, gXd;
  bool ok_c = true, ok_d = true;
  auto run_connectivity = [&] {
    try {
      if (want) gXc = Mat::Zero(n, q);
      ok_c = detail::connectivity_term(X, m.structure, o, tv.connectivity,
                                       want ? &gXc : nullptr, nullptr);
    } catch (...) {
      ok_c = false;
    }
  };
  auto run_dynamics = [&] {
    try {
      if (want) gXd = Mat::Zero(n, q);
      ok_d = detail::dynamics_term(X, m.structure, o, tv.dynamics, want ? &gXd : nullptr);
    } catch (...) {
      ok_d = false;
    }
  };
  const bool threaded = o.threads > 1 && n >= 64;
  auto start = [&](bool wanted, auto& run, std::thread& worker) {
    if (!wanted || !threaded) return;
    try {
      worker = std::thread(run);
    } catch (...) {
      run();  // no thread available: run it here
    }
  };
  std::thread connectivity_worker, dynamics_worker;
  start(connectivity, run_connectivity, connectivity_worker);
  start(dynamics, run_dynamics, dynamics_worker);
  bool ok = true;
  try {
    if (terms & kTermPose) {
      ok = detail::pose_term(X, la, m.Y, lw, tv.pose, want ? &gX : nullptr, want ? gla : nullptr,
                             want ? &glw : nullptr);
    }
    if (ok && (terms & kTermVelocity) && o.velocity_term) {
      ok = detail::velocity_term(X, m.structure, lb, m.Ydot, lwv, tv.velocity,
                                 want ? &gX : nullptr, want ? glb : nullptr,
                                 want ? &glwv : nullptr);
    }
  } catch (...) {
    ok = false;
  }
  if (dynamics_worker.joinable()) {
    dynamics_worker.join();
  } else if (dynamics && !threaded) {
    run_dynamics();
  }
  if (connectivity_worker.joinable()) {
    connectivity_worker.join();
  } else if (connectivity && !threaded) {
    run_connectivity();
  }
  ok = ok && ok_c && ok_d;
  if (ok && dynamics && want) gX += gXd;
  if (ok && connectivity && want) gX += gXc;
  if (ok && (terms & kTermHyperPrior)) {
    // ln p(α) = -Σ ln α_i; ln p(β) only while the velocity GP uses β.
    for (int i = 0; i < 3; ++i) {
      tv.hyper_prior -= la[i];
      if (want) gla[i] -= 1.0;
    }
    if (o.velocity_term && L.velocity_dim > 0) {
      for (int i = 0; i < 4; ++i) {
        tv.hyper_prior -= lb[i];
        if (want) glb[i] -= 1.0;
      }
    }
  }
  const double total = tv.total();
  if (!ok || !std::isfinite(total)) {
    if (want) std::fill(gradient.begin(), gradient.end(), 0.0);
    return kFail;
  }
  if (values) *values = tv;
  if (want) {
    Eigen::Map<RowMat>(gradient.data() + L.x_offset, n, q) = gX;
    for (int i = 0; i < 3; ++i) gradient[static_cast<size_t>(L.alpha_offset + i)] = gla[i];
    for (int i = 0; i < 4; ++i) gradient[static_cast<size_t>(L.beta_offset + i)] = glb[i];
    Eigen::Map<Vec>(gradient.data() + L.w_offset, L.pose_dim) = glw;
    Eigen::Map<Vec>(gradient.data() + L.wv_offset, L.velocity_dim) = glwv;
  }
  return total;
}

namespace detail {

void cross_segment_geometry(const Mat& D2, const std::vector<int>& seg, double& nearest_fraction,
                            double& gap_min, double& gap_mean) {
  nearest_fraction = gap_min = gap_mean = 0.0;
  const int n = static_cast<int>(D2.rows());
  double step = 0.0;
  long long steps = 0;
  bool several = false;
  for (int i = 1; i < n; ++i) {
    if (seg[static_cast<size_t>(i)] != seg[static_cast<size_t>(i - 1)]) {
      several = true;
      continue;
    }
    step += std::sqrt(std::max(D2(i, i - 1), 0.0));
    ++steps;
  }
  if (!several || steps == 0 || step <= 0.0) return;
  step /= static_cast<double>(steps);
  double best_min = std::numeric_limits<double>::infinity(), gap_sum = 0.0;
  int cross_nearest = 0;
  for (int i = 0; i < n; ++i) {
    double best_other = std::numeric_limits<double>::infinity();
    double best_any = best_other;
    bool any_is_other = false;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const bool other = seg[static_cast<size_t>(i)] != seg[static_cast<size_t>(j)];
      if (!other && std::abs(i - j) <= ConnectivityStats::kNearWindow) continue;
      const double d2 = D2(i, j);
      if (other) best_other = std::min(best_other, d2);
      if (d2 < best_any) {
        best_any = d2;
        any_is_other = other;
      }
    }
    if (any_is_other) ++cross_nearest;
    best_min = std::min(best_min, best_other);
    gap_sum += std::sqrt(std::max(best_other, 0.0));
  }
  nearest_fraction = static_cast<double>(cross_nearest) / n;
  gap_min = std::sqrt(std::max(best_min, 0.0)) / step;
  gap_mean = gap_sum / n / step;
}

}  // namespace detail

ConnectivityStats Objective::connectivity_stats(std::span<const double> params) const {
  const Impl& m = *impl_;
  const ParameterLayout& L = m.layout;
  ConnectivityStats st;
  if (params.size() != static_cast<size_t>(L.size)) return st;
  const int n = L.frame_count, q = L.latent_dim;
  const Mat X = Eigen::Map<const RowMat>(params.data() + L.x_offset, n, q);
  ObjectiveOptions o = m.options;
  if (o.connectivity_weight <= 0.0) o.connectivity_weight = 1.0;  // the stats need K_d anyway
  detail::ConnectivityInfo info;
  double value = 0.0;
  if (!detail::connectivity_term(X, m.structure, o, value, nullptr, &info)) return st;
  const Mat& K = info.kd;
  const double clamp = o.kd_clamp;
  double sum = 0.0, sum_log = 0.0, mn = std::numeric_limits<double>::infinity();
  double sum_nb = 0.0, sum_between = 0.0;
  long long n_nb = 0, n_between = 0;
  const auto& seg = m.structure.segment_of;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double v = K(i, j);
      sum += v;
      sum_log += std::log(std::max(v, clamp));
      mn = std::min(mn, v);
      if (seg[static_cast<size_t>(i)] != seg[static_cast<size_t>(j)]) {
        sum_between += v;
        ++n_between;
      } else if (j == i + 1) {
        sum_nb += 0.5 * (v + K(j, i));
        ++n_nb;
      }
    }
  }
  const double count = static_cast<double>(n) * n;
  st.min = mn;
  st.mean = sum / count;
  st.softmin = std::exp(sum_log / count);
  st.mean_temporal_neighbors = n_nb ? sum_nb / static_cast<double>(n_nb) : 0.0;
  st.mean_between_segments = n_between ? sum_between / static_cast<double>(n_between) : 0.0;
  st.eigendecomposition_seconds = info.eig_seconds;
  st.significant_eigenvalues = info.significant;

  // Geometry of X, and of the standardised poses for comparison.
  detail::cross_segment_geometry(detail::squared_distances(X), seg, st.cross_nearest_fraction,
                                 st.cross_gap_min, st.cross_gap_mean);
  Mat Ys = m.Y;
  for (Eigen::Index c = 0; c < Ys.cols(); ++c) {
    const double sd = std::sqrt(Ys.col(c).squaredNorm() / static_cast<double>(n));
    if (sd > 0.0) Ys.col(c) /= sd;
  }
  double unused = 0.0;
  detail::cross_segment_geometry(detail::squared_distances(Ys), seg, st.pose_cross_nearest_fraction,
                                 st.pose_cross_gap_min, unused);
  return st;
}

}  // namespace anima::bake::latent
