// The constrained pose solver (Eq. 8) on the authored humanoid: every kind meets its target,
// bone lengths hold, inequalities only act when violated, bad input is refused, no allocation.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "../../alloc_counter.h"
#include "../../test_util.h"
#include "anima/character/frame.h"
#include "anima/constraints/latent_prior.h"
#include "anima/constraints/pose_solver.h"
#include "anima/core/pack.h"
#include "anima/core/pose.h"
#include "anima/core/sections.h"

using namespace anima;
using namespace anima::constraints;

namespace {

struct Humanoid {
  Skeleton skeleton;
  std::vector<Clip> clips;
};
const Humanoid& humanoid() {
  static Humanoid h = [] {
    const auto dir = test::scratch_dir("constraints-solver-humanoid");
    REQUIRE(test::run_bake("author humanoid -o " + (dir / "h.anpk").string(), dir).status == 0);
    const auto bytes = read_file_bytes((dir / "h.anpk").string()).value();
    auto pack = Pack::open(bytes);
    REQUIRE(pack.ok());
    Humanoid out{read_skeleton(*pack).value(), read_clip_set(*pack).value().clips};
    return out;
  }();
  return h;
}

std::vector<Transform> walk_pose(float t) {
  const Humanoid& h = humanoid();
  const Clip* walk = nullptr;
  for (const Clip& c : h.clips) {
    if (c.name() == "walk") walk = &c;
  }
  REQUIRE(walk);
  std::vector<Transform> pose(h.skeleton.joint_count());
  clip_sample(*walk, t, pose);
  return pose;
}

std::vector<Transform> model_of(const std::vector<Transform>& pose) {
  std::vector<Transform> m(pose.size());
  fk_transforms(humanoid().skeleton, pose, m);
  return m;
}

int joint(const char* name) { return humanoid().skeleton.find(name); }

void check_bones(const std::vector<Transform>& a, const std::vector<Transform>& b) {
  const auto parents = humanoid().skeleton.parents();
  for (size_t j = 1; j < a.size(); ++j) {
    const float la = glm::length(a[j].translation - a[parents[j]].translation);
    const float lb = glm::length(b[j].translation - b[parents[j]].translation);
    CHECK(la == doctest::Approx(lb).epsilon(1e-4));
  }
}

}  // namespace

TEST_CASE("pose solver: position and aim targets are met within 1 mm / 1 mrad; bones keep their lengths") {
  const Skeleton& s = humanoid().skeleton;
  auto solver = PoseSolver::create(s).value();
  const auto mu = walk_pose(0.3f);
  const auto m0 = model_of(mu);
  std::vector<Constraint> cs(2);
  // Left hand to the left hip's side (hands on hips), right forearm pointing forward-up.
  cs[0].kind = ConstraintKind::kPosition;
  cs[0].joint = joint("LeftHand");
  cs[0].local = true;
  cs[0].target = m0[joint("Hips")].translation + glm::vec3(0.2f, 0.05f, 0.0f);
  cs[1].kind = ConstraintKind::kAim;
  cs[1].joint = joint("RightLowerArm");
  cs[1].offset = {-1.0f, 0.0f, 0.0f};  // the right arm's bones run along -X
  cs[1].local = true;
  cs[1].target = m0[joint("RightShoulder")].translation + glm::vec3(-0.3f, 0.4f, 1.5f);
  std::vector<Transform> pose = mu;
  REQUIRE(solver.solve({}, pose, cs));
  CHECK(solver.reached());
  const auto m1 = model_of(pose);
  CHECK(glm::length(m1[cs[0].joint].translation - cs[0].target) < 1e-3f);
  const glm::vec3 axis = glm::normalize(m1[cs[1].joint].rotation * cs[1].offset);
  const glm::vec3 dir = glm::normalize(cs[1].target - m1[cs[1].joint].translation);
  CHECK(std::acos(std::min(1.0f, glm::dot(axis, dir))) < 1e-3f);
  check_bones(m0, m1);
  // The legs, far from both constraints, move little (the metric puts the change in the arms and
  // spine; the hips turn a little).
  CHECK(glm::length(m1[joint("LeftFoot")].translation - m0[joint("LeftFoot")].translation) < 0.03f);

  // Half weight: the hand goes halfway.
  cs[0].weight = 0.5f;
  cs[1].enabled = false;
  pose = mu;
  REQUIRE(solver.solve({}, pose, cs));
  const glm::vec3 half = 0.5f * (m0[cs[0].joint].translation + cs[0].target);
  CHECK(glm::length(model_of(pose)[cs[0].joint].translation - half) < 1e-3f);
}

