// Runtime parts of the Fig. 6 baselines: the example set, the motion-field and motion-graph
// methods (allocation-free, deterministic advances; the graph has no dead ends).
#define ANIMA_ALLOC_COUNTER_DEFINE
#include <doctest/doctest.h>

#include <cmath>

#include "../../alloc_counter.h"
#include "../../test_util.h"
#include "anima/baselines/motion_field.h"
#include "anima/baselines/motion_graph.h"
#include "anima/character/frame.h"
#include "anima/core/pack.h"

using namespace anima;
using namespace anima::baselines;

namespace {

// The authored humanoid's walk and turn clips.
const CharacterModel& walk_model() {
  static const CharacterModel model = [] {
    const auto dir = test::scratch_dir("baselines_runtime");
    const auto r = test::run_bake("author humanoid -o " + (dir / "h.anpk").string(), dir);
    REQUIRE_MESSAGE(r.status == 0, r.err);
    auto bytes = read_file_bytes((dir / "h.anpk").string()).value();
    auto pack = Pack::open(bytes).value();
    auto all = CharacterModel::from_pack(pack).value();
    std::vector<Clip> clips;
    for (const Clip& c : all.clips()) {
      if (c.name().rfind("walk", 0) == 0) clips.push_back(c);
    }
    return CharacterModel::create("walk", all.skeleton(), std::move(clips)).value();
  }();
  return model;
}

}  // namespace

TEST_CASE("baselines: example features, nearest neighbours and the heading grid") {
  auto ex = ExampleSet::create(walk_model());
  REQUIRE(ex.ok());
  CHECK(ex->size() > 100);
  CHECK(ex->dims() == 6 * walk_model().skeleton().joint_count() + 3);
  int idx[4];
  float d2[4];
  REQUIRE(ex->nearest(ex->features(17), 4, idx, d2) == 4);
  CHECK(idx[0] == 17);
  CHECK(d2[0] == 0.0f);
  CHECK(d2[1] <= d2[2]);
  // An example's features recomputed from its poses are the stored ones.
  FeatureWorkspace ws = ex->workspace();
  std::vector<float> f(size_t(ex->dims()));
  ex->compute_features(ex->pose(40), ex->previous_pose(40), ex->step_in(40), ws, f);
  CHECK(ex->distance2(f, ex->features(40)) < 1e-8f);
  const HeadingGrid g{16};
  int c[2];
  float w[2];
  g.weights(g.at(3) + 0.25f * (g.at(4) - g.at(3)), c, w);
  CHECK(c[0] == 3);
  CHECK(c[1] == 4);
  CHECK(w[1] == doctest::Approx(0.25f));
  g.weights(3.1f, c, w);  // wraps to cell 0
  CHECK(c[1] == 0);
  CHECK(heading_reward({{0.0f, 1.0f}, 0.0f}, 0.0f, 2.0f) == doctest::Approx(1.0f));
  CHECK(heading_reward({{1.0f, 0.0f}, 0.0f}, 0.0f, 2.0f) == doctest::Approx(std::exp(-2.0f * 1.5707963f)));
  CHECK(heading_reward({}, 0.0f, 2.0f) == doctest::Approx(std::exp(-2.0f * 3.14159265f)));
}

TEST_CASE("baselines: the motion graph keeps a strongly connected component with transitions") {
  auto ex = ExampleSet::create(walk_model());
  REQUIRE(ex.ok());
  auto g = MotionGraph::create(*ex);
  REQUIRE(g.ok());
  CHECK(g->transition_count() > 10);
  CHECK(g->kept_count() > ex->size() / 2);
  for (int n = 0; n < g->node_count(); ++n) {
    CHECK(g->edges(n).size() >= 1);
    for (const GraphEdge& e : g->edges(n)) {
      CHECK(e.steps_count >= 1);
      CHECK(g->kept(e.first));
      CHECK(e.to >= 0);
      CHECK(e.to < g->node_count());
    }
  }
  GraphParams bad;
  bad.discount = 1.0f;
  CHECK_FALSE(MotionGraph::create(*ex, bad).ok());
}

TEST_CASE("baselines: field and graph advances are allocation-free and deterministic") {
  auto ex = ExampleSet::create(walk_model());
  REQUIRE(ex.ok());
  auto field = MotionField::create(*ex);
  REQUIRE(field.ok());
  auto graph = MotionGraph::create(*ex);
  REQUIRE(graph.ok());
  const std::vector<float> fv(size_t(ex->size()) * 16, 0.0f), gv(size_t(graph->node_count()) * 16, 0.0f);
  CHECK_FALSE(make_motion_field_method(*field, std::span<const float>(fv).first(5)).ok());
  CHECK_FALSE(make_motion_graph_method(*graph, std::span<const float>(gv).first(5)).ok());
  auto fm = make_motion_field_method(*field, fv, 5);
  auto gm = make_motion_graph_method(*graph, gv, 5);
  REQUIRE(fm.ok());
  REQUIRE(gm.ok());
  const int joints = walk_model().skeleton().joint_count();
  for (MotionMethod* m : {static_cast<MotionMethod*>(fm->get()), static_cast<MotionMethod*>(gm->get())}) {
    std::vector<Transform> a(static_cast<size_t>(joints)), b(static_cast<size_t>(joints));
    HeadingTask heading{1.0f, 1.3f};
    const Task task(heading);
    RootState root;
    RootDelta d;
    CHECK(m->advance(1.0f / 30.0f, task, root, a, d));  // warm
    m->reset();
    REQUIRE(test::allocation_counter_works());
    std::vector<float> trace;
    trace.reserve(400);
    const long before = test::allocation_count();
    for (int f = 0; f < 120; ++f) {
      heading.heading = f < 60 ? 1.0f : -2.0f;
      REQUIRE(m->advance(1.0f / 30.0f, task, root, a, d));
      float speed = 0;
      (void)stage_integrate_root(d, 1.0f / 30.0f, root, speed);
      trace.push_back(root.position.x);
      trace.push_back(a[3].rotation.x);
    }
    CHECK(test::allocation_count() == before);
    m->reset();
    RootState root2;
    std::vector<float> again;
    for (int f = 0; f < 120; ++f) {
      heading.heading = f < 60 ? 1.0f : -2.0f;
      REQUIRE(m->advance(1.0f / 30.0f, task, root2, b, d));
      float speed = 0;
      (void)stage_integrate_root(d, 1.0f / 30.0f, root2, speed);
      again.push_back(root2.position.x);
      again.push_back(b[3].rotation.x);
    }
    CHECK(trace == again);
    for (const Transform& t : a) CHECK(std::isfinite(t.rotation.w));
  }
}
