// The solver's foot-lock, plane, capsule and joint-limit kinds on a controller's output: the
// default walk controller (build/packs/walk_policy.anpk, `anima-bake build content -o
// build/packs`) through the ConstraintStage at 60 Hz for 5 s, turning every 2 s, with one kind
// active on its output (the stage's cleanup off, so the kind does the work alone; the conditional
// mean of the controller's model on, as in the game). Each case also runs the controller
// without the constraint, to show that its output does break what the constraint holds (so the
// check can fail), and checks that the pose stays finite and keeps its bone lengths:
//   foot lock     the left toe pinned through three stances of the free walk, within 1 mm; its
//                 release step against the controller's own (min_gain 0.85; the paper's gain
//                 is reported)
//   plane         a tilted floor 6 cm up, under both feet (ankle to toe, 2 cm thick)
//   capsule       a post in the heading frame where the right hand swings (forearm, 3 cm thick),
//                 and four posts standing in the world where the free walk's hand passed
//   joint limit   both knees limited to 0.7 rad of bend (the controller bends them to 1.2)
// Without the default packs the cases are skipped (a failure under CI=true, like the render
// tests). docs/constraints.md has the measured numbers.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "../../test_util.h"
#include "policy_packs.h"
#include "anima/character/character.h"
#include "anima/constraints/constraint_stage.h"
#include "anima/control/controller.h"
#include "anima/control/policy.h"
#include "anima/core/pack.h"

namespace fs = std::filesystem;
using namespace anima;
using namespace anima::constraints;

namespace {

using Packs = test::PolicyPacks;

// The humanoid's legs (the walk policy's skeleton is the humanoid's).
const std::vector<FootLeg>& walk_legs(const Packs& s) {
  static const std::vector<FootLeg> legs = FootCleanup::find_legs(s.character->skeleton()).value();
  return legs;
}

#define REQUIRE_PACKS(s)                                                                              \
  const Packs* s = test::policy_packs("walk_policy.anpk");                                             \
  if (!s) ANIMA_SKIP("build/packs/walk_policy.anpk or humanoid.anpk is not baked (anima-bake build content -o build/packs)")

constexpr float kDt = 1.0f / 60.0f;
constexpr int kFrames = 300;

struct Frame {
  std::vector<glm::vec3> world, model;  // joint positions
  std::vector<Transform> local;
};
using Run = std::vector<Frame>;

// The walk controller for kFrames with the stage on its output; `edit` sets the stage's
// constraints before each frame (null: no constraint).
Run walk(const Packs& s, const std::function<void(ConstraintStage&, int)>& edit, float min_gain = 0.0f) {
  const Skeleton& sk = s.character->skeleton();
  auto controller = control::make_latent_controller(sk, *s.policy.policy).value();
  ConstraintStage stage = ConstraintStage::create(sk).value();
  REQUIRE(stage.set_controller(controller.get()).ok());
  stage.cleanup_on = false;
  stage.min_gain = min_gain;
  Character character(*s.character, std::move(controller));
  character.set_constraint(&stage);
  Run out;
  for (int f = 0; f < kFrames; ++f) {
    stage.set_count(0);
    if (edit) edit(stage, f);
    HeadingTask h;
    h.heading = 0.6f * std::floor(float(f) * kDt / 2.0f);
    REQUIRE(character.update(kDt, Task(h)).ok());
    Frame fr;
    const glm::mat4 world = character.world_matrix();
    for (const glm::mat4& m : character.model_matrices()) {
      fr.model.emplace_back(m[3]);
      fr.world.emplace_back(world * m[3]);
    }
    fr.local.assign(character.local_pose().begin(), character.local_pose().end());
    out.push_back(std::move(fr));
  }
  return out;
}

// Every frame finite, every bone as long as in the controller's own pose of that frame (the
// solver only turns joints and shifts the root).
void check_pose(const Packs& s, const Run& r, const Run& free) {
  const Skeleton& sk = s.character->skeleton();
  float worst = 0.0f;
  bool finite = true;
  for (size_t f = 0; f < r.size(); ++f) {
    for (int j = 0; j < sk.joint_count(); ++j) {
      const glm::vec3 p = r[f].world[size_t(j)];
      finite = finite && std::isfinite(p.x + p.y + p.z);
      const int parent = sk.parents()[size_t(j)];
      if (parent < 0) continue;
      const float want = glm::length(free[f].world[size_t(j)] - free[f].world[size_t(parent)]);
      worst = std::max(worst, std::fabs(glm::length(p - r[f].world[size_t(parent)]) - want));
    }
  }
  MESSAGE("largest bone length change " << 1000.0f * worst << " mm");
  CHECK(finite);
  CHECK(worst < 1e-4f);
}

// The deepest penetration of `samples` balls of `radius` along joint -> child into `shape`
// (world positions, or model ones for a local shape), over frames, and the frames it is > 1 mm.
struct Depth {
  float worst = 0.0f;
  int frames = 0;
};
Depth penetration(const Run& r, int joint, int child, int samples, float radius, const Shape& shape, bool local) {
  Depth d;
  for (const Frame& f : r) {
    const auto& p = local ? f.model : f.world;
    float deepest = 0.0f;
    for (int i = 0; i < samples; ++i) {
      const glm::vec3 q = p[size_t(joint)] + (float(i) / float(samples - 1)) * (p[size_t(child)] - p[size_t(joint)]);
      float phi;
      if (shape.kind == ShapeKind::kPlane) {
        phi = glm::dot(glm::normalize(shape.b), q - shape.a) - radius;
      } else {  // capsule
        const glm::vec3 ab = shape.b - shape.a;
        const float t = std::clamp(glm::dot(q - shape.a, ab) / glm::dot(ab, ab), 0.0f, 1.0f);
        phi = glm::length(q - (shape.a + t * ab)) - shape.radius - radius;
      }
      deepest = std::max(deepest, -phi);
    }
    d.worst = std::max(d.worst, deepest);
    d.frames += deepest > 1e-3f;
  }
  return d;
}

// A joint's twist about `axis` (joint frame) relative to its rest rotation, as the solver's
// hinge limit measures it.
float hinge(const Packs& s, const Frame& f, int joint, const glm::vec3& axis) {
  glm::quat d = glm::conjugate(s.character->skeleton().rest_pose()[size_t(joint)].rotation) * f.local[size_t(joint)].rotation;
  if (d.w < 0.0f) d = -d;
  return 2.0f * std::atan2(glm::dot(glm::vec3(d.x, d.y, d.z), axis), d.w);
}

}  // namespace

