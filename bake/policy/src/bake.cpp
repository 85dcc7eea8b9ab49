// Value iteration and Bellman-error refinement (policy_bake.h).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <nanoflann.hpp>
#include <numbers>
#include <thread>

#include "anima/bake/policy/policy_bake.h"
#include "anima/core/random.h"
#include "anima/latent/predict.h"
#include "parallel.h"

namespace anima::bake::policy {
namespace {

using control::ActionSet;
using control::Candidate;
using control::Policy;
using control::PolicyDesc;
using control::Predictor;

double now() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

using Rng = SplitMix64;

// nanoflann adaptor over the policy's scaled samples.
struct Cloud {
  const float* pts;
  size_t n, dim;
  size_t kdtree_get_point_count() const { return n; }
  float kdtree_get_pt(size_t i, size_t d) const { return pts[i * dim + d]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud,
                                                 -1, uint32_t>;

// Per (sample, action): successor neighbours; per (sample, action, cell): reward and θ weights.
struct Transitions {
  int samples = 0, actions = 0, cells = 0, k = 0, corners = 0;
  std::vector<int> count;          // actions per sample
  std::vector<uint32_t> nbr;       // [s][a][k]
  std::vector<float> nbr_w;        // [s][a][k]
  std::vector<float> reward;       // [s][a][g]: R + R_Q
  std::vector<int> cell;           // [s][a][g][corner]
  std::vector<float> cell_w;       // [s][a][g][corner]
};

// The θ value of grid cell g.
void cell_theta(const PolicyDesc& d, int g, float* theta) {
  int idx[2] = {g % d.grid[0], g / d.grid[0]};
  for (int k = 0; k < d.task_dims; ++k) {
    const int n = d.grid[size_t(k)];
    const float lo = d.grid_min[size_t(k)], hi = d.grid_max[size_t(k)];
    theta[k] = d.periodic[size_t(k)] ? lo + (hi - lo) * float(idx[k]) / float(n)
                                     : lo + (hi - lo) * float(idx[k]) / float(n - 1);
  }
}

Transitions precompute(const Policy& policy, int threads) {
  const PolicyDesc& d = policy.desc();
  const int q = policy.latent_dim(), s = policy.sample_count(), cells = d.cells();
  Transitions t;
  t.samples = s;
  t.actions = control::kMaxActions;
  t.cells = cells;
  t.k = std::min(policy.params().neighbours, s);
  t.corners = d.task_dims == 1 ? 2 : 4;
  const size_t sa = size_t(s) * size_t(t.actions);
  t.count.assign(size_t(s), 0);
  t.nbr.assign(sa * size_t(t.k), 0);
  t.nbr_w.assign(sa * size_t(t.k), 0.0f);
  t.reward.assign(sa * size_t(cells), -1e30f);
  t.cell.assign(sa * size_t(cells) * size_t(t.corners), 0);
  t.cell_w.assign(sa * size_t(cells) * size_t(t.corners), 0.0f);
  const Cloud cloud{policy.scaled_samples().data(), size_t(s), size_t(2 * q)};
  Tree tree(2 * q, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  const float vs = policy.params().velocity_scale;
  parallel_for(s, threads, [&](int begin, int end) {
    control::ControlWorkspace ws(policy);
    ActionSet acts;
    std::vector<uint32_t> idx(size_t(t.k));
    std::vector<float> d2(size_t(t.k));
    for (int i = begin; i < end; ++i) {
      const float* si = policy.sample(i).data();
      float xp[latent::kMaxLatentDim];
      for (int c = 0; c < q; ++c) xp[c] = si[c] - si[q + c];
      control::build_actions(policy, std::span<const float>(si, size_t(q)),
                             std::span<const float>(xp, size_t(q)), Predictor::kExact, ws, acts);
      t.count[size_t(i)] = acts.count;
      for (int a = 0; a < acts.count; ++a) {
        const Candidate& c = acts.actions[a];
        float query[2 * latent::kMaxLatentDim];
        for (int j = 0; j < q; ++j) {
          query[j] = c.x[j];
          query[q + j] = vs * (c.x[j] - si[j]);
        }
        const size_t found = tree.knnSearch(query, size_t(t.k), idx.data(), d2.data());
        const size_t at = (size_t(i) * size_t(t.actions) + size_t(a));
        float w[control::kMaxNeighbours];
        control::inverse_square_weights(d2.data(), int(found), w);
        for (size_t j = 0; j < found; ++j) {
          t.nbr[at * size_t(t.k) + j] = idx[j];
          t.nbr_w[at * size_t(t.k) + j] = w[j];
        }
        for (int g = 0; g < cells; ++g) {
          float theta[2] = {0, 0}, next[2] = {0, 0};
          cell_theta(d, g, theta);
          const std::span<const float> th(theta, size_t(d.task_dims));
          t.reward[at * size_t(cells) + size_t(g)] = control::task_reward(policy, th, c) + c.quality;
          control::advance_task(policy, th, c, std::span<float>(next, size_t(d.task_dims)));
          int cc[4];
          float cw[4];
          const int n = control::grid_weights(d, std::span<const float>(next, size_t(d.task_dims)), cc, cw);
          for (int k = 0; k < n; ++k) {
            t.cell[(at * size_t(cells) + size_t(g)) * size_t(t.corners) + size_t(k)] = cc[k];
            t.cell_w[(at * size_t(cells) + size_t(g)) * size_t(t.corners) + size_t(k)] = cw[k];
          }
        }
      }
    }
  });
  return t;
}

// One Jacobi sweep; returns max |Δ|.
double sweep(const Transitions& t, float gamma, const std::vector<float>& v, std::vector<float>& out,
             int threads) {
  std::vector<double> residual(size_t(std::max(1, threads)), 0.0);
  const int chunks = std::max(1, std::min(threads, t.samples));
  parallel_for(chunks, chunks, [&](int cb, int ce) {
    for (int chunk = cb; chunk < ce; ++chunk) {
      const int b = int(int64_t(t.samples) * chunk / chunks);
      const int e = int(int64_t(t.samples) * (chunk + 1) / chunks);
      double res = 0;
      for (int i = b; i < e; ++i) {
        for (int g = 0; g < t.cells; ++g) {
          float best = -1e30f;
          for (int a = 0; a < t.count[size_t(i)]; ++a) {
            const size_t at = size_t(i) * size_t(t.actions) + size_t(a);
            const size_t rc = at * size_t(t.cells) + size_t(g);
            const int* cc = &t.cell[rc * size_t(t.corners)];
            const float* cw = &t.cell_w[rc * size_t(t.corners)];
            float succ = 0;
            for (int j = 0; j < t.k; ++j) {
              const float* row = &v[size_t(t.nbr[at * size_t(t.k) + size_t(j)]) * size_t(t.cells)];
              float s = 0;
              for (int c = 0; c < t.corners; ++c) s += cw[c] * row[cc[c]];
              succ += t.nbr_w[at * size_t(t.k) + size_t(j)] * s;
            }
            best = std::max(best, t.reward[rc] + gamma * succ);
          }
          const size_t o = size_t(i) * size_t(t.cells) + size_t(g);
          res = std::max(res, double(std::fabs(best - v[o])));
          out[o] = best;
        }
      }
      residual[size_t(chunk)] = res;
    }
  });
  return *std::max_element(residual.begin(), residual.end());
}

struct Visited {
  std::vector<float> state;  // (x, ẋ) per visited step
  std::vector<double> error;  // Bellman error
  std::vector<int> candidates, fallbacks;  // per rollout: candidate actions, exact-s² fallbacks
};

Visited rollouts(const Policy& policy, const PolicyBakeOptions& o, uint64_t seed, int threads) {
  const int q = policy.latent_dim(), dims = policy.desc().task_dims;
  const int n = o.rollouts, len = o.rollout_steps;
  Visited v;
  v.state.assign(size_t(n) * size_t(len) * size_t(2 * q), 0.0f);
  v.error.assign(size_t(n) * size_t(len), 0.0);
  v.candidates.assign(size_t(n), 0);
  v.fallbacks.assign(size_t(n), 0);
  parallel_for(n, threads, [&](int begin, int end) {
    control::ControlWorkspace ws(policy);
    ActionSet acts;
    for (int r = begin; r < end; ++r) {
      Rng rng{seed * 1000003ull + uint64_t(r)};
      const float* s0 = policy.sample(int(rng.next() % uint64_t(policy.sample_count()))).data();
      float x[latent::kMaxLatentDim], xp[latent::kMaxLatentDim], theta[2] = {0, 0}, next[2];
      for (int c = 0; c < q; ++c) {
        x[c] = s0[c];
        xp[c] = s0[c] - s0[q + c];
      }
      const PolicyDesc& d = policy.desc();
      for (int step = 0; step < len; ++step) {
        if (step % std::max(1, o.task_change_steps) == 0) {
          for (int k = 0; k < dims; ++k) {
            theta[k] = d.grid_min[size_t(k)] +
                       float(rng.uniform()) * (d.grid_max[size_t(k)] - d.grid_min[size_t(k)]);
          }
        }
        const std::span<const float> xs(x, size_t(q)), th(theta, size_t(dims));
        control::build_actions(policy, xs, std::span<const float>(xp, size_t(q)),
                               o.rollout_predictor, ws, acts);
        const control::Choice ch = control::choose_action(policy, xs, acts, th, o.rollout_predictor, ws);
        v.candidates[size_t(r)] += acts.count;
        v.fallbacks[size_t(r)] += ws.pose_fallbacks_;
        float xd[latent::kMaxLatentDim];
        for (int c = 0; c < q; ++c) xd[c] = x[c] - xp[c];
        const float here = control::estimate_value(policy, xs, std::span<const float>(xd, size_t(q)),
                                                   th, Predictor::kExact, ws);
        const size_t at = size_t(r) * size_t(len) + size_t(step);
        v.error[at] = double(here - ch.score) * double(here - ch.score);
        std::copy(x, x + q, &v.state[at * size_t(2 * q)]);
        std::copy(xd, xd + q, &v.state[at * size_t(2 * q) + size_t(q)]);
        const Candidate& c = acts.actions[ch.action];
        control::advance_task(policy, th, c, std::span<float>(next, size_t(dims)));
        std::copy(next, next + dims, theta);
        std::copy(x, x + q, xp);
        std::copy(c.x, c.x + q, x);
      }
    }
  });
  return v;
}

// EM clustering with fixed widths (σ_c² = em_width · mean |ẋ|² of the members), weighted by
// Bellman error; returns the centres (2q each) of clusters that kept weight.
std::vector<float> cluster(const Visited& v, int q, int clusters, const PolicyBakeOptions& o,
                           uint64_t seed, int threads, double* mean_error) {
  const int dim = 2 * q;
  const int n = int(v.error.size());
  double total = 0;
  for (double e : v.error) total += e;
  *mean_error = n ? total / n : 0.0;
  std::vector<float> centres;
  if (n == 0 || clusters <= 0 || !(total > 0)) return centres;
  // Initial centres: distinct visited states drawn with probability ∝ Bellman error.
  Rng rng{seed ^ 0x5bd1e995ull};
  std::vector<double> w = v.error;
  int k = 0;
  std::vector<double> mu;
  for (; k < clusters; ++k) {
    double sum = 0;
    for (double e : w) sum += e;
    if (!(sum > 0)) break;
    double pick = rng.uniform() * sum;
    int j = 0;
    for (; j < n - 1 && pick >= w[size_t(j)]; ++j) pick -= w[size_t(j)];
    for (int c = 0; c < dim; ++c) mu.push_back(v.state[size_t(j) * size_t(dim) + size_t(c)]);
    w[size_t(j)] = 0;
  }
  std::vector<double> var(size_t(k), 0.0);
  auto xdot2 = [&](int j) {
    double s = 0;
    for (int c = q; c < dim; ++c) s += double(v.state[size_t(j * dim + c)]) * v.state[size_t(j * dim + c)];
    return s;
  };
  double all = 0;
  for (int j = 0; j < n; ++j) all += xdot2(j);
  std::fill(var.begin(), var.end(), std::max(1e-12, o.em_width * all / n));
  std::vector<double> resp(size_t(n) * size_t(k));
  for (int it = 0; it < o.em_iterations; ++it) {
    parallel_for(n, threads, [&](int b, int e) {
      for (int j = b; j < e; ++j) {
        double* rj = &resp[size_t(j) * size_t(k)];
        double top = -1e300;
        for (int c = 0; c < k; ++c) {
          double d2 = 0;
          for (int i = 0; i < dim; ++i) {
            const double dv = v.state[size_t(j * dim + i)] - mu[size_t(c * dim + i)];
            d2 += dv * dv;
          }
          rj[c] = -0.5 * d2 / var[size_t(c)] - 0.5 * dim * std::log(var[size_t(c)]);
          top = std::max(top, rj[c]);
        }
        double s = 0;
        for (int c = 0; c < k; ++c) s += (rj[c] = std::exp(rj[c] - top));
        for (int c = 0; c < k; ++c) rj[c] /= s;
      }
    });
    std::vector<double> acc(size_t(k) * size_t(dim), 0.0), mass(size_t(k), 0.0), v2(size_t(k), 0.0);
    for (int j = 0; j < n; ++j) {
      const double xd = xdot2(j);
      for (int c = 0; c < k; ++c) {
        const double r = resp[size_t(j) * size_t(k) + size_t(c)] * v.error[size_t(j)];
        if (r == 0) continue;
        mass[size_t(c)] += r;
        v2[size_t(c)] += r * xd;
        for (int i = 0; i < dim; ++i) acc[size_t(c * dim + i)] += r * v.state[size_t(j * dim + i)];
      }
    }
    for (int c = 0; c < k; ++c) {
      if (!(mass[size_t(c)] > 0)) continue;
      for (int i = 0; i < dim; ++i) mu[size_t(c * dim + i)] = acc[size_t(c * dim + i)] / mass[size_t(c)];
      var[size_t(c)] = std::max(1e-12, o.em_width * v2[size_t(c)] / mass[size_t(c)]);
    }
    if (it + 1 == o.em_iterations) {
      for (int c = 0; c < k; ++c) {
        if (!(mass[size_t(c)] > 1e-12 * total)) continue;
        for (int i = 0; i < dim; ++i) centres.push_back(float(mu[size_t(c * dim + i)]));
      }
    }
  }
  return centres;
}

}  // namespace

Result<PolicyBakeResult> bake_policy(const latent::LatentModel& model, std::string model_name,
                                     const PolicyBakeOptions& o) {
  const double t0 = now();
  const int q = model.latent_dim();
  const latent::LatentModelDesc& md = model.desc();
  if (!(md.mu_sigma > 0)) return make_error("policy bake: the latent model has no mean pose variance");
  if (o.task == control::TaskKind::kHeading && (o.grid < 2 || o.grid > control::kMaxGridCells)) return make_error("policy bake: grid must be in [2, 4096]");
  const int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  PolicyDesc d;
  d.model = std::move(model_name);
  d.model_fingerprint = control::latent_model_fingerprint(model);
  d.latent_dim = q;
  d.task = o.task;
  d.params = o.params;
  PolicyBakeResult result;
  result.mu_sigma_examples = md.mu_sigma;
  result.mu_sigma = md.mu_sigma;
  if (o.quality_midpoints) {
    latent::LatentWorkspace lws(model);
    double sum = 0;
    int count = 0;
    float mid[latent::kMaxLatentDim];
    for (const latent::LatentClipRange& c : md.clips) {
      for (int f = c.start + 1; f < c.start + c.count; ++f) {
        for (int i = 0; i < q; ++i) mid[i] = float(0.5 * (md.x[size_t(f * q + i)] + md.x[size_t((f - 1) * q + i)]));
        sum += latent::latent_pose_variance(model, std::span<const float>(mid, size_t(q)), lws);
        ++count;
      }
    }
    if (count > 0 && sum > 0) result.mu_sigma = sum / count;
  }
  d.params.c_y = float(double(o.params.c_y) / result.mu_sigma);
  const float pi = std::numbers::pi_v<float>;
  const bool strike = o.task == control::TaskKind::kStrike;
  if (strike) {
    // θ = (target distance, target angle) around the character (§7.1), a 2-D grid.
    if (o.strike_chain.empty()) {
      return make_error("policy bake: the strike task needs a striking joint (--set joint=NAME)");
    }
    if (!(o.distance_max > o.distance_min) || o.distance_grid < 2 || o.angle_grid < 2 ||
        o.distance_grid * o.angle_grid > control::kMaxGridCells) {
      return make_error("policy bake: the strike grid needs distance_max > distance_min and at "
                        "least 2 points per dimension");
    }
    const bool full = o.angle_range >= pi - 1e-6f;
    d.task_dims = 2;
    d.grid = {o.distance_grid, o.angle_grid};
    d.grid_min = {o.distance_min, full ? -pi : -o.angle_range};
    d.grid_max = {o.distance_max, full ? pi : o.angle_range};
    d.periodic = {0, uint8_t(full ? 1 : 0)};
    d.params.kappa = o.strike_kappa;
    d.strike_chain = o.strike_chain;
  } else {
    d.task_dims = 1;
    d.grid = {o.grid, 1};
    d.grid_min = {-pi, 0.0f};
    d.grid_max = {pi, 0.0f};
    d.periodic = {1, 0};
  }
  // Initial samples: every example frame with a predecessor in its clip, (x_t, x_t - x_{t-1}).
  double xm[latent::kMaxLatentDim] = {}, x2 = 0, v2 = 0;
  int examples = 0;
  for (const latent::LatentClipRange& c : md.clips) {
    for (int f = c.start + 1; f < c.start + c.count; ++f) {
      for (int i = 0; i < q; ++i) d.samples.push_back(float(md.x[size_t(f * q + i)]));
      for (int i = 0; i < q; ++i) {
        const double v = md.x[size_t(f * q + i)] - md.x[size_t((f - 1) * q + i)];
        d.samples.push_back(float(v));
        v2 += v * v;
        xm[i] += md.x[size_t(f * q + i)];
      }
      ++examples;
    }
  }
  if (examples < 2) return make_error("policy bake: the latent model has fewer than 2 example steps");
  for (int i = 0; i < q; ++i) xm[i] /= examples;
  {
    double len = 0;
    for (int s = 0; s < examples; ++s) {
      double n2 = 0;
      for (int i = 0; i < q; ++i) n2 += double(d.samples[size_t(s * 2 * q + q + i)]) * d.samples[size_t(s * 2 * q + q + i)];
      len += std::sqrt(n2);
    }
    const double floor = o.step_floor * len / examples;
    d.params.dynamics_floor = float(floor * floor);
  }
  for (int s = 0; s < examples; ++s) {
    for (int i = 0; i < q; ++i) x2 += (d.samples[size_t(s * 2 * q + i)] - xm[i]) * (d.samples[size_t(s * 2 * q + i)] - xm[i]);
  }
  if (o.velocity_scale > 0) {
    d.params.velocity_scale = o.velocity_scale;
  } else {
    d.params.velocity_scale = float(o.velocity_weight * std::sqrt(x2 / std::max(v2, 1e-30)));
  }
  if (!(d.params.velocity_scale > 0) || !std::isfinite(d.params.velocity_scale)) {
    return make_error("policy bake: the examples do not move in the latent space");
  }
  const int cells = d.cells();
  d.values.assign(size_t(examples) * size_t(cells), 0.0f);
  if (strike) {
    // v_min: a fraction of the striking joint's fastest example strike (its peak speed over all
    // clips: a kick's toe barely moves in the punches, so a mean over clips would be too low).
    auto probe = Policy::create(model, d, "bake");
    if (!probe) return probe.error();
    control::ControlWorkspace ws(*probe);
    double fastest = 0;
    for (const latent::LatentClipRange& c : md.clips) {
      double peak = 0;
      glm::vec3 prev(0.0f), cur(0.0f);
      for (int f = c.start; f < c.start + c.count; ++f) {
        float xf[latent::kMaxLatentDim];
        for (int i = 0; i < q; ++i) xf[i] = float(md.x[size_t(f * q + i)]);
        control::strike_joint_position(*probe, std::span<const float>(xf, size_t(q)), ws, &cur.x);
        if (f > c.start) peak = std::max(peak, double(glm::distance(cur, prev) * d.params.step_rate));
        prev = cur;
      }
      fastest = std::max(fastest, peak);
    }
    result.strike_peak_speed = fastest;
    d.strike_speed = o.strike_speed > 0 ? o.strike_speed
                                        : float(o.strike_speed_fraction * result.strike_peak_speed);
  }

  PolicyProgress pr;
  pr.refine_steps = o.refine_steps;
  auto report = [&](const char* phase) {
    pr.phase = phase;
    pr.elapsed_seconds = now() - t0;
    if (o.progress) o.progress(pr);
  };
  for (int step = 0; step <= o.refine_steps; ++step) {
    const double ts = now();
    RefineStat st;
    pr.refine_step = step;
    pr.samples = d.sample_count();
    auto bound = Policy::create(model, d, "bake");
    if (!bound) return bound.error();
    report("transitions");
    const Transitions t = precompute(*bound, threads);
    std::vector<float> next(d.values.size());
    int sw = 0;
    double res = 0;
    for (sw = 1; sw <= o.max_sweeps; ++sw) {
      res = sweep(t, d.params.discount, d.values, next, threads);
      d.values.swap(next);
      pr.sweep = sw;
      pr.residual = res;
      if (sw % 25 == 0) report("sweep");
      if (res < o.tolerance) break;
    }
    st.samples = d.sample_count();
    st.sweeps = std::min(sw, o.max_sweeps);
    st.residual = res;
    auto mean_value = [&](int from, int to) {
      double sum = 0;
      for (size_t i = size_t(from) * size_t(cells); i < size_t(to) * size_t(cells); ++i) sum += d.values[i];
      return to > from ? sum / (double(to - from) * cells) : 0.0;
    };
    st.example_value = mean_value(0, examples);
    if (step > 0) st.previous_added_value = mean_value(d.sample_count() - result.steps.back().added, d.sample_count());
    report("sweep");
    const int pose_degree = o.pose_degree >= 0 ? o.pose_degree : strike ? 0 : 8;
    if (step == 0 && pose_degree > 0) {
      // The pose-variance expansion, from the first value iteration's samples, before any
      // rollout: the refinement then runs the predictor the runtime will.
      // Its radius is sized on the candidates of every sample and of the states of one set of
      // rollouts (the runtime's branch and bound, these values), which stray farther from the
      // training frames than the samples do.
      auto solved = Policy::create(model, d, "bake");
      if (!solved) return solved.error();
      report("rollouts");
      std::vector<float> states = d.samples;
      const Visited sizing = rollouts(*solved, o, o.seed ^ 0x9e3779b97f4a7c15ull, threads);
      states.insert(states.end(), sizing.state.begin(), sizing.state.end());
      pr.phase = "expansion";
      PolicyBakeOptions fit = o;
      fit.pose_degree = pose_degree;
      auto fitted = fit_pose_expansion(*solved, fit, states, threads, result.expansion, [&](int k, int all) {
        pr.anchors_done = k;
        pr.anchors = all;
        report("expansion");
      });
      if (!fitted) return fitted.error();
      d.pose_expansion = std::move(*fitted);
    }
    if (step < o.refine_steps) {
      auto solved = Policy::create(model, d, "bake");
      if (!solved) return solved.error();
      report("rollouts");
      const Visited v = rollouts(*solved, o, o.seed + uint64_t(step), threads);
      {
        double cand = 0, fell = 0;
        for (size_t r = 0; r < v.candidates.size(); ++r) {
          cand += v.candidates[r];
          fell += v.fallbacks[r];
        }
        st.pose_fallback_fraction = cand > 0 ? fell / cand : 0.0;
      }
      report("clustering");
      const int want = std::max(1, int(std::lround(o.new_samples * examples)));
      std::vector<float> centres =
          cluster(v, q, want, o, o.seed + 77 * uint64_t(step), threads, &st.mean_bellman_error);
      latent::LatentWorkspace lws(model);
      if (o.refine_max_variance > 0) {  // keep only centres near enough the data
        std::vector<float> kept;
        for (size_t c = 0; c < centres.size(); c += size_t(2 * q)) {
          const double var = latent::latent_pose_variance(model, std::span<const float>(&centres[c], size_t(q)), lws);
          if (var / result.mu_sigma <= o.refine_max_variance) kept.insert(kept.end(), &centres[c], &centres[c] + 2 * q);
        }
        centres.swap(kept);
      }
      const int added = int(centres.size()) / (2 * q);
      control::ControlWorkspace ws(*solved);
      std::vector<float> values(size_t(added) * size_t(cells));
      double speed = 0;
      for (int e = 0; e < examples; ++e) {
        double n2 = 0;
        for (int i = 0; i < q; ++i) n2 += double(d.samples[size_t(e * 2 * q + q + i)]) * d.samples[size_t(e * 2 * q + q + i)];
        speed += std::sqrt(n2) / examples;
      }
      for (int c = 0; c < added; ++c) {
        const float* s = &centres[size_t(c * 2 * q)];
        double n2 = 0;
        for (int i = 0; i < q; ++i) n2 += double(s[q + i]) * s[q + i];
        st.added_speed += std::sqrt(n2) / speed / added;
        st.added_variance += latent::latent_pose_variance(model, std::span<const float>(s, size_t(q)), lws) /
                             result.mu_sigma / added;
        for (int g = 0; g < cells; ++g) {
          float theta[2];
          cell_theta(d, g, theta);
          values[size_t(c * cells + g)] = control::estimate_value(
              *solved, std::span<const float>(s, size_t(q)), std::span<const float>(s + q, size_t(q)),
              std::span<const float>(theta, size_t(d.task_dims)), Predictor::kExact, ws);
        }
      }
      for (float v : values) st.added_estimate += double(v) / double(std::max<size_t>(1, values.size()));
      d.samples.insert(d.samples.end(), centres.begin(), centres.end());
      d.values.insert(d.values.end(), values.begin(), values.end());
      st.added = added;
    }
    st.seconds = now() - ts;
    result.steps.push_back(st);
  }
  pr.samples = d.sample_count();
  report("done");
  result.desc = std::move(d);
  result.seconds = now() - t0;
  return result;
}

}  // namespace anima::bake::policy
