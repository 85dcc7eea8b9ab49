// Policy: the PLCY section decoder, its checks, and the binding to a latent model.
#include "anima/control/policy.h"

#include <cmath>
#include <algorithm>
#include <cstring>

#include "anima/core/payload.h"
#include "anima/core/sections.h"
#include "anima/latent/pose_vector.h"

namespace anima::control {

const char* task_kind_name(TaskKind kind) {
  switch (kind) {
    case TaskKind::kHeading: return "heading";
    case TaskKind::kStrike: return "strike";
  }
  return "unknown";
}

namespace {

// P_0 .. P_p at u into out.
void legendre(double u, int p, double* out) {
  out[0] = 1.0;
  if (p >= 1) out[1] = u;
  for (int n = 1; n < p; ++n) out[n + 1] = (double(2 * n + 1) * u * out[n] - double(n) * out[n - 1]) / double(n + 1);
}

// Basis rows: dimension `dim` takes exponents 0 .. left, the rest recursively (the order of
// pose_expansion_basis).
void basis_rows(const double (*l)[kMaxExpansionDegree + 1], int q, int dim, int left, double prod,
                double*& row) {
  if (dim == q - 1) {
    for (int k = 0; k <= left; ++k) *row++ = prod * l[dim][k];
    return;
  }
  for (int k = 0; k <= left; ++k) basis_rows(l, q, dim + 1, left - k, prod * l[dim][k], row);
}

// Σ coef_j row_j over the dims l[0 ..) that remain (`dims` of them), exponents up to `left`:
// a compile-time depth for the common latent dims (inlined loops), a runtime one otherwise.
using LegendreRows = const double (*)[kMaxExpansionDegree + 1];
template <int Dims>
inline double basis_sum_fixed(LegendreRows l, int left, const double*& coef) {
  double s = 0.0;
  if constexpr (Dims == 1) {
    for (int k = 0; k <= left; ++k) s += l[0][k] * coef[k];
    coef += left + 1;
  } else {
    for (int k = 0; k <= left; ++k) s += l[0][k] * basis_sum_fixed<Dims - 1>(l + 1, left - k, coef);
  }
  return s;
}
double basis_sum(LegendreRows l, int dims, int left, const double*& coef) {
  switch (dims) {
    case 1: return basis_sum_fixed<1>(l, left, coef);
    case 2: return basis_sum_fixed<2>(l, left, coef);
    case 3: return basis_sum_fixed<3>(l, left, coef);
    case 4: return basis_sum_fixed<4>(l, left, coef);
    case 5: return basis_sum_fixed<5>(l, left, coef);
    case 6: return basis_sum_fixed<6>(l, left, coef);
    default: break;
  }
  double s = 0.0;
  for (int k = 0; k <= left; ++k) s += l[0][k] * basis_sum(l + 1, dims - 1, left - k, coef);
  return s;
}

struct Fnv {
  uint64_t h = 0xcbf29ce484222325ull;
  void bytes(const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 0x100000001b3ull;
    }
  }
  template <class T>
  void span(std::span<const T> v) {
    bytes(v.data(), v.size_bytes());
  }
};

Error policy_error(std::string_view name, const std::string& what) {
  return make_error("policy '" + std::string(name) + "': " + what);
}

bool finite(std::span<const float> v) {
  for (float f : v) {
    if (!std::isfinite(f)) return false;
  }
  return true;
}

// In-place lower Cholesky of the m x m matrix a (row-major); false when not positive definite.
bool cholesky(std::vector<double>& a, int m) {
  for (int j = 0; j < m; ++j) {
    double d = a[size_t(j * m + j)];
    for (int k = 0; k < j; ++k) d -= a[size_t(j * m + k)] * a[size_t(j * m + k)];
    if (!(d > 0)) return false;
    d = std::sqrt(d);
    a[size_t(j * m + j)] = d;
    for (int i = j + 1; i < m; ++i) {
      double s = a[size_t(i * m + j)];
      for (int k = 0; k < j; ++k) s -= a[size_t(i * m + k)] * a[size_t(j * m + k)];
      a[size_t(i * m + j)] = s / d;
    }
  }
  return true;
}

// Solves (L Lᵀ) v = b in place.
void cholesky_solve(const std::vector<double>& l, int m, double* b) {
  for (int i = 0; i < m; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l[size_t(i * m + k)] * b[k];
    b[i] = s / l[size_t(i * m + i)];
  }
  for (int i = m - 1; i >= 0; --i) {
    double s = b[i];
    for (int k = i + 1; k < m; ++k) s -= l[size_t(k * m + i)] * b[k];
    b[i] = s / l[size_t(i * m + i)];
  }
}

// The m x m inverse (row-major, into `out`) from the lower Cholesky factor `l`.
void cholesky_inverse(const std::vector<double>& l, int m, double* out) {
  std::vector<double> col(static_cast<size_t>(m));
  for (int c = 0; c < m; ++c) {
    std::fill(col.begin(), col.end(), 0.0);
    col[size_t(c)] = 1.0;
    cholesky_solve(l, m, col.data());
    for (int i = 0; i < m; ++i) out[i * m + c] = col[size_t(i)];
  }
}

// For every row a of a GP with `rows` training rows: its m nearest rows (by `dist`) and either the
// inverse of their kernel matrix (targets == nullptr) or K⁻¹ T for `targets` (rows x 3).
template <class Dist, class Kernel>
bool build_anchors(int rows, int m, double noise, const Dist& dist, const Kernel& kernel,
                   const double* targets, Policy::Anchors& out) {
  m = std::min(m, rows);
  out.m = m;
  const size_t per = targets ? size_t(m) * 3 : size_t(m) * size_t(m);
  out.rows.assign(size_t(rows) * size_t(m), 0);
  out.data.assign(size_t(rows) * per, 0.0);
  std::vector<double> d(static_cast<size_t>(rows)), k(static_cast<size_t>(m * m)), col(static_cast<size_t>(m));
  std::vector<int32_t> order(static_cast<size_t>(rows));
  for (int a = 0; a < rows; ++a) {
    for (int r = 0; r < rows; ++r) {
      d[size_t(r)] = dist(a, r);
      order[size_t(r)] = r;
    }
    std::partial_sort(order.begin(), order.begin() + m, order.end(), [&d](int32_t x, int32_t y) {
      return d[size_t(x)] < d[size_t(y)] || (d[size_t(x)] == d[size_t(y)] && x < y);
    });
    int32_t* sel = &out.rows[size_t(a) * size_t(m)];
    std::copy(order.begin(), order.begin() + m, sel);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j <= i; ++j) k[size_t(i * m + j)] = k[size_t(j * m + i)] = kernel(sel[i], sel[j]);
      k[size_t(i * m + i)] += noise;
    }
    if (!cholesky(k, m)) return false;
    double* o = &out.data[size_t(a) * per];
    if (targets) {
      for (int c = 0; c < 3; ++c) {
        for (int i = 0; i < m; ++i) col[size_t(i)] = targets[size_t(sel[i]) * 3 + size_t(c)];
        cholesky_solve(k, m, col.data());
        for (int i = 0; i < m; ++i) o[i * 3 + c] = col[size_t(i)];
      }
    } else {
      cholesky_inverse(k, m, o);
    }
  }
  return true;
}