TEST_CASE("walk controller through the constraint stage: a foot lock holds the planted toe and releases without a pop") {
  REQUIRE_PACKS(s);
  const int toe = walk_legs(*s)[0].toe;
  REQUIRE(toe >= 0);
  const Run free = walk(*s, nullptr);
  // Stances of the free walk: the toe below 6 cm and slower than 0.5 m/s, 10 frames or more.
  std::vector<std::pair<int, int>> stances;
  for (int f = 1, start = -1; f < kFrames; ++f) {
    const bool planted = free[size_t(f)].world[size_t(toe)].y < 0.06f &&
                         glm::length(free[size_t(f)].world[size_t(toe)] - free[size_t(f - 1)].world[size_t(toe)]) < 0.5f * kDt;
    if (planted && start < 0) start = f;
    if (!planted && start >= 0) {
      if (f - start >= 10 && start > 20 && f < kFrames - 10) stances.emplace_back(start, f);
      start = -1;
    }
  }
  MESSAGE("free walk: " << stances.size() << " left-toe stances");
  REQUIRE(stances.size() >= 3);
  for (float min_gain : {0.0f, 0.85f}) {
    const Run held = walk(*s, [&](ConstraintStage& st, int f) {
      bool on = false;
      for (auto [a, b] : stances) on = on || (f >= a && f < b);
      Constraint& c = st.constraints()[0];
      c = Constraint{};
      c.kind = ConstraintKind::kFootLock;
      c.joint = toe;
      c.enabled = on;
      st.set_count(1);
    }, min_gain);
    // The release step: how far the toe moves on the first free frame, as a ratio to the
    // controller's own toe on that frame (worst stance), and the held deviation it had to shed.
    float drift = 0.0f, free_drift = 0.0f, ratio = 0.0f, step = 0.0f, free_step = 0.0f, shed = 0.0f;
    const auto toe_at = [&](const Run& r, int f) { return r[size_t(f)].world[size_t(toe)]; };
    for (auto [a, b] : stances) {
      for (int f = a; f < b; ++f) {
        drift = std::max(drift, glm::length(toe_at(held, f) - toe_at(held, a)));
        free_drift = std::max(free_drift, glm::length(toe_at(free, f) - toe_at(free, a)));
      }
      const float h = glm::length(toe_at(held, b) - toe_at(held, b - 1)), q = glm::length(toe_at(free, b) - toe_at(free, b - 1));
      if (h / q > ratio) ratio = h / q, step = h, free_step = q, shed = glm::length(toe_at(held, b - 1) - toe_at(free, b - 1));
    }
    MESSAGE("min_gain " << min_gain << ": toe drift while locked " << 1000.0f * drift << " mm (free "
            << 1000.0f * free_drift << " mm); worst release step " << 1000.0f * step << " mm against the controller's "
            << 1000.0f * free_step << " mm on that frame (ratio " << ratio << "), deviation held " << 1000.0f * shed << " mm");
    check_pose(*s, held, free);
    // Held within 1 mm on every locked frame, where the controller's own toe slides.
    CHECK(drift < 1e-3f);
    CHECK(free_drift > 0.01f);
    // Released under the floored gain, the toe steps about as far as the controller's does on
    // that frame, not the whole held deviation at once (before the stage carried the root's
    // place: 44 mm against 16.5). The paper's gain, near 0 on this model, sheds it in one frame.
    if (min_gain > 0.0f) CHECK(ratio < 1.25f);
  }
}

