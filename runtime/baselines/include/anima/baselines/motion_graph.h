// Baseline (c) of Levine et al. 2012's Fig. 6: a discrete motion-graph controller (Kovar, Gleicher
// and Pighin 2002; controlled by value iteration over edges as in Lee and Lee 2004 / Treuille et
// al. 2007). Transitions: after example frame f the graph may play next(g) instead of next(f)
// when g is another clip's frame or at least `min_jump` frames away in the same clip, its
// feature distance to f is a local minimum along g's clip and below the `transition_quantile`
// quantile of all such distances. The graph keeps its largest strongly connected component (no
// dead ends). Nodes are the frames with more than one successor; an edge runs from a node
// through its chosen successor along the clip to the next node, and its reward is integrated
// along it: Σ_k γ^k R(step k, θ_k) + γ^L V(end node, θ_L), θ_{k+1} = θ_k - Δyaw_k, with the
// latent controllers' heading reward, discount and θ grid (bake/baselines runs value iteration
// over the nodes' values).
//
// MotionGraphMethod plays the graph frame by frame at the clips' rate (at other frame rates it
// steps whenever a step's time has accumulated and shows the latest frame); at a node it takes
// the edge with the best integrated return for the task's heading; a jump is inertialized
// (anima/character/inertialize.h). Allocation-free per advance, deterministic.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "anima/baselines/examples.h"
#include "anima/character/inertialize.h"
#include "anima/character/method.h"

namespace anima::baselines {

inline constexpr int kMaxGraphExamples = 8000;  // create() holds N² distances

struct GraphParams {
  float transition_quantile = 0.02f;  // of all candidate frame-pair distances
  int min_jump = 10;                  // frames, within one clip
  float half_life = 0.1f;             // s, inertialization of a jump
  float discount = 0.98f;             // γ per step
  float kappa = 2.0f;
  int grid = 16;
};

struct GraphEdge {
  int from = 0;          // node
  int to = 0;            // node the edge ends at
  int first = 0;         // example played first
  int matched = -1;      // a jump: the example g matched to the node's frame (its pose precedes `first`); -1 natural
  int steps_begin = 0;   // root motion of each frame along the edge in MotionGraph::steps()
  int steps_count = 0;
};

class MotionGraph {
 public:
  MotionGraph() = default;
  static Result<MotionGraph> create(const ExampleSet& examples, const GraphParams& params = {});

  const ExampleSet& examples() const { return *examples_; }
  const GraphParams& params() const { return params_; }
  HeadingGrid grid() const { return HeadingGrid{params_.grid}; }
  int node_count() const { return static_cast<int>(node_example_.size()); }
  int node_example(int n) const { return node_example_[static_cast<size_t>(n)]; }
  int node_of(int example) const { return node_of_[static_cast<size_t>(example)]; }
  bool kept(int example) const { return kept_[static_cast<size_t>(example)] != 0; }
  int kept_count() const;
  int transition_count() const { return transitions_; }
  std::span<const GraphEdge> edges(int node) const;
  std::span<const GraphEdge> all_edges() const { return edges_; }
  std::span<const RootDelta> steps() const { return steps_; }
  // Σ γ^k R + γ^L V(to, θ_L); values: node_count() x grid.
  float edge_return(const GraphEdge& e, float theta, std::span<const float> values) const;

 private:
  const ExampleSet* examples_ = nullptr;
  GraphParams params_;
  std::vector<char> kept_;
  std::vector<int> node_example_, node_of_, edge_begin_;
  std::vector<GraphEdge> edges_;
  std::vector<RootDelta> steps_;
  int transitions_ = 0;
};

class MotionGraphMethod final : public MotionMethod {
 public:
  // `graph` and `values` (nodes x grid) must outlive the method; reset() starts at `start`, a
  // kept example.
  MotionGraphMethod(const MotionGraph& graph, std::span<const float> values, int start);
  const char* name() const override { return "motion graph"; }
  void reset() override;
  bool advance(float dt, const Task& task, const RootState& root, std::span<Transform> local_pose,
               RootDelta& delta) override;
  MethodStatus status() const override;
  int current() const { return cur_; }
  int jumps() const { return jumps_; }

 private:
  const MotionGraph* graph_;
  std::span<const float> values_;
  int start_;
  int cur_ = 0;
  int jumps_ = 0;
  float phase_ = 0.0f;
  Inertializer inert_;
  std::vector<Transform> pose_;
  bool shown_ = false;
};

// Checks values.size() == nodes x grid; an out-of-range or pruned start becomes the first kept
// example at or after it.
Result<std::unique_ptr<MotionGraphMethod>> make_motion_graph_method(const MotionGraph& graph,
                                                                    std::span<const float> values,
                                                                    int start = 0);

}  // namespace anima::baselines