double sq(double v) { return v * v; }

}  // namespace

int pose_expansion_terms(int q, int degree) {
  if (q < 1 || q > latent::kMaxLatentDim || degree < 0 || degree > kMaxExpansionDegree) return 0;
  uint64_t c = 1;  // C(q + degree, degree), exact at every step
  for (int i = 1; i <= degree; ++i) {
    c = c * uint64_t(q + i) / uint64_t(i);
    if (c > uint64_t(kMaxExpansionTerms) * uint64_t(kMaxExpansionDegree)) return 0;
  }
  return c > uint64_t(kMaxExpansionTerms) ? 0 : int(c);
}

void pose_expansion_basis(int q, int degree, const double* u, double* row) {
  double l[latent::kMaxLatentDim][kMaxExpansionDegree + 1];
  for (int c = 0; c < q; ++c) legendre(u[c], degree, l[c]);
  basis_rows(l, q, 0, degree, 1.0, row);
}

double pose_expansion_value(int q, int degree, const double* u, const double* coef) {
  double l[latent::kMaxLatentDim][kMaxExpansionDegree + 1];
  for (int c = 0; c < q; ++c) legendre(u[c], degree, l[c]);
  return basis_sum(l, q, degree, coef);
}

uint64_t latent_model_fingerprint(const latent::LatentModel& model) {
  const latent::LatentModelDesc& d = model.desc();
  Fnv f;
  const int32_t sizes[4] = {d.joint_count, d.latent_dim, model.frame_count(),
                            static_cast<int32_t>(d.dynamics_input)};
  f.bytes(sizes, sizeof sizes);
  f.span<double>(d.x);
  f.bytes(d.alpha, sizeof d.alpha);
  f.bytes(d.beta, sizeof d.beta);
  f.bytes(d.gamma, sizeof d.gamma);
  f.span<double>(d.pose_mean);
  f.span<int32_t>(d.pose_channels);
  f.span<double>(d.pose_weights);
  f.span<int32_t>(d.velocity_frames);
  f.span<double>(d.velocity_weights);
  f.span<int32_t>(d.dynamics_frames);
  f.span<double>(d.dynamics_weights);
  return f.h;
}

