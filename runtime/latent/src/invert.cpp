// Latent inversion (Levine et al. 2012 §6.3, after Grochow et al. 2004): the x maximising
// p(y | x), i.e. minimising E(x) = |W (y - g_y(x))|² / (2 S) + d/2 ln S with S = s²(x) + noise,
// by BFGS in the latent space from the closest example frame. No allocation.
#include <algorithm>
#include <cmath>
#include <limits>

#include "anima/latent/predict.h"
#include "workspace_access.h"

namespace anima::latent {


namespace {

using WA = WorkspaceAccess;

// E(x) and, when grad != nullptr, dE/dx.
double inversion_objective(const LatentModel& model, std::span<const float> y_target,
                           const double* x, LatentWorkspace& ws, double* grad) {
  const LatentModelDesc& d = model.desc();
  const int n = model.frame_count(), q = d.latent_dim;
  const size_t pc = d.pose_channels.size();
  double* k = WA::k(ws).data();
  double* v = WA::v(ws).data();
  double* g = WA::y(ws).data();  // reused: residuals r_c of the modelled channels
  for (int i = 0; i < n; ++i) {
    const double* p = d.x.data() + static_cast<size_t>(i * q);
    double d2 = 0.0;
    for (int c = 0; c < q; ++c) d2 += (x[c] - p[c]) * (x[c] - p[c]);
    k[i] = d.alpha[0] * std::exp(-0.5 * d.alpha[1] * d2);
  }
  std::fill(g, g + pc, 0.0);
  for (int i = 0; i < n; ++i) {
    const double* w = d.pose_weights.data() + static_cast<size_t>(i) * pc;
    for (size_t c = 0; c < pc; ++c) g[c] += k[i] * w[c];
  }
  double rr = 0.0;
  for (size_t c = 0; c < pc; ++c) {
    const int ch = d.pose_channels[c];
    g[c] = d.pose_scale[c] * (double(y_target[size_t(ch)]) - d.pose_mean[size_t(ch)] - g[c]);
    rr += g[c] * g[c];
  }
  double quad = 0.0;
  for (int i = 0; i < n; ++i) {
    const double* row = d.pose_kinv.data() + static_cast<size_t>(i) * static_cast<size_t>(n);
    double acc = 0.0;
    for (int j = 0; j < n; ++j) acc += row[j] * k[j];
    v[i] = acc;
    quad += k[i] * acc;
  }
  const double S = std::max(d.alpha[0] - quad, 0.0) + model.pose_noise();
  const double dims = static_cast<double>(pc);
  const double value = 0.5 * rr / S + 0.5 * dims * std::log(S);
  if (grad) {
    std::fill(grad, grad + q, 0.0);
    const double vs = dims / S - rr / (S * S);
    for (int i = 0; i < n; ++i) {
      const double* w = d.pose_weights.data() + static_cast<size_t>(i) * pc;
      double e = 0.0;
      for (size_t c = 0; c < pc; ++c) e += g[c] * d.pose_scale[c] * w[c];
      const double ci = (-e / S - v[i] * vs) * (-d.alpha[1] * k[i]);
      const double* p = d.x.data() + static_cast<size_t>(i * q);
      for (int c = 0; c < q; ++c) grad[c] += ci * (x[c] - p[c]);
    }
  }
  return value;
}

}  // namespace

InversionResult latent_invert(const LatentModel& model, std::span<const float> y,
                              LatentWorkspace& ws, std::span<float> x_out,
                              const InversionOptions& options) {
  InversionResult result;
  const int q = model.latent_dim();
  if (!ws.fits(model) || static_cast<int>(y.size()) != model.pose_dim() ||
      static_cast<int>(x_out.size()) != q) {
    return result;
  }
  const LatentModelDesc& d = model.desc();
  const int n = model.frame_count();
  const size_t pc = d.pose_channels.size();

  // Closest example frame in W-scaled pose distance, against the model's reconstruction of
  // each training frame (precomputed when the model was built): O(N d).
  double best = std::numeric_limits<double>::infinity();
  const auto recon = model.frame_reconstructions();
  for (int f = 0; f < n; ++f) {
    const double* z = recon.data() + static_cast<size_t>(f) * pc;
    double dist = 0.0;
    for (size_t c = 0; c < pc; ++c) {
      const int ch = d.pose_channels[c];
      const double r = d.pose_scale[c] * (double(y[size_t(ch)]) - d.pose_mean[size_t(ch)]) - z[c];
      dist += r * r;
    }
    if (dist < best) {
      best = dist;
      result.start_frame = f;
    }
  }

  double* s = WA::scratch(ws).data();
  double* x = s;
  double* gx = s + q;
  double* xn = s + 2 * q;
  double* gn = s + 3 * q;
  double* p = s + 4 * q;
  double* sv = s + 5 * q;
  double* yv = s + 6 * q;
  double* hy = s + 7 * q;
  double* H = s + 8 * q;
  for (int c = 0; c < q; ++c) x[c] = d.x[static_cast<size_t>(result.start_frame * q + c)];
  double fx = inversion_objective(model, y, x, ws, gx);
  double gnorm = 0.0;
  for (int c = 0; c < q; ++c) gnorm += gx[c] * gx[c];
  gnorm = std::sqrt(gnorm);
  // First step: a tenth of the kernel length scale along the gradient.
  const double h0 = gnorm > 0.0 ? 0.1 / (std::sqrt(d.alpha[1]) * gnorm) : 1.0;
  for (int i = 0; i < q * q; ++i) H[i] = 0.0;
  for (int c = 0; c < q; ++c) H[c * q + c] = h0;

  int it = 0;
  for (; it < options.max_iterations && gnorm > 0.0; ++it) {
    double slope = 0.0;
    for (int r = 0; r < q; ++r) {
      double acc = 0.0;
      for (int c = 0; c < q; ++c) acc += H[r * q + c] * gx[c];
      p[r] = -acc;
      slope += p[r] * gx[r];
    }
    if (slope >= 0.0) {  // not a descent direction: restart from the scaled gradient
      for (int c = 0; c < q; ++c) p[c] = -h0 * gx[c];
      slope = -h0 * gnorm * gnorm;
    }
    double t = 1.0, fn = 0.0;
    bool accepted = false;
    for (int ls = 0; ls < 30; ++ls, t *= 0.5) {
      for (int c = 0; c < q; ++c) xn[c] = x[c] + t * p[c];
      fn = inversion_objective(model, y, xn, ws, gn);
      if (std::isfinite(fn) && fn <= fx + 1e-4 * t * slope) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    double sy = 0.0, yhy = 0.0;
    for (int c = 0; c < q; ++c) {
      sv[c] = xn[c] - x[c];
      yv[c] = gn[c] - gx[c];
      sy += sv[c] * yv[c];
    }
    for (int r = 0; r < q; ++r) {
      double acc = 0.0;
      for (int c = 0; c < q; ++c) acc += H[r * q + c] * yv[c];
      hy[r] = acc;
      yhy += yv[r] * acc;
    }
    if (sy > 1e-300) {
      // H += (sy + yHy) ssᵀ / sy² - (Hy sᵀ + s yᵀH) / sy
      const double a = (sy + yhy) / (sy * sy);
      for (int r = 0; r < q; ++r) {
        for (int c = 0; c < q; ++c) {
          H[r * q + c] += a * sv[r] * sv[c] - (hy[r] * sv[c] + sv[r] * hy[c]) / sy;
        }
      }
    }
    const double change = fx - fn;
    for (int c = 0; c < q; ++c) {
      x[c] = xn[c];
      gx[c] = gn[c];
    }
    fx = fn;
    gnorm = 0.0;
    for (int c = 0; c < q; ++c) gnorm += gx[c] * gx[c];
    gnorm = std::sqrt(gnorm);
    if (change <= options.tolerance * std::max(1.0, std::abs(fx))) {
      ++it;
      break;
    }
  }
  for (int c = 0; c < q; ++c) x_out[size_t(c)] = static_cast<float>(x[c]);
  result.ok = true;
  result.iterations = it;
  result.objective = fx;
  return result;
}

}  // namespace anima::latent