TEST_CASE("pose solver: aim targets up to 3 rad away converge (adaptive iterations)") {
  const Skeleton& s = humanoid().skeleton;
  const auto mu = walk_pose(0.3f);
  const auto m0 = model_of(mu);
  const int forearm = joint("RightLowerArm");
  const glm::vec3 a0 = glm::normalize(m0[forearm].rotation * glm::vec3(-1.0f, 0.0f, 0.0f));
  // Perpendiculars of the forearm axis to turn it about.
  const glm::vec3 u = glm::normalize(glm::cross(a0, glm::vec3(0.0f, 1.0f, 0.0f)));
  const glm::vec3 v = glm::cross(a0, u);
  for (int fixed = 0; fixed < 2; ++fixed) {
    SolverParams params;
    if (fixed) params.max_iterations = params.iterations;  // the old fixed count
    auto solver = PoseSolver::create(s, params).value();
    int reached = 0, total = 0, most = 0;
    float worst = 0.0f;
    for (float angle : {1.0f, 1.5f, 2.0f, 2.5f, 3.0f}) {
      for (int k = 0; k < 16; ++k) {
        // Near targets: the direction moves with the elbow. 3 rad from the forearm at 0.45 m is
        // about the shoulder itself, where the forearm cannot point: finite best effort only.
        const float distance = k < 8 ? 1.5f : 0.45f;
        const bool degenerate = distance < 1.0f && angle > 2.75f;
        const float phi = 0.785398f * float(k);
        const glm::vec3 axis = std::cos(phi) * u + std::sin(phi) * v;
        const glm::vec3 dir = glm::angleAxis(angle, axis) * a0;
        std::vector<Constraint> cs(1);
        cs[0].kind = ConstraintKind::kAim;
        cs[0].joint = forearm;
        cs[0].offset = {-1.0f, 0.0f, 0.0f};
        cs[0].local = true;
        cs[0].target = m0[forearm].translation + distance * dir;
        std::vector<Transform> pose = mu;
        REQUIRE(solver.solve({}, pose, cs));
        const auto m1 = model_of(pose);
        const glm::vec3 got = glm::normalize(m1[forearm].rotation * cs[0].offset);
        const glm::vec3 want = glm::normalize(cs[0].target - m1[forearm].translation);
        const float miss = std::acos(std::clamp(glm::dot(got, want), -1.0f, 1.0f));
        CHECK(std::isfinite(miss));
        check_bones(m0, m1);
        if (degenerate) continue;
        worst = std::max(worst, miss);
        reached += solver.reached();
        ++total;
        most = std::max(most, solver.iterations_used());
      }
    }
 MESSAGE(std::string(fixed ? "fixed 6 iterations" : "adaptive") << ": " << reached << " of " << total
            << " aim targets 1-3 rad from the forearm (0.45 and 1.5 m away) reached, worst miss " << worst << " rad, most iterations " << most);
    if (!fixed) {
      CHECK(reached == total);
      CHECK(worst < 2e-3f);  // 1 mrad tolerance; acos of a float dot resolves about 0.5 mrad here
      CHECK(most <= 16);
    }
  }
}

TEST_CASE("pose solver: world targets use the root; a foot lock pins where it started") {
  const Skeleton& s = humanoid().skeleton;
  auto solver = PoseSolver::create(s).value();
  std::vector<Constraint> cs(1);
  cs[0].kind = ConstraintKind::kFootLock;
  cs[0].joint = joint("LeftFoot");
  RootState root{{1.0f, 2.0f}, 0.7f};
  glm::vec3 anchor{};
  for (int f = 0; f < 10; ++f) {
    std::vector<Transform> pose = walk_pose(0.1f + 0.01f * f);  // the foot slides in μ
    root.position.y += 0.005f;
    REQUIRE(solver.solve(root, pose, cs));
    const glm::vec3 p = quat_from_yaw(root.yaw) * model_of(pose)[cs[0].joint].translation +
                        glm::vec3(root.position.x, 0.0f, root.position.y);
    if (f == 0) anchor = p;
    CHECK(glm::length(p - anchor) < 1e-3f);
    CHECK(solver.reached());
  }
}