Result<Policy> Policy::create(const latent::LatentModel& model, PolicyDesc d,
                              std::string_view name, const LocalOptions& local) {
  const int q = model.latent_dim();
  if (q <= 0) return policy_error(name, "the latent model is empty");
  const uint64_t fp = latent_model_fingerprint(model);
  if (d.model_fingerprint != fp) {
    char b[200];
    std::snprintf(b, sizeof b,
                  "was baked for latent model '%s' (fingerprint %016llx), not for this one "
                  "(fingerprint %016llx); re-run anima-bake policy on this model",
                  d.model.c_str(), static_cast<unsigned long long>(d.model_fingerprint),
                  static_cast<unsigned long long>(fp));
    return policy_error(name, b);
  }
  if (d.latent_dim != q) {
    return policy_error(name, "latent dim " + std::to_string(d.latent_dim) + " differs from the model's " + std::to_string(q));
  }
  if (d.task != TaskKind::kHeading && d.task != TaskKind::kStrike) {
    return policy_error(name, "unknown task kind");
  }
  const bool strike = d.task == TaskKind::kStrike;
  if (strike && d.task_dims != 2) return policy_error(name, "a strike task has 2 task dims");
  if (strike != !d.strike_chain.empty() || d.strike_chain.size() > size_t(kMaxStrikeChain)) {
    return policy_error(name, strike ? "a strike task needs a joint chain of 1 to 16 joints"
                                     : "only a strike task has a joint chain");
  }
  if (!(d.strike_speed >= 0.0f) || !std::isfinite(d.strike_speed)) {
    return policy_error(name, "strike speed threshold must be finite and >= 0");
  }
  for (size_t i = 0; i < d.strike_chain.size(); ++i) {
    const int32_t j = d.strike_chain[i];
    if ((i == 0) != (j == 0) || j < 0 || j >= model.joint_count() ||
        (i > 0 && j <= d.strike_chain[i - 1])) {
      return policy_error(name, "strike chain must start at the root (0) and increase through "
                                "joints of the model");
    }
  }
  if (d.task_dims < 1 || d.task_dims > kMaxTaskDims) return policy_error(name, "task dims not 1 or 2");
  for (int i = 0; i < d.task_dims; ++i) {
    if (d.grid[size_t(i)] < 2 || !(d.grid_max[size_t(i)] > d.grid_min[size_t(i)]) ||
        !std::isfinite(d.grid_min[size_t(i)]) || !std::isfinite(d.grid_max[size_t(i)])) {
      return policy_error(name, "task grid dimension " + std::to_string(i) +
                                    " needs >= 2 points and max > min");
    }
  }
  if (d.task_dims == 1) d.grid[1] = 1;
  if (d.cells() > kMaxGridCells) return policy_error(name, "task grid has too many cells");
  if (d.samples.empty() || d.samples.size() % size_t(2 * q) != 0) {
    return policy_error(name, "samples are not a multiple of 2 x latent dim " + std::to_string(q));
  }
  const int s = d.sample_count();
  if (s > kMaxSamples) return policy_error(name, "too many samples");
  if (d.values.size() != size_t(s) * size_t(d.cells())) {
    return policy_error(name, "values are not samples x grid cells");
  }
  if (!finite(d.samples) || !finite(d.values)) return policy_error(name, "non-finite samples or values");
  const PolicyParams& p = d.params;
  if (!(p.discount >= 0.0f && p.discount < 1.0f) || !(p.rho > 0.0f && p.rho < 1.0f) ||
      !(p.c_x >= 0.0f) || !(p.c_y >= 0.0f) || !(p.kappa >= 0.0f) ||
      !(p.velocity_scale > 0.0f) || !std::isfinite(p.velocity_scale) ||
      !(p.step_rate > 0.0f && p.step_rate <= 1000.0f) ||
      !(p.dynamics_floor >= 0.0f) || !std::isfinite(p.dynamics_floor) || p.neighbours < 1 ||
      p.neighbours > kMaxNeighbours || !std::isfinite(p.c_x) || !std::isfinite(p.c_y) ||
      !std::isfinite(p.kappa)) {
    return policy_error(name, "parameters out of range (discount in [0, 1), rho in (0, 1), "
                              "weights >= 0, neighbours in [1, 32])");
  }
  if (model.dynamics_rows() == 0 || model.velocity_rows() == 0) {
    return policy_error(name, "the latent model has no dynamics or velocity rows");
  }
  const PoseExpansion& pe = d.pose_expansion;
  if (!pe.empty()) {
    const int terms = pose_expansion_terms(q, pe.degree);
    bool ok = terms > 0 && std::isfinite(pe.radius) && pe.radius > 0.0f && !pe.anchors.empty() &&
              pe.coefficients.size() == pe.anchors.size() * size_t(terms);
    for (size_t i = 0; ok && i < pe.anchors.size(); ++i) {
      ok = pe.anchors[i] >= 0 && pe.anchors[i] < model.frame_count() && (i == 0 || pe.anchors[i] > pe.anchors[i - 1]);
    }
    for (size_t i = 0; ok && i < pe.coefficients.size(); ++i) ok = std::isfinite(pe.coefficients[i]);
    if (!ok) {
      return policy_error(name, "pose-variance expansion: needs a degree with at most " +
                                    std::to_string(kMaxExpansionTerms) + " terms, a radius > 0, " +
                                    "increasing anchor frames of the model and finite anchors x terms coefficients");
    }
  } else if (!pe.anchors.empty() || !pe.coefficients.empty()) {
    return policy_error(name, "pose-variance expansion of degree 0 with anchors or coefficients");
  }
  Policy out;
  out.model_ = &model;
  for (const int32_t a : pe.anchors) {
    const double* xa = model.desc().x.data() + size_t(a) * size_t(q);
    out.expansion_points_.insert(out.expansion_points_.end(), xa, xa + q);
  }
  out.q_ = q;
  out.samples_ = s;
  out.scaled_ = d.samples;
  for (int i = 0; i < s; ++i) {
    for (int c = 0; c < q; ++c) out.scaled_[size_t(i * 2 * q + q + c)] *= p.velocity_scale;
  }
  // Column copies (policy.h) of the samples, latent points, velocity rows and dynamics inputs.
  auto columns = [](auto& out_cols, auto&& value, int rows, int dims) {
    out_cols.resize(size_t(rows) * size_t(dims));
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < dims; ++c) out_cols[size_t(c) * size_t(rows) + size_t(r)] = value(r, c);
    }
  };
  columns(out.sample_cols_, [&](int r, int c) { return out.scaled_[size_t(r * 2 * q + c)]; }, s, 2 * q);
  columns(out.frame_cols_, [&](int r, int c) { return model.desc().x[size_t(r * q + c)]; },
          model.frame_count(), q);
  columns(out.vel_cols_, [&](int r, int c) {
    return c < q ? model.velocity_positions()[size_t(r * q + c)] : model.velocity_steps()[size_t(r * q + c - q)];
  }, model.velocity_rows(), 2 * q);
  columns(out.dyn_cols_, [&](int r, int c) { return model.dynamics_inputs()[size_t(r * 2 * q + c)]; },
          model.dynamics_rows(), 2 * q);
  // Ẏ root channels of every velocity row: (K + I/β4) K⁻¹ Ẏ, O(M² q) once.
  const latent::LatentModelDesc& md = model.desc();
  const int m = model.velocity_rows();
  const size_t vc = md.velocity_channels.size();
  out.vel_targets_.assign(size_t(m) * 3, 0.0);
  const auto pos = model.velocity_positions();
  const auto step = model.velocity_steps();
  for (int r = 0; r < m; ++r) {
    for (int t = 0; t < m; ++t) {
      double a2 = 0, v2 = 0, lin = 0;
      for (int c = 0; c < q; ++c) {
        const double dx = pos[size_t(r * q + c)] - pos[size_t(t * q + c)];
        const double dv = step[size_t(r * q + c)] - step[size_t(t * q + c)];
        a2 += dx * dx;
        v2 += dv * dv;
        lin += step[size_t(r * q + c)] * step[size_t(t * q + c)];
      }
      double k = md.beta[0] * lin * std::exp(-0.5 * md.beta[1] * a2 - 0.5 * md.beta[2] * v2);
      if (r == t) k += 1.0 / md.beta[3];
      for (size_t c = 0; c < vc && md.velocity_channels[c] < 3; ++c) {
        out.vel_targets_[size_t(r) * 3 + size_t(md.velocity_channels[c])] +=
            k * md.velocity_weights[size_t(t) * vc + c];
      }
    }
  }
  const int frames = model.frame_count();
  out.kinv_upper_.reserve(size_t(frames) * size_t(frames + 1) / 2);
  for (int i = 0; i < frames; ++i) {
    const double* row = md.pose_kinv.data() + size_t(i) * size_t(frames);
    out.kinv_upper_.insert(out.kinv_upper_.end(), row + i, row + frames);
  }
  // Local predictor anchors (control.h).
  if (local.pose_points < 1 || local.velocity_points < 1 || local.dynamics_points < 1 ||
      local.sample_pool < kRingActions || local.pose_points > 512 || local.velocity_points > 512 ||
      local.dynamics_points > 512 || local.exact_pose_evaluations < 0 ||
      local.exact_pose_evaluations > kMaxActions ||
      local.inducing_points < 1 || local.inducing_points > 4096) {
    return policy_error(name, "local predictor sizes out of range");
  }
  out.local_ = local;
  const double* X = md.x.data();
  const int n = model.frame_count();
  // kSparse's inducing rows: farthest-point sampling from row 0 (ties: the lower row), then the
  // inverse of their kernel matrix with the pose GP's noise, packed like kinv_upper_.
  {
    const int mi = std::min(local.inducing_points, n);
    std::vector<double> nearest(size_t(n), INFINITY);
    int next = 0;
    for (int s = 0; s < mi; ++s) {
      out.inducing_rows_.push_back(next);
      int far = 0;
      for (int r = 0; r < n; ++r) {
        double d2 = 0;
        for (int c = 0; c < q; ++c) d2 += sq(X[r * q + c] - X[next * q + c]);
        nearest[size_t(r)] = std::min(nearest[size_t(r)], d2);
        if (nearest[size_t(r)] > nearest[size_t(far)]) far = r;
      }
      next = far;
    }
    const std::vector<int32_t>& sel = out.inducing_rows_;
    std::vector<double> k(size_t(mi) * size_t(mi));
    for (int i = 0; i < mi; ++i) {
      for (int j = 0; j <= i; ++j) {
        double d2 = 0;
        for (int c = 0; c < q; ++c) d2 += sq(X[sel[size_t(i)] * q + c] - X[sel[size_t(j)] * q + c]);
        k[size_t(i * mi + j)] = k[size_t(j * mi + i)] = md.alpha[0] * std::exp(-0.5 * md.alpha[1] * d2);
      }
      k[size_t(i * mi + i)] += 1.0 / md.alpha[2];
    }
    // Not positive definite in floating point: no inducing rows (kSparse then uses the exact s²);
    // the other predictors do not need them, so the policy still loads.
    if (cholesky(k, mi)) {
      std::vector<double> inv(size_t(mi) * size_t(mi));
      cholesky_inverse(k, mi, inv.data());
      for (int i = 0; i < mi; ++i) {
        out.inducing_kinv_.insert(out.inducing_kinv_.end(), inv.begin() + i * mi + i, inv.begin() + (i + 1) * mi);
      }
    } else {
      out.inducing_rows_.clear();
    }
  }
  const bool ok_pose = build_anchors(
      n, local.pose_points, 1.0 / md.alpha[2],
      [&](int a, int b) {
        double s = 0;
        for (int c = 0; c < q; ++c) s += sq(X[a * q + c] - X[b * q + c]);
        return s;
      },
      [&](int a, int b) {
        double s = 0;
        for (int c = 0; c < q; ++c) s += sq(X[a * q + c] - X[b * q + c]);
        return md.alpha[0] * std::exp(-0.5 * md.alpha[1] * s);
      },
      nullptr, out.pose_);
  const bool ok_vel = build_anchors(
      m, local.velocity_points, 1.0 / md.beta[3],
      [&](int a, int b) {
        double a2 = 0, v2 = 0;
        for (int c = 0; c < q; ++c) {
          a2 += sq(pos[size_t(a * q + c)] - pos[size_t(b * q + c)]);
          v2 += sq(step[size_t(a * q + c)] - step[size_t(b * q + c)]);
        }
        return md.beta[1] * a2 + md.beta[2] * v2;
      },
      [&](int a, int b) {
        double a2 = 0, v2 = 0, lin = 0;
        for (int c = 0; c < q; ++c) {
          a2 += sq(pos[size_t(a * q + c)] - pos[size_t(b * q + c)]);
          v2 += sq(step[size_t(a * q + c)] - step[size_t(b * q + c)]);
          lin += step[size_t(a * q + c)] * step[size_t(b * q + c)];
        }
        return md.beta[0] * lin * std::exp(-0.5 * md.beta[1] * a2 - 0.5 * md.beta[2] * v2);
      },
      out.vel_targets_.data(), out.vel_);
  const auto u = model.dynamics_inputs();
  const bool ok_dyn = build_anchors(
      model.dynamics_rows(), local.dynamics_points, md.gamma[2],
      [&](int a, int b) {
        double s = 0;
        for (int c = 0; c < 2 * q; ++c) s += sq(u[size_t(a * 2 * q + c)] - u[size_t(b * 2 * q + c)]);
        return s;
      },
      [&](int a, int b) {
        double s = 0;
        for (int c = 0; c < 2 * q; ++c) s += sq(u[size_t(a * 2 * q + c)] - u[size_t(b * 2 * q + c)]);
        return md.gamma[0] * std::exp(-0.5 * md.gamma[1] * s);
      },
      nullptr, out.dyn_);
  if (!ok_pose || !ok_vel || !ok_dyn) {
    return policy_error(name, "a local kernel matrix of the latent model is not positive definite");
  }
  if (strike) {
    // FK channels of the chain (pose_vector.h), in the order strike_joint_position reads them.
    const int joints = model.joint_count();
    for (int c = 0; c < 5; ++c) out.strike_channels_.push_back(c);
    for (size_t i = 1; i < d.strike_chain.size(); ++i) {
      const int j = d.strike_chain[i];
      for (int c = 0; c < 4; ++c) out.strike_channels_.push_back(1 + 4 * j + c);
      for (int c = 0; c < 3; ++c) out.strike_channels_.push_back(latent::pose_translation_offset(joints, j) + c);
    }
    const std::vector<int32_t>& pc = md.pose_channels;
    for (int32_t ch : out.strike_channels_) {
      const auto it = std::lower_bound(pc.begin(), pc.end(), ch);
      out.strike_columns_.push_back(it != pc.end() && *it == ch ? int32_t(it - pc.begin()) : -1);
    }
  }
  out.desc_ = std::move(d);
  return out;
}

