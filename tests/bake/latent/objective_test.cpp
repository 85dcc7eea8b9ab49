// Gradient checks: every term of the latent objective against central finite differences.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "anima/bake/latent/objective.h"

using namespace anima::bake::latent;

namespace {

// Portable normal deviates (Box-Muller over mt19937_64) so the problems are the same everywhere.
struct Rng {
  std::mt19937_64 g;
  explicit Rng(uint64_t seed) : g(seed) {}
  double uniform() { return (static_cast<double>(g() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double normal() {
    return std::sqrt(-2.0 * std::log(uniform())) * std::cos(6.283185307179586 * uniform());
  }
};

ObjectiveData make_problem(Rng& rng, std::vector<int> counts, int pose_dim, int velocity_dim) {
  ObjectiveData d;
  for (int c : counts) {
    d.segments.push_back({d.frame_count, c});
    d.frame_count += c;
  }
  d.pose_dim = pose_dim;
  d.velocity_dim = velocity_dim;
  for (int i = 0; i < d.frame_count * pose_dim; ++i) d.pose.push_back(rng.normal());
  for (int i = 0; i < d.velocity_rows() * velocity_dim; ++i) d.velocity.push_back(rng.normal());
  return d;
}

std::vector<double> random_params(Rng& rng, const ParameterLayout& L, double x_scale) {
  std::vector<double> p(static_cast<size_t>(L.size));
  for (int i = 0; i < L.frame_count * L.latent_dim; ++i) p[i] = x_scale * rng.normal();
  // Hyperparameters of moderate size: logs within about ±0.7 of a sensible point.
  const double alpha[3] = {1.0, 1.0 / (x_scale * x_scale), 10.0};
  for (int i = 0; i < 3; ++i) p[L.alpha_offset + i] = std::log(alpha[i]) + 0.3 * rng.normal();
  const double beta[4] = {1.0 / (x_scale * x_scale), 0.5 / (x_scale * x_scale),
                          1.0 / (x_scale * x_scale), 10.0};
  for (int i = 0; i < 4; ++i) p[L.beta_offset + i] = std::log(beta[i]) + 0.3 * rng.normal();
  for (int i = 0; i < L.pose_dim + L.velocity_dim; ++i) p[L.w_offset + i] = 0.3 * rng.normal();
  return p;
}

// Largest relative disagreement between the analytic gradient and central differences. The
// denominator has a floor of 1e-3 of the largest component so entries that are zero in exact
// arithmetic do not divide by rounding noise.
double gradient_error(const Objective& f, std::vector<double> p, unsigned terms, double h) {
  std::vector<double> g(p.size());
  const double v0 = f.evaluate(p, g, terms);
  REQUIRE(std::isfinite(v0));
  double gmax = 0.0;
  for (double v : g) gmax = std::max(gmax, std::abs(v));
  double worst = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const double x = p[i];
    p[i] = x + h;
    const double fp = f.evaluate(p, {}, terms);
    p[i] = x - h;
    const double fm = f.evaluate(p, {}, terms);
    p[i] = x;
    REQUIRE(std::isfinite(fp));
    REQUIRE(std::isfinite(fm));
    const double fd = (fp - fm) / (2.0 * h);
    const double denom = std::max({std::abs(fd), std::abs(g[i]), 1e-3 * gmax, 1e-12});
    worst = std::max(worst, std::abs(fd - g[i]) / denom);
  }
  return worst;
}

struct Case {
  const char* name;
  unsigned terms;
};
const Case kCases[] = {
    {"pose GP", kTermPose},
    {"velocity GP", kTermVelocity},
    {"dynamics", kTermDynamics},
    {"connectivity", kTermConnectivity},
    {"hyper prior", kTermHyperPrior},
    {"all terms", kTermAll},
};

}  // namespace

TEST_CASE("each objective term's gradient matches central differences to 1e-5 relative") {
  for (uint64_t seed : {1u, 2u, 3u}) {
    Rng rng(seed);
    ObjectiveOptions o;
    o.latent_dim = 3;
    auto f = Objective::create(make_problem(rng, {5, 4, 6}, 6, 4), o);
    REQUIRE(f.ok());
    const auto p = random_params(rng, f->layout(), 0.8);
    for (const Case& c : kCases) {
      CAPTURE(seed);
      CAPTURE(std::string(c.name));
      CHECK(gradient_error(*f, p, c.terms, 1e-4) < 1e-5);
    }
  }
}

TEST_CASE("connectivity gradient holds for slow diffusion, other powers and neighbour bonus") {
  // β = 1000 leaves K_d nearly rank one on a small problem; β = 0.5 exercises every Q_ij.
  struct Variant {
    double beta, power, bonus;
  };
  for (const Variant v : {Variant{0.5, 4.0, 1.0}, Variant{3.0, 3.0, 1.0}, Variant{20.0, 4.0, 5.0},
                          Variant{1000.0, 2.0, 2.0}}) {
    Rng rng(7);
    ObjectiveOptions o;
    o.latent_dim = 2;
    o.diffusion_rate = v.beta;
    o.connectivity_power = v.power;
    o.neighbor_bonus = v.bonus;
    o.connectivity_weight = 0.7;
    auto f = Objective::create(make_problem(rng, {6, 7}, 3, 2), o);
    REQUIRE(f.ok());
    const auto p = random_params(rng, f->layout(), 1.0);
    CAPTURE(v.beta);
    CAPTURE(v.power);
    CHECK(gradient_error(*f, p, kTermConnectivity, 1e-4) < 1e-5);
  }
}

TEST_CASE("threaded objective (N >= 64): connectivity and total gradients match central differences") {
  // With threads = 2 and at least 64 frames, evaluate() runs the connectivity term on a second
  // thread beside the GP terms (bake/latent/src/objective.cpp); smaller problems never take that
  // path. 70 frames in three segments; the one-thread evaluation must agree bit for bit.
  for (const double beta : {1000.0, 2.0}) {
    CAPTURE(beta);
    Rng rng(21);
    ObjectiveOptions o;
    o.latent_dim = 2;
    o.threads = 2;
    o.diffusion_rate = beta;
    o.connectivity_weight = 0.7;
    auto f = Objective::create(make_problem(rng, {30, 24, 16}, 3, 2), o);
    REQUIRE(f.ok());
    REQUIRE(f->layout().frame_count >= 64);
    const auto p = random_params(rng, f->layout(), 0.6);
    // Steps and tolerances from the measured error curves (the central-difference error falls
    // as h² until rounding takes over): connectivity alone ~1.5e-6 at h = 1e-5 (β = 1000) and
    // ~4e-5 at h = 1e-4 (β = 2, rounding below that); all terms ~6e-6 and ~2.4e-5 at h = 1e-5,
    // larger than each term's because components of the sum cancel. A wrong term is off by O(1).
    CHECK(gradient_error(*f, p, kTermConnectivity, beta > 100.0 ? 1e-5 : 1e-4) <
          (beta > 100.0 ? 1e-5 : 1e-4));
    CHECK(gradient_error(*f, p, kTermAll, 1e-5) < 1e-4);

    ObjectiveOptions o1 = o;
    o1.threads = 1;
    Rng rng1(21);
    auto f1 = Objective::create(make_problem(rng1, {30, 24, 16}, 3, 2), o1);
    REQUIRE(f1.ok());
    std::vector<double> g2(p.size()), g1(p.size());
    TermValues t2, t1;
    const double v2 = f->evaluate(p, g2, kTermAll, &t2);
    const double v1 = f1->evaluate(p, g1, kTermAll, &t1);
    CHECK(std::isfinite(v2));
    CHECK(v2 == v1);
    CHECK(t2.connectivity == t1.connectivity);
    CHECK(t2.connectivity != 0.0);  // the term was evaluated, not skipped
    CHECK(g2 == g1);
  }
}

TEST_CASE("partial eigensystem: the connectivity gradient agrees with all eigenpairs") {
  // ObjectiveOptions::partial_eigensystem takes only the eigenpairs near the top of the spectrum
  // and expands the rest in Chebyshev polynomials of the tridiagonal form. At β = 1000 on 180
  // frames few eigenpairs are significant, so that path is taken: its results differ from the
  // all-eigenpairs path in rounding only (not bit for bit, which shows the path was taken).
  Rng rng(5);
  ObjectiveOptions o;
  o.latent_dim = 3;
  o.connectivity_weight = 0.7;
  auto f = Objective::create(make_problem(rng, {70, 60, 50}, 3, 3), o);
  REQUIRE(f.ok());
  ObjectiveOptions all = o;
  all.partial_eigensystem = false;
  Rng rng1(5);
  auto f1 = Objective::create(make_problem(rng1, {70, 60, 50}, 3, 3), all);
  REQUIRE(f1.ok());
  const auto p = random_params(rng, f->layout(), 0.6);
  std::vector<double> g(p.size()), g1(p.size());
  const double v = f->evaluate(p, g, kTermConnectivity);
  const double v1 = f1->evaluate(p, g1, kTermConnectivity);
  REQUIRE(std::isfinite(v));
  CHECK(v == doctest::Approx(v1).epsilon(1e-10));
  double largest = 0.0, diff = 0.0;
  for (size_t i = 0; i < g.size(); ++i) {
    largest = std::max(largest, std::abs(g1[i]));
    diff = std::max(diff, std::abs(g[i] - g1[i]));
  }
  CHECK(largest > 0.0);
  CHECK(diff <= 1e-9 * largest);
  CHECK(g != g1);
  CHECK(gradient_error(*f, p, kTermConnectivity, 1e-5) < 1e-5);
}

TEST_CASE("dynamics gradient holds for the velocity-input variant and short segments") {
  Rng rng(11);
  ObjectiveOptions o;
  o.latent_dim = 2;
  o.dynamics_input = DynamicsInput::kPreviousVelocity;
  o.first_frames_variance = 0.3;
  auto f = Objective::create(make_problem(rng, {1, 2, 3, 6}, 3, 2), o);
  REQUIRE(f.ok());
  const auto p = random_params(rng, f->layout(), 0.5);
  CHECK(gradient_error(*f, p, kTermDynamics, 1e-4) < 1e-5);
  CHECK(gradient_error(*f, p, kTermAll, 1e-4) < 1e-5);
}

TEST_CASE("terms sum to the total and disabled terms contribute nothing") {
  Rng rng(5);
  ObjectiveOptions o;
  o.latent_dim = 2;
  auto f = Objective::create(make_problem(rng, {6, 6}, 4, 3), o);
  REQUIRE(f.ok());
  const auto p = random_params(rng, f->layout(), 0.7);
  TermValues tv;
  const double total = f->evaluate(p, {}, kTermAll, &tv);
  CHECK(total == doctest::Approx(tv.total()));
  double sum = 0.0;
  for (const Case& c : kCases) {
    if (c.terms != kTermAll) sum += f->evaluate(p, {}, c.terms);
  }
  CHECK(sum == doctest::Approx(total).epsilon(1e-12));
  CHECK(tv.connectivity < 0.0);  // ln K_d < 0 for every entry of a stochastic kernel

  o.connectivity_weight = 0.0;
  o.velocity_term = false;
  o.dynamics_term = false;
  auto g = Objective::create(f->data(), o);
  REQUIRE(g.ok());
  TermValues tv2;
  g->evaluate(p, {}, kTermAll, &tv2);
  CHECK(tv2.connectivity == 0.0);
  CHECK(tv2.velocity == 0.0);
  CHECK(tv2.dynamics == 0.0);
  CHECK(tv2.pose == doctest::Approx(tv.pose));
}

TEST_CASE("objective rejects malformed data and options with a message") {
  Rng rng(3);
  ObjectiveData d = make_problem(rng, {4, 4}, 3, 2);
  ObjectiveOptions o;
  {
    ObjectiveData bad = d;
    bad.pose.pop_back();
    auto f = Objective::create(bad, o);
    REQUIRE_FALSE(f.ok());
    CHECK(f.error().message.find("pose has") != std::string::npos);
  }
  {
    ObjectiveData bad = d;
    bad.segments[1].start = 3;
    CHECK_FALSE(Objective::create(bad, o).ok());
  }
  {
    ObjectiveData bad = d;
    bad.velocity[0] = std::nan("");
    CHECK_FALSE(Objective::create(bad, o).ok());
  }
  {
    ObjectiveOptions bo;
    bo.latent_dim = 0;
    CHECK_FALSE(Objective::create(d, bo).ok());
    bo = {};
    bo.diffusion_rate = -1.0;
    CHECK_FALSE(Objective::create(d, bo).ok());
  }
  auto f = Objective::create(d, o);
  REQUIRE(f.ok());
  std::vector<double> wrong(3, 0.0);
  CHECK(std::isinf(f->evaluate(wrong, {})));
}

TEST_CASE("connectivity statistics separate well-connected from far-apart segments") {
  // Two segments on interleaved circles vs the same circles pushed far apart.
  ObjectiveData d;
  d.pose_dim = 1;
  d.segments = {{0, 20}, {20, 20}};
  d.frame_count = 40;
  d.pose.assign(40, 0.0);
  ObjectiveOptions o;
  o.latent_dim = 2;
  o.velocity_term = false;
  auto f = Objective::create(d, o);
  REQUIRE(f.ok());
  auto make = [&](double offset) {
    std::vector<double> p(static_cast<size_t>(f->layout().size), 0.0);
    for (int t = 0; t < 40; ++t) {
      const double a = 6.283185307179586 * (t % 20 + (t >= 20 ? 0.5 : 0.0)) / 20.0;
      p[2 * t] = std::cos(a) + (t >= 20 ? offset : 0.0);
      p[2 * t + 1] = std::sin(a);
    }
    return p;
  };
  const ConnectivityStats near = f->connectivity_stats(make(0.0));
  const ConnectivityStats far = f->connectivity_stats(make(20.0));
  CHECK(near.mean == doctest::Approx(1.0 / 40.0).epsilon(0.05));  // rows of K_d sum to ~1
  CHECK(near.mean_between_segments > 100.0 * far.mean_between_segments);
  CHECK(far.mean_temporal_neighbors > far.mean_between_segments);
  CHECK(near.softmin > far.softmin);
  CHECK(near.min <= near.softmin);
  // Geometry: interleaved circles are half a step apart and every frame's nearest frame (outside
  // its own ±3) is on the other circle; pushed 20 radii apart, ~57 steps and none.
  const double step = 2.0 * std::sin(3.141592653589793 / 20.0);
  CHECK(near.cross_nearest_fraction == doctest::Approx(1.0));
  CHECK(near.cross_gap_min == doctest::Approx(2.0 * std::sin(3.141592653589793 / 40.0) / step));
  CHECK(near.cross_gap_mean == doctest::Approx(near.cross_gap_min));
  CHECK(far.cross_nearest_fraction == 0.0);
  CHECK(far.cross_gap_min == doctest::Approx((20.0 - 2.0) / step).epsilon(0.01));
  CHECK(far.cross_gap_mean > far.cross_gap_min);
  // Constant poses: no pose steps, so no pose gap.
  CHECK(near.pose_cross_gap_min == 0.0);
}