TEST_CASE("pose solver: non-penetration only acts on contact and pushes the limb out") {
  const Skeleton& s = humanoid().skeleton;
  auto solver = PoseSolver::create(s).value();
  const auto mu = walk_pose(0.5f);
  const auto m0 = model_of(mu);
  const int arm = joint("LeftLowerArm"), hand = joint("LeftHand");
  std::vector<Constraint> cs(1);
  cs[0].kind = ConstraintKind::kNonPenetration;
  cs[0].joint = arm;
  cs[0].child = hand;
  cs[0].samples = 4;
  cs[0].radius = 0.04f;
  cs[0].local = true;
  cs[0].shape.kind = ShapeKind::kCylinder;
  SUBCASE("far away: nothing changes") {
    cs[0].shape.a = {5.0f, 0.0f, 5.0f};
    cs[0].shape.b = {5.0f, 2.0f, 5.0f};
    cs[0].shape.radius = 0.15f;
    std::vector<Transform> pose = mu;
    REQUIRE(solver.solve({}, pose, cs));
    CHECK(solver.active_rows() == 0);
    for (size_t j = 0; j < pose.size(); ++j) {
      CHECK(quat_angle_between(pose[j].rotation, mu[j].rotation) < 1e-5f);
    }
  }
  SUBCASE("a punch into a pole: the fist and forearm end outside it") {
    // A vertical pole (radius 10 cm) whose axis lies 5 cm beyond the hand along the forearm: the
    // hand (radius 4 cm) is 9 cm deep.
    const glm::vec3 along = glm::normalize(m0[hand].translation - m0[arm].translation);
    const glm::vec3 axis_at = m0[hand].translation + 0.05f * glm::normalize(glm::vec3(along.x, 0.0f, along.z));
    cs[0].shape.a = axis_at - glm::vec3(0.0f, 1.0f, 0.0f);
    cs[0].shape.b = axis_at + glm::vec3(0.0f, 1.0f, 0.0f);
    cs[0].shape.radius = 0.10f;
    std::vector<Transform> pose = mu;
    REQUIRE(solver.solve({}, pose, cs));
    CHECK(solver.reached());
    const auto m1 = model_of(pose);
    for (int k = 0; k <= 8; ++k) {
      const glm::vec3 q = m1[arm].translation + (k / 8.0f) * (m1[hand].translation - m1[arm].translation);
      const glm::vec2 radial(q.x - axis_at.x, q.z - axis_at.z);
      CHECK(glm::length(radial) > 0.10f + 0.04f - 2e-3f);
    }
    check_bones(m0, m1);
  }
  SUBCASE("a floor plane under the hand") {
    cs[0].shape.kind = ShapeKind::kPlane;
    cs[0].shape.a = m0[hand].translation + glm::vec3(0.0f, 0.1f, 0.0f);
    cs[0].shape.b = {0.0f, 1.0f, 0.0f};
    std::vector<Transform> pose = mu;
    REQUIRE(solver.solve({}, pose, cs));
    CHECK(solver.reached());
    CHECK(model_of(pose)[hand].translation.y >= cs[0].shape.a.y + 0.04f - 1e-3f);
  }
}

TEST_CASE("pose solver: joint limits hold a knee inside its hinge range") {
  const Skeleton& s = humanoid().skeleton;
  auto solver = PoseSolver::create(s).value();
  std::vector<Transform> mu = walk_pose(0.0f);
  const int knee = joint("LeftLowerLeg");
  mu[knee].rotation = glm::angleAxis(-0.5f, glm::vec3(1.0f, 0.0f, 0.0f));  // bent backwards
  std::vector<Constraint> cs(1);
  cs[0].kind = ConstraintKind::kJointLimit;
  cs[0].joint = knee;
  cs[0].axis = {1.0f, 0.0f, 0.0f};
  cs[0].min_angle = 0.0f;
  cs[0].max_angle = 2.5f;
  std::vector<Transform> pose = mu;
  REQUIRE(solver.solve({}, pose, cs));
  CHECK(solver.reached());
  const glm::quat d = glm::conjugate(s.rest_pose()[knee].rotation) * pose[knee].rotation;
  const float twist = 2.0f * std::atan2(d.x, d.w);
  CHECK(twist > -2e-3f);
  CHECK(twist < 0.1f);
}

