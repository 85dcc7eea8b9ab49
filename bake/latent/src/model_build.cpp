// The runtime description of a trained model: K⁻¹, K⁻¹Y, μσ and the sparse predictor.
#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "anima/bake/latent/embed.h"
#include "terms.h"

namespace anima::bake::latent {

namespace {

using detail::Mat;
using detail::Vec;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void store(const Mat& m, std::vector<double>& out) {
  out.resize(static_cast<size_t>(m.size()));
  Eigen::Map<RowMat>(out.data(), m.rows(), m.cols()) = m;
}

Mat rbf(const Mat& A, const Mat& B, double a1, double a2) {
  const Vec sa = A.rowwise().squaredNorm(), sb = B.rowwise().squaredNorm();
  Mat D = -2.0 * (A * B.transpose());
  D.colwise() += sa;
  D.rowwise() += sb.transpose();
  return (-0.5 * a2 * D.cwiseMax(0.0)).array().exp().matrix() * a1;
}

bool inverse(const Mat& K, Mat& out) {
  const Eigen::LLT<Mat> llt(K);
  if (llt.info() != Eigen::Success) return false;
  out = llt.solve(Mat::Identity(K.rows(), K.cols()));
  return out.allFinite();
}

// Farthest-point sampling from frame 0: deterministic, spreads the inducing points over X.
std::vector<int> farthest_points(const Mat& X, int m) {
  const Eigen::Index n = X.rows();
  std::vector<int> picked;
  Vec dist = Vec::Constant(n, std::numeric_limits<double>::infinity());
  int next = 0;
  for (int k = 0; k < m; ++k) {
    picked.push_back(next);
    for (Eigen::Index i = 0; i < n; ++i) {
      dist(i) = std::min(dist(i), (X.row(i) - X.row(next)).squaredNorm());
    }
    Eigen::Index at = 0;
    dist.maxCoeff(&at);
    next = static_cast<int>(at);
  }
  return picked;
}

}  // namespace

Result<anima::latent::LatentModelDesc> build_model_desc(
    const Dataset& dataset, const std::vector<int>& pose_channels,
    const std::vector<int>& velocity_channels, const ObjectiveOptions& o,
    std::span<const double> params, int sparse_points, std::string skeleton_name) {
  namespace al = anima::latent;
  const int n = dataset.frame_count, q = o.latent_dim;
  const int pc = static_cast<int>(pose_channels.size());
  const int vc = static_cast<int>(velocity_channels.size());
  const size_t expected = static_cast<size_t>(n) * q + 7 + pc + vc;
  if (params.size() != expected) return make_error("latent model: parameter vector size mismatch");
  al::LatentModelDesc d;
  d.skeleton = std::move(skeleton_name);
  d.joint_count = dataset.joint_count;
  d.latent_dim = q;
  d.sample_rate = dataset.sample_rate;
  const Mat X = Eigen::Map<const RowMat>(params.data(), n, q);
  store(X, d.x);
  for (const DatasetClip& c : dataset.clips) d.clips.push_back({c.name, c.start, c.count, c.mirrored});
  const size_t a_off = static_cast<size_t>(n) * q;
  for (int i = 0; i < 3; ++i) d.alpha[i] = std::exp(params[a_off + i]);
  for (int i = 0; i < 4; ++i) d.beta[i] = std::exp(params[a_off + 3 + i]);
  for (int i = 0; i < 3; ++i) d.gamma[i] = o.dynamics_gamma[i];
  d.dynamics_input = o.dynamics_input == DynamicsInput::kPreviousVelocity
                         ? al::DynamicsInput::kPreviousVelocity
                         : al::DynamicsInput::kPreviousTwo;

  // Pose GP.
  const Mat Yall = Eigen::Map<const RowMat>(dataset.pose.data(), n, dataset.pose_dim);
  const Vec mean = Yall.colwise().mean().transpose();
  d.pose_mean.assign(mean.data(), mean.data() + mean.size());
  Mat Yc(n, pc);
  for (int c = 0; c < pc; ++c) {
    Yc.col(c) = Yall.col(pose_channels[size_t(c)]).array() - mean(pose_channels[size_t(c)]);
    d.pose_channels.push_back(pose_channels[size_t(c)]);
    d.pose_scale.push_back(std::exp(params[a_off + 7 + size_t(c)]));
  }
  const Mat E = rbf(X, X, d.alpha[0], d.alpha[1]);
  Mat K = E;
  K.diagonal().array() += 1.0 / d.alpha[2];
  Mat Kinv;
  if (!inverse(K, Kinv)) return make_error("latent model: the pose kernel is not positive definite");
  store(Kinv, d.pose_kinv);
  store(Kinv * Yc, d.pose_weights);
  // μσ: mean noise-free s²(x_i) = α1 - (E K⁻¹ E)_ii.
  d.mu_sigma = std::max(0.0, d.alpha[0] - (E * Kinv).cwiseProduct(E).rowwise().sum().mean());

  // Velocity GP: rows pair (t - 1, t) inside one clip; not centred.
  const detail::Structure s = [&] {
    std::vector<Segment> segs;
    for (const DatasetClip& c : dataset.clips) segs.push_back({c.start, c.count});
    return detail::make_structure(segs, n);
  }();
  const int m = static_cast<int>(s.velocity_t.size());
  if (vc > 0 && m > 0 && o.velocity_term) {
    const Mat V = Eigen::Map<const RowMat>(dataset.velocity.data(), m, dataset.velocity_dim);
    Mat P(m, q), S(m, q), Yv(m, vc);
    for (int r = 0; r < m; ++r) {
      const int t = s.velocity_t[size_t(r)];
      P.row(r) = X.row(t);
      S.row(r) = X.row(t) - X.row(t - 1);
      d.velocity_frames.push_back(t);
    }
    for (int c = 0; c < vc; ++c) {
      Yv.col(c) = V.col(velocity_channels[size_t(c)]);
      d.velocity_channels.push_back(velocity_channels[size_t(c)]);
      d.velocity_scale.push_back(std::exp(params[a_off + 7 + size_t(pc + c)]));
    }
    const Mat lin = S * S.transpose();
    const Mat Ev = (rbf(P, P, 1.0, d.beta[1]).array() * rbf(S, S, 1.0, d.beta[2]).array()).matrix();
    Mat Kv = d.beta[0] * lin.cwiseProduct(Ev);
    Kv.diagonal().array() += 1.0 / d.beta[3];
    Mat Kvinv;
    if (!inverse(Kv, Kvinv)) {
      return make_error("latent model: the velocity kernel is not positive definite");
    }
    store(Kvinv, d.velocity_kinv);
    store(Kvinv * Yv, d.velocity_weights);
  }

  // Dynamics GP.
  const int md = static_cast<int>(s.dynamics_t.size());
  if (md > 0 && o.dynamics_term) {
    Mat U(md, 2 * q), Out(md, q);
    for (int r = 0; r < md; ++r) {
      const int t = s.dynamics_t[size_t(r)];
      U.row(r).head(q) = X.row(t - 1);
      U.row(r).tail(q) = o.dynamics_input == DynamicsInput::kPreviousVelocity
                             ? Mat(X.row(t - 1) - X.row(t - 2))
                             : Mat(X.row(t - 2));
      Out.row(r) = X.row(t);
      d.dynamics_frames.push_back(t);
    }
    Mat Kx = rbf(U, U, d.gamma[0], d.gamma[1]);
    Kx.diagonal().array() += d.gamma[2];
    Mat Kxinv;
    if (!inverse(Kx, Kxinv)) {
      return make_error("latent model: the dynamics kernel is not positive definite");
    }
    store(Kxinv, d.dynamics_kinv);
    store(Kxinv * Out, d.dynamics_weights);
  }

  // Sparse pose predictor (subset of regressors): Σ = (K_mm + α3 K_mn K_nm)⁻¹,
  // mean weights α3 Σ K_mn Y, variance matrix K_mm⁻¹ - Σ.
  const int sm = std::min(sparse_points, n);
  if (sm > 0) {
    const std::vector<int> idx = farthest_points(X, sm);
    Mat Xm(sm, q);
    for (int k = 0; k < sm; ++k) Xm.row(k) = X.row(idx[size_t(k)]);
    Mat Kmm = rbf(Xm, Xm, d.alpha[0], d.alpha[1]);
    // Jitter: neighbouring inducing points make K_mm nearly singular.
    Kmm.diagonal().array() += 1e-6 * d.alpha[0];
    const Mat Kmn = rbf(Xm, X, d.alpha[0], d.alpha[1]);
    Mat A = Kmm + d.alpha[2] * (Kmn * Kmn.transpose());
    Mat Sigma, Kmminv;
    if (!inverse(A, Sigma) || !inverse(Kmm, Kmminv)) {
      return make_error("latent model: the sparse predictor's matrices are not positive definite");
    }
    store(Xm, d.sparse_points);
    store(d.alpha[2] * (Sigma * (Kmn * Yc)), d.sparse_weights);
    store(Kmminv - Sigma, d.sparse_vinv);
  }
  return d;
}

}  // namespace anima::bake::latent