TEST_CASE("walk controller through the constraint stage: a tilted raised floor is not penetrated by the feet") {
  REQUIRE_PACKS(s);
  Shape floor;
  floor.kind = ShapeKind::kPlane;
  floor.a = glm::vec3(0.0f, 0.06f, 0.0f);
  floor.b = glm::vec3(0.05f, 1.0f, 0.03f);  // rises 5 cm per metre along x, 3 along z
  constexpr float kRadius = 0.02f;
  const auto edit = [&](ConstraintStage& st, int) {
    for (int leg = 0; leg < 2; ++leg) {
      Constraint& c = st.constraints()[size_t(leg)];
      c = Constraint{};
      c.kind = ConstraintKind::kNonPenetration;
      c.joint = walk_legs(*s)[size_t(leg)].ankle;
      c.child = walk_legs(*s)[size_t(leg)].toe;
      c.samples = 4;
      c.radius = kRadius;
      c.shape = floor;
    }
    st.set_count(2);
  };
  const Run free = walk(*s, nullptr), held = walk(*s, edit);
  for (int leg = 0; leg < 2; ++leg) {
    const FootLeg& l = walk_legs(*s)[size_t(leg)];
    const Depth f = penetration(free, l.ankle, l.toe, 4, kRadius, floor, false);
    const Depth h = penetration(held, l.ankle, l.toe, 4, kRadius, floor, false);
    MESSAGE("leg " << leg << ": deepest foot " << 100.0f * f.worst << " cm in " << f.frames << " frames free, "
            << 100.0f * h.worst << " cm in " << h.frames << " frames with the constraint");
    CHECK(f.worst > 0.02f);  // the controller's feet go through the raised floor
    CHECK(f.frames > 20);
    CHECK(h.worst < 1e-3f);
  }
  check_pose(*s, held, free);
}