TEST_CASE("pose solver: unreachable and bad input; four constraints allocation-free and deterministic") {
  const Skeleton& s = humanoid().skeleton;
  auto solver = PoseSolver::create(s).value();
  const auto mu = walk_pose(0.2f);
  std::vector<Constraint> cs(4);
  cs[0].kind = ConstraintKind::kPosition;
  cs[0].joint = joint("LeftHand");
  cs[0].local = true;
  cs[0].target = {10.0f, 1.0f, 0.0f};  // 9 m out of reach
  std::vector<Transform> pose = mu;
  REQUIRE(solver.solve({}, pose, std::span<Constraint>(cs).first(1)));
  CHECK_FALSE(solver.reached());
  CHECK(pose_is_finite(pose));

  cs[0].target = {NAN, 0.0f, 0.0f};
  pose = mu;
  CHECK_FALSE(solver.solve({}, pose, std::span<Constraint>(cs).first(1)));
  CHECK(std::memcmp(pose.data(), mu.data(), sizeof(Transform) * mu.size()) == 0);
  cs[0].target = {0.3f, 1.0f, 0.2f};
  cs[0].joint = 99;
  CHECK_FALSE(solver.solve({}, pose, std::span<Constraint>(cs).first(1)));
  cs[0].joint = joint("LeftHand");
  CHECK_FALSE(solver.solve({}, std::span<Transform>(pose).first(5), std::span<Constraint>(cs).first(1)));

  // Hands on hips, both feet locked (Fig. 8c).
  const auto m0 = model_of(mu);
  cs[0].target = m0[joint("Hips")].translation + glm::vec3(0.2f, 0.05f, 0.0f);
  cs[1] = cs[0];
  cs[1].joint = joint("RightHand");
  cs[1].target = m0[joint("Hips")].translation + glm::vec3(-0.2f, 0.05f, 0.0f);
  cs[2].kind = ConstraintKind::kFootLock;
  cs[2].joint = joint("LeftFoot");
  cs[3].kind = ConstraintKind::kFootLock;
  cs[3].joint = joint("RightFoot");
  std::vector<Transform> first = mu;
  REQUIRE(solver.solve({}, first, cs));
  CHECK(solver.reached());
  solver.reset();
  const long before = test::allocation_count();
  pose = mu;
  const bool ok = solver.solve({}, pose, cs);
  const long after = test::allocation_count();
  CHECK(ok);
  CHECK(test::allocation_counter_works());
  CHECK(after == before);
  CHECK(std::memcmp(pose.data(), first.data(), sizeof(Transform) * mu.size()) == 0);
}

namespace {

// punch_forward with a 15 cm cylinder 8 cm short of the right fist's full reach, as in the game's
// constraints mode: the forearm (3 samples, 4 cm radius) against it every frame.
struct CylinderPunch {
  const Clip* punch = nullptr;
  int arm = -1, hand = -1;
  std::vector<Constraint> cs = std::vector<Constraint>(1);
  CylinderPunch() {
    for (const Clip& c : humanoid().clips) {
      if (c.name() == "punch_forward") punch = &c;
    }
    REQUIRE(punch);
    arm = joint("RightLowerArm"), hand = joint("RightHand");
    glm::vec3 fist(0.0f, 0.0f, -1e9f);
    for (int f = 0; f < punch->frame_count(); ++f) {
      std::vector<Transform> pose(punch->frame(f).begin(), punch->frame(f).end());
      const glm::vec3 p = model_of(pose)[hand].translation;
      if (p.z > fist.z) fist = p;
    }
    cs[0].kind = ConstraintKind::kNonPenetration;
    cs[0].joint = arm;
    cs[0].child = hand;
    cs[0].samples = 3;
    cs[0].radius = 0.04f;
    cs[0].local = true;
    cs[0].shape.kind = ShapeKind::kCylinder;
    cs[0].shape.radius = 0.15f;
    cs[0].shape.a = glm::vec3(fist.x, 0.0f, fist.z + 0.15f - 0.08f);
    cs[0].shape.b = cs[0].shape.a + glm::vec3(0.0f, 2.0f, 0.0f);
  }
  // Deepest point of the forearm (11 samples) inside the cylinder, m.
  float depth(const std::vector<Transform>& pose) const {
    const auto m = model_of(pose);
    float worst = 0.0f;
    for (int k = 0; k <= 10; ++k) {
      const glm::vec3 q = m[arm].translation + (k / 10.0f) * (m[hand].translation - m[arm].translation);
      const float r = glm::length(glm::vec2(q.x - cs[0].shape.a.x, q.z - cs[0].shape.a.z));
      worst = std::max(worst, 0.15f + 0.04f - r);
    }
    return worst;
  }
};

}  // namespace