std::span<const float> Policy::sample(int i) const {
  return std::span<const float>(desc_.samples).subspan(size_t(i) * size_t(2 * q_), size_t(2 * q_));
}

// ---------------------------------------------------------------------------------------------
// PLCY v1: u32 task, task dims, latent dim, sample count, grid[2], periodic[2]; u64 model
// fingerprint; f32 discount, rho, c_x, c_y, kappa, velocity scale, step rate, dynamics floor;
// i32 neighbours;
// f32 grid min[2], grid max[2]; model name (string); align; f32 samples[S·2q]; align;
// f32 values[S·cells]; align.
// PLCY v2: v1 with task kind 0 (heading) or 1 (strike), and after grid max: f32 strike speed,
// u32 strike chain length (0 .. 16), i32 chain joints[length].
// PLCY v3: v2, then the pose-variance expansion: u32 degree (0 .. 16; 0: none), u32 anchor count
// A (0 when the degree is 0), f32 radius; i32 anchor frames[A]; align; f64
// coefficients[A · C(q + degree, degree)]; align.

Result<PolicyDesc> decode_policy(const PackSection& section) {
  const uint16_t version = section.version == 1 || section.version == 2 ? section.version : kPolicySectionVersion;
  if (auto ok = check_section_kind(section, kSectionPolicy, version); !ok) return ok.error();
  PayloadReader r(section);
  uint32_t task = 0, dims = 0, q = 0, samples = 0, grid[2] = {}, periodic[2] = {};
  if (!r.u32_in(task, 0, version == 1 ? 0 : 1, "task kind") || !r.u32_in(dims, 1, kMaxTaskDims, "task dims") ||
      !r.u32_in(q, 1, latent::kMaxLatentDim, "latent dim") ||
      !r.u32_in(samples, 1, kMaxSamples, "sample count") ||
      !r.u32_in(grid[0], 2, kMaxGridCells, "grid points") ||
      !r.u32_in(grid[1], 1, kMaxGridCells, "grid points") ||
      !r.u32_in(periodic[0], 0, 1, "periodic flag") ||
      !r.u32_in(periodic[1], 0, 1, "periodic flag")) {
    return r.error();
  }
  PolicyDesc d;
  d.task = static_cast<TaskKind>(task);
  d.latent_dim = int32_t(q);
  d.task_dims = int32_t(dims);
  d.grid = {int32_t(grid[0]), int32_t(grid[1])};
  d.periodic = {uint8_t(periodic[0]), uint8_t(periodic[1])};
  PolicyParams& p = d.params;
  if (!r.u64(d.model_fingerprint, "model fingerprint") || !r.f32(p.discount, "discount") ||
      !r.f32(p.rho, "rho") || !r.f32(p.c_x, "c_x") || !r.f32(p.c_y, "c_y") ||
      !r.f32(p.kappa, "kappa") || !r.f32(p.velocity_scale, "velocity scale") ||
      !r.f32(p.step_rate, "step rate") || !r.f32(p.dynamics_floor, "dynamics floor") || !r.i32(p.neighbours, "neighbours") ||
      !r.f32(d.grid_min[0], "grid min") || !r.f32(d.grid_min[1], "grid min") ||
      !r.f32(d.grid_max[0], "grid max") || !r.f32(d.grid_max[1], "grid max")) {
    return r.error();
  }
  if (version >= 2) {
    uint32_t chain = 0;
    if (!r.f32(d.strike_speed, "strike speed") ||
        !r.u32_in(chain, 0, kMaxStrikeChain, "strike chain length")) {
      return r.error();
    }
    d.strike_chain.resize(chain);
    for (int32_t& j : d.strike_chain) {
      if (!r.i32(j, "strike chain joint")) return r.error();
    }
  }
  if (!r.string(d.model, "model name") || !r.align()) return r.error();
  const uint64_t cells = uint64_t(grid[0]) * (dims > 1 ? grid[1] : 1);
  if (cells > kMaxGridCells) return r.fail("grid has " + std::to_string(cells) + " cells");
  if (!r.f32s(d.samples, uint64_t(samples) * 2 * q, "samples") || !r.align() ||
      !r.f32s(d.values, uint64_t(samples) * cells, "values") || !r.align()) {
    return r.error();
  }
  if (version >= 3) {
    PoseExpansion& pe = d.pose_expansion;
    uint32_t degree = 0, anchors = 0;
    if (!r.u32_in(degree, 0, kMaxExpansionDegree, "expansion degree") ||
        !r.u32_in(anchors, degree == 0 ? 0 : 1, degree == 0 ? 0 : uint32_t(kMaxSamples), "expansion anchor count") ||
        !r.f32(pe.radius, "expansion radius")) {
      return r.error();
    }
    pe.degree = int32_t(degree);
    const int terms = pose_expansion_terms(int(q), int(degree));
    if (degree > 0 && (terms == 0 || !(pe.radius > 0.0f) || !std::isfinite(pe.radius))) {
      return r.fail("expansion of degree " + std::to_string(degree) + " in " + std::to_string(q) +
                    " dims has too many terms or a radius not > 0");
    }
    if (degree == 0 && pe.radius != 0.0f) return r.fail("expansion of degree 0 with a radius");
    if (!r.i32s(pe.anchors, anchors, "expansion anchors") || !r.align() ||
        !r.f64s(pe.coefficients, uint64_t(anchors) * uint64_t(terms), "expansion coefficients") || !r.align()) {
      return r.error();
    }
    for (size_t i = 0; i < pe.anchors.size(); ++i) {
      if (pe.anchors[i] < 0 || (i > 0 && pe.anchors[i] <= pe.anchors[i - 1])) return r.fail("expansion anchors not increasing frames");
    }
    for (double c : pe.coefficients) {
      if (!std::isfinite(c)) return r.fail("non-finite expansion coefficient");
    }
  }
  if (!r.end()) return r.error();
  if (!finite(d.samples) || !finite(d.values)) return r.fail("non-finite samples or values");
  return d;
}

