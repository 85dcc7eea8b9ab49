// The constrained pose with the latent model's conditional mean (§6.2) against the plain clip-pose
// metric: pose jerk at constraint onset and release on the authored walk (hands on hips switched
// on at frame 20 and off at frame 45), and the prior's refusals.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "../../test_util.h"
#include "anima/constraints/latent_prior.h"
#include "anima/core/pack.h"
#include "anima/core/pose.h"
#include "anima/core/sections.h"

using namespace anima;
using namespace anima::constraints;

TEST_CASE("latent prior: the conditional mean smooths constraint onset and release (pose jerk)") {
  const auto dir = test::scratch_dir("constraints-latent");
  REQUIRE(test::run_bake("author humanoid -o " + (dir / "h.anpk").string(), dir).status == 0);
  REQUIRE(test::run_bake("embed " + (dir / "h.anpk").string() +
                             " --clips walk --latent-dim 3 --no-mirror --iterations 60 --quiet -o " +
                             (dir / "m.anpk").string(),
                         dir).status == 0);
  const auto hb = read_file_bytes((dir / "h.anpk").string()).value();
  const auto mb = read_file_bytes((dir / "m.anpk").string()).value();
  auto hp = Pack::open(hb);
  auto mp = Pack::open(mb);
  REQUIRE(hp.ok());
  REQUIRE(mp.ok());
  const Skeleton skeleton = read_skeleton(*hp).value();
  const ClipSet clips = read_clip_set(*hp).value();
  const latent::LatentModel model = latent::read_latent_model(*mp).value();
  const Clip* walk = nullptr;
  for (const Clip& c : clips.clips) {
    if (c.name() == "walk") walk = &c;
  }
  REQUIRE(walk);
  REQUIRE(model.frame_count() == walk->frame_count());
  const int n = skeleton.joint_count();

  // Wrong skeleton: refused.
  const Skeleton two = Skeleton::create({"a", "b"}, {-1, 0}, {Transform{}, Transform{}}).value();
  CHECK_FALSE(LatentPrior::create(model, two).ok());

  const int onset = 20, release = 45, hips = skeleton.find("Hips");
  const auto run = [&](bool conditional, std::vector<std::vector<glm::vec3>>& out) {
    auto solver = PoseSolver::create(skeleton).value();
    auto prior = LatentPrior::create(model, skeleton).value();
    std::vector<Constraint> cs(2);
    for (int side = 0; side < 2; ++side) {
      cs[side].kind = ConstraintKind::kPosition;
      cs[side].joint = skeleton.find(side == 0 ? "LeftHand" : "RightHand");
      cs[side].local = true;
    }
    std::vector<Transform> pose(n), previous(n), m(n);
    std::vector<float> x(model.latent_dim()), xp(model.latent_dim());
    for (int f = 0; f < walk->frame_count(); ++f) {
      std::copy(walk->frame(f).begin(), walk->frame(f).end(), pose.begin());
      for (int k = 0; k < model.latent_dim(); ++k) {
        x[k] = float(model.latent_point(f)[k]);
        xp[k] = float(model.latent_point(std::max(f - 1, 0))[k]);
      }
      if (conditional && f > 0) REQUIRE(prior.conditional(x, xp, previous, pose, solver) > 0.0);
      fk_transforms(skeleton, pose, m);
      const bool on = f >= onset && f < release;
      for (int side = 0; side < 2; ++side) {
        cs[side].enabled = on;
        cs[side].target = m[hips].translation + glm::vec3(side == 0 ? 0.2f : -0.2f, 0.05f, 0.03f);
      }
      REQUIRE(solver.solve({}, pose, cs));
      previous = pose;
      fk_transforms(skeleton, pose, m);
      out.emplace_back();
      for (const Transform& t : m) out.back().push_back(t.translation);
    }
  };
  // Largest |third difference| x rate³ of any joint in frames [from, to).
  const auto jerk = [&](const std::vector<std::vector<glm::vec3>>& p, int from, int to) {
    float worst = 0.0f;
    const float r = walk->sample_rate();
    for (int f = std::max(from, 3); f < to; ++f) {
      for (int j = 0; j < n; ++j) {
        const glm::vec3 d = p[f][j] - 3.0f * p[f - 1][j] + 3.0f * p[f - 2][j] - p[f - 3][j];
        worst = std::max(worst, glm::length(d) * r * r * r);
      }
    }
    return worst;
  };
  std::vector<std::vector<glm::vec3>> plain, cond;
  run(false, plain);
  run(true, cond);
  const float plain_on = jerk(plain, onset, onset + 4), plain_off = jerk(plain, release, release + 4);
  const float cond_on = jerk(cond, onset, onset + 4), cond_off = jerk(cond, release, release + 4);
  const float plain_mid = jerk(plain, onset + 8, release - 4), cond_mid = jerk(cond, onset + 8, release - 4);
  MESSAGE("pose jerk (m/s^3, max joint) onset: clip metric " << plain_on << ", conditional mean " << cond_on
          << "; release: clip metric " << plain_off << ", conditional mean " << cond_off
          << "; held: " << plain_mid << " / " << cond_mid);
  // The conditional mean eases both switches: its jerk at onset and release is lower.
  CHECK(cond_off < plain_off);
  CHECK(cond_on < plain_on);
}