TEST_CASE("walk controller through the constraint stage: a post the right arm swings through is not penetrated") {
  REQUIRE_PACKS(s);
  const Skeleton& sk = s->character->skeleton();
  const int forearm = sk.find("RightLowerArm"), hand = sk.find("RightHand");
  REQUIRE(forearm >= 0);
  REQUIRE(hand >= 0);
  const Run free = walk(*s, nullptr);
  // A vertical post in the heading frame at the hand's mean place (mid swing), 1 cm further out.
  glm::vec3 mean(0.0f);
  for (const Frame& f : free) mean += f.model[size_t(hand)];
  mean /= float(free.size());
  Shape post;
  post.kind = ShapeKind::kCapsule;
  post.a = glm::vec3(mean.x - 0.01f, 0.3f, mean.z);
  post.b = glm::vec3(mean.x - 0.01f, 1.6f, mean.z);
  post.radius = 0.04f;
  constexpr float kRadius = 0.03f;
  const Run held = walk(*s, [&](ConstraintStage& st, int) {
    Constraint& c = st.constraints()[0];
    c = Constraint{};
    c.kind = ConstraintKind::kNonPenetration;
    c.local = true;
    c.joint = forearm;
    c.child = hand;
    c.samples = 4;
    c.radius = kRadius;
    c.shape = post;
    st.set_count(1);
  });
  const Depth f = penetration(free, forearm, hand, 4, kRadius, post, true);
  const Depth h = penetration(held, forearm, hand, 4, kRadius, post, true);
  MESSAGE("post at (" << post.a.x << ", " << post.a.z << "): deepest forearm " << 100.0f * f.worst << " cm in " << f.frames
          << " frames free, " << 100.0f * h.worst << " cm in " << h.frames << " frames with the constraint");
  check_pose(*s, held, free);
  CHECK(f.worst > 0.03f);  // the swing goes through the post every stride
  CHECK(f.frames > 60);
  CHECK(h.worst < 1e-3f);
  // Posts standing in the world where the free walk's hand passed at four frames, 2 cm further
  // out from the hips: the character walks past each of them once.
  std::vector<Shape> posts;
  for (int at : {60, 120, 180, 240}) {
    const glm::vec3 p = free[size_t(at)].world[size_t(hand)], hips = free[size_t(at)].world[0];
    const glm::vec3 out = glm::normalize(glm::vec3(p.x - hips.x, 0.0f, p.z - hips.z));
    Shape w = post;
    w.a = glm::vec3(p.x, 0.3f, p.z) + 0.02f * out;
    w.b = glm::vec3(w.a.x, 1.6f, w.a.z);
    posts.push_back(w);
  }
  const Run past = walk(*s, [&](ConstraintStage& st, int) {
    for (size_t k = 0; k < posts.size(); ++k) {
      Constraint& c = st.constraints()[k];
      c = Constraint{};
      c.kind = ConstraintKind::kNonPenetration;
      c.joint = forearm;
      c.child = hand;
      c.samples = 4;
      c.radius = kRadius;
      c.shape = posts[k];
    }
    st.set_count(int(posts.size()));
  });
  for (size_t k = 0; k < posts.size(); ++k) {
    const Depth fw = penetration(free, forearm, hand, 4, kRadius, posts[k], false);
    const Depth hw = penetration(past, forearm, hand, 4, kRadius, posts[k], false);
    MESSAGE("world post " << k << ": deepest forearm " << 100.0f * fw.worst << " cm in " << fw.frames << " frames free, "
            << 100.0f * hw.worst << " cm in " << hw.frames << " frames with the constraint");
    CHECK(fw.worst > 0.03f);
    CHECK(hw.worst < 1e-3f);
  }
  check_pose(*s, past, free);
}

TEST_CASE("walk controller through the constraint stage: a tightened knee limit is respected on every frame") {
  REQUIRE_PACKS(s);
  const glm::vec3 axis(1.0f, 0.0f, 0.0f);  // the humanoid's knee hinge
  const Run free = walk(*s, nullptr);
  float lo[2] = {10.0f, 10.0f}, hi[2] = {-10.0f, -10.0f};
  for (const Frame& f : free) {
    for (int leg = 0; leg < 2; ++leg) {
      const float a = hinge(*s, f, walk_legs(*s)[size_t(leg)].knee, axis);
      lo[leg] = std::min(lo[leg], a), hi[leg] = std::max(hi[leg], a);
    }
  }
  // Tightened to 0.7 rad (the controller bends them to 1.16 and 1.19), the straight side left open.
  constexpr float kMax = 0.7f, kMin = -0.2f;
  const Run held = walk(*s, [&](ConstraintStage& st, int) {
    for (int leg = 0; leg < 2; ++leg) {
      Constraint& c = st.constraints()[size_t(leg)];
      c = Constraint{};
      c.kind = ConstraintKind::kJointLimit;
      c.joint = walk_legs(*s)[size_t(leg)].knee;
      c.axis = axis;
      c.min_angle = kMin;
      c.max_angle = kMax;
    }
    st.set_count(2);
  });
  for (int leg = 0; leg < 2; ++leg) {
    float most = -10.0f, least = 10.0f;
    int over = 0, at_limit = 0;
    for (size_t f = 0; f < held.size(); ++f) {
      const float a = hinge(*s, held[f], walk_legs(*s)[size_t(leg)].knee, axis);
      most = std::max(most, a), least = std::min(least, a);
      over += hinge(*s, free[f], walk_legs(*s)[size_t(leg)].knee, axis) > kMax;
      at_limit += a > kMax - 0.01f;
    }
    MESSAGE("leg " << leg << ": knee bend " << lo[leg] << ".." << hi[leg] << " rad free (" << over
            << " frames over " << kMax << "), " << least << ".." << most << " with the limit (" << at_limit
            << " frames at it)");
    CHECK(hi[leg] > kMax + 0.3f);
    CHECK(over > 30);
    CHECK(most < kMax + 1e-3f);  // the solver's tolerance
    CHECK(least > kMin - 1e-3f);
    CHECK(at_limit >= over / 2);  // held at the limit, not bent less than it allows
  }
  check_pose(*s, held, free);
}