TEST_CASE("pose solver: the punching fist stays out of the cylinder (penetration depth with and without)") {
  CylinderPunch c;
  auto solver = PoseSolver::create(humanoid().skeleton).value();
  float without = 0.0f, with = 0.0f;
  int touching = 0;
  for (int f = 0; f < c.punch->frame_count(); ++f) {
    std::vector<Transform> pose(c.punch->frame(f).begin(), c.punch->frame(f).end());
    without = std::max(without, c.depth(pose));
    REQUIRE(solver.solve({}, pose, c.cs));
    with = std::max(with, c.depth(pose));
    touching += solver.active_rows() > 0;
  }
  MESSAGE("punch_forward into the cylinder: max penetration " << 100.0f * without << " cm without the constraint, "
          << 100.0f * with << " cm with it (" << touching << " of " << c.punch->frame_count() << " frames in contact)");
  CHECK(without > 0.07f);
  CHECK(with < 0.005f);  // under 5 mm between the samples
  CHECK(touching > 0);
}

TEST_CASE("pose solver: the punch on a strikes latent model's conditional mean stays out of the cylinder") {
  // A latent model of punch_forward (the strikes model's recipe, one clip): each frame μ is the
  // conditional mean at the training frame's latent point given the pose displayed last frame,
  // with the model's metric; the cylinder as above.
  CylinderPunch c;
  const Skeleton& s = humanoid().skeleton;
  const auto dir = test::scratch_dir("constraints-solver-strikes");
  REQUIRE(test::run_bake("author humanoid -o " + (dir / "h.anpk").string(), dir).status == 0);
  REQUIRE(test::run_bake("embed " + (dir / "h.anpk").string() +
                             " --clips punch_forward --latent-dim 3 --no-mirror --iterations 60 --quiet -o " +
                             (dir / "m.anpk").string(),
                         dir).status == 0);
  const auto mb = read_file_bytes((dir / "m.anpk").string()).value();
  auto mp = Pack::open(mb);
  REQUIRE(mp.ok());
  const latent::LatentModel model = latent::read_latent_model(*mp).value();
  REQUIRE(model.frame_count() == c.punch->frame_count());
  const int q = model.latent_dim();
  std::vector<float> x(static_cast<size_t>(q)), xp(static_cast<size_t>(q));
  float depth[2] = {0.0f, 0.0f}, after_contact[2] = {0.0f, 0.0f};
  for (int constrained = 0; constrained < 2; ++constrained) {
    auto solver = PoseSolver::create(s).value();
    auto prior = LatentPrior::create(model, s).value();
    std::vector<Transform> pose(static_cast<size_t>(s.joint_count())), previous(pose.size());
    int last_contact = -1;
    for (int f = 0; f < c.punch->frame_count(); ++f) {
      std::copy(c.punch->frame(f).begin(), c.punch->frame(f).end(), pose.begin());
      for (int k = 0; k < q; ++k) {
        x[size_t(k)] = float(model.latent_point(f)[k]);
        xp[size_t(k)] = float(model.latent_point(std::max(f - 1, 0))[k]);
      }
      if (f > 0) REQUIRE(prior.conditional(x, xp, previous, pose, solver) > 0.0);
      c.cs[0].enabled = constrained == 1;
      REQUIRE(solver.solve({}, pose, c.cs));
      if (solver.active_rows() > 0) last_contact = f;
      depth[constrained] = std::max(depth[constrained], c.depth(pose));
      // The displayed pose after the contact: how far the forearm still sits from the clip's.
      if (last_contact >= 0 && f > last_contact) {
        const auto a = model_of(pose), b = model_of(std::vector<Transform>(c.punch->frame(f).begin(), c.punch->frame(f).end()));
        after_contact[constrained] = std::max(after_contact[constrained], glm::length(a[c.hand].translation - b[c.hand].translation));
      }
      previous = pose;
    }
  }
  MESSAGE("punch_forward through its latent model's conditional mean: max penetration " << 100.0f * depth[0]
          << " cm without the constraint, " << 100.0f * depth[1] << " cm with it; fist off the clip after the contact "
          << 100.0f * after_contact[1] << " cm");
  CHECK(depth[0] > 0.05f);
  CHECK(depth[1] < 0.005f);
}