Result<PolicyDesc> read_policy(const Pack& pack, std::string_view name) {
  const PackSection* s = pack.find(kSectionPolicy, name);
  if (!s) {
    return make_error("pack: no PLCY section" +
                      (name.empty() ? std::string() : " named '" + std::string(name) + "'"));
  }
  return decode_policy(*s);
}

Result<PackPolicy> read_pack_policy(const Pack& pack, std::string_view name) {
  auto desc = read_policy(pack, name);
  if (!desc) return desc.error();
  PackPolicy out;
  out.name = pack.find(kSectionPolicy, name)->name;
  auto model = latent::read_latent_model(pack, desc->model);
  if (!model) return model.error();
  out.model = std::make_unique<latent::LatentModel>(std::move(*model));
  auto skeleton = read_skeleton(pack, out.model->desc().skeleton);
  if (!skeleton) return skeleton.error();
  out.skeleton = std::move(*skeleton);
  auto policy = Policy::create(*out.model, std::move(*desc), out.name);
  if (!policy) return policy.error();
  out.policy = std::make_unique<Policy>(std::move(*policy));
  return out;
}

namespace {

constexpr const char* kTitle = "latent controller policy";

Result<void> validate_policy(const Pack& pack, const PackSection& s) {
  auto d = decode_policy(s);
  if (!d) return d.error();
  // Bound to a model in the same pack when one of that name is there.
  if (const PackSection* m = pack.find(latent::kSectionLatentModel, d->model)) {
    auto model = latent::decode_latent_model(*m);
    if (!model) return model.error();
    if (auto p = Policy::create(*model, std::move(*d), s.name); !p) return p.error();
  }
  return {};
}

void describe_policy(const Pack&, const PackSection& s, const DescribeOptions& o,
                     std::string& out) {
  auto d = decode_policy(s);
  if (!d) {
    append_printf(out, "%s\n  error: %s\n", kTitle, d.error().message.c_str());
    return;
  }
  const int q = d->latent_dim;
  const int n = d->sample_count();
  append_printf(out, "%s, task %s, for latent model '%s' (fingerprint %016llx)\n", kTitle,
                task_kind_name(d->task), d->model.c_str(),
                static_cast<unsigned long long>(d->model_fingerprint));
  if (!d->strike_chain.empty()) {
    append_printf(out, "  striking joint %d (chain", int(d->strike_chain.back()));
    for (int32_t j : d->strike_chain) append_printf(out, " %d", int(j));
    append_printf(out, "), speed threshold %.4g m/s\n", double(d->strike_speed));
  }
  append_printf(out, "  %d samples in (x, xdot) of latent dim %d, grid", n, q);
  for (int i = 0; i < d->task_dims; ++i) {
    append_printf(out, " %s%d over [%.4g, %.4g%s", i ? "x " : "", d->grid[size_t(i)],
                  double(d->grid_min[size_t(i)]), double(d->grid_max[size_t(i)]),
                  d->periodic[size_t(i)] ? ") periodic" : "]");
  }
  const PolicyParams& p = d->params;
  append_printf(out, "\n  discount %.4g, rho %.3g, c_x %.3g, c_y %.4g, kappa %.3g, k %d, "
                "xdot scale %.4g, %.3g steps/s, dynamics floor %.4g\n",
                double(p.discount), double(p.rho), double(p.c_x), double(p.c_y),
                double(p.kappa), p.neighbours, double(p.velocity_scale), double(p.step_rate),
                double(p.dynamics_floor));
  float lo = d->values[0], hi = d->values[0];
  for (float v : d->values) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  append_printf(out, "  values in [%.4g, %.4g]\n", double(lo), double(hi));
  const PoseExpansion& pe = d->pose_expansion;
  if (pe.empty()) {
    out += "  pose variance: exact (no expansion)\n";
  } else {
    append_printf(out, "  pose variance: expansions of degree %d (%d terms) around %d anchor frames, radius %.4g\n",
                  int(pe.degree), pose_expansion_terms(q, pe.degree), int(pe.anchors.size()), double(pe.radius));
  }
  if (!o.full) return;
  const size_t cells = size_t(d->cells());
  for (int i = 0; i < n; ++i) {
    append_printf(out, "  sample %d:", i);
    for (int c = 0; c < 2 * q; ++c) append_printf(out, " %.6g", double(d->samples[size_t(i * 2 * q + c)]));
    out += "  values:";
    for (size_t c = 0; c < cells; ++c) append_printf(out, " %.5g", double(d->values[size_t(i) * cells + c]));
    out += '\n';
  }
}

constexpr SectionKind kKinds[] = {
    {kSectionPolicy, 1, kTitle, validate_policy, describe_policy},
    {kSectionPolicy, 2, kTitle, validate_policy, describe_policy},
    {kSectionPolicy, kPolicySectionVersion, kTitle, validate_policy, describe_policy},
};

}  // namespace

std::span<const SectionKind> section_kinds() { return kKinds; }

}  // namespace anima::control
