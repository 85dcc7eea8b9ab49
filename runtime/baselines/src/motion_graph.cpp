// The motion-graph baseline (anima/baselines/motion_graph.h).
#include "anima/baselines/motion_graph.h"

#include <algorithm>
#include <cmath>

#include "anima/character/frame.h"

namespace anima::baselines {
namespace {


struct Succ {
  int to = 0;
  int matched = -1;
};

// Kosaraju's strongly connected components, iterative; returns a component id per vertex.
std::vector<int> components(const std::vector<std::vector<Succ>>& g, int& count) {
  const int n = int(g.size());
  std::vector<std::vector<int>> rev(static_cast<size_t>(n));
  for (int u = 0; u < n; ++u)
    for (const Succ& s : g[size_t(u)]) rev[size_t(s.to)].push_back(u);
  std::vector<int> order, comp(size_t(n), -1);
  std::vector<char> seen(size_t(n), 0);
  std::vector<std::pair<int, size_t>> stack;
  for (int r = 0; r < n; ++r) {
    if (seen[size_t(r)]) continue;
    seen[size_t(r)] = 1;
    stack.push_back({r, 0});
    while (!stack.empty()) {
      auto& [u, k] = stack.back();
      if (k < g[size_t(u)].size()) {
        const int v = g[size_t(u)][k++].to;
        if (!seen[size_t(v)]) {
          seen[size_t(v)] = 1;
          stack.push_back({v, 0});
        }
      } else {
        order.push_back(u);
        stack.pop_back();
      }
    }
  }
  count = 0;
  std::vector<int> todo;
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    if (comp[size_t(*it)] >= 0) continue;
    todo.push_back(*it);
    comp[size_t(*it)] = count;
    while (!todo.empty()) {
      const int u = todo.back();
      todo.pop_back();
      for (int v : rev[size_t(u)]) {
        if (comp[size_t(v)] < 0) {
          comp[size_t(v)] = count;
          todo.push_back(v);
        }
      }
    }
    ++count;
  }
  return comp;
}

}  // namespace

Result<MotionGraph> MotionGraph::create(const ExampleSet& ex, const GraphParams& p) {
  if (!(p.transition_quantile >= 0.0f && p.transition_quantile <= 1.0f) || p.min_jump < 1 ||
      !(p.half_life >= 0.0f) || !(p.discount > 0.0f && p.discount < 1.0f) || !(p.kappa > 0.0f) ||
      !std::isfinite(p.kappa) || p.grid < 2 || p.grid > 4096) {
    return make_error("motion graph: transition_quantile in [0, 1], min_jump >= 1, half_life >= 0, "
                      "discount in (0, 1), kappa > 0, grid in [2, 4096]");
  }
  const int n = ex.size();
  if (n < 2) return make_error("motion graph: fewer than 2 examples");
  if (n > kMaxGraphExamples) {
    return make_error("motion graph: " + std::to_string(n) + " example frames, at most " +
                      std::to_string(kMaxGraphExamples) + " (the build compares every pair)");
  }
  auto candidate = [&](int f, int g) {
    if (g == f || ex.next(g) < 0 || ex.next(g) == ex.next(f)) return false;
    return ex.clip(g) != ex.clip(f) || std::abs(ex.frame(g) - ex.frame(f)) >= p.min_jump;
  };
  std::vector<float> dist(size_t(n) * size_t(n));
  std::vector<float> pool;
  for (int f = 0; f < n; ++f) {
    for (int g = 0; g < n; ++g) {
      const float d = ex.distance2(ex.features(f), ex.features(g));
      dist[size_t(f) * n + g] = d;
      if (candidate(f, g)) pool.push_back(d);
    }
  }
  float threshold = -1.0f;
  if (!pool.empty() && p.transition_quantile > 0.0f) {
    const size_t k = std::min(pool.size() - 1, size_t(double(p.transition_quantile) * double(pool.size())));
    std::nth_element(pool.begin(), pool.begin() + std::ptrdiff_t(k), pool.end());
    threshold = pool[k];
  }
  std::vector<std::vector<Succ>> succ(static_cast<size_t>(n));
  int transitions = 0;
  for (int f = 0; f < n; ++f) {
    if (ex.next(f) >= 0) succ[size_t(f)].push_back({ex.next(f), -1});
    for (int g = 0; g < n; ++g) {
      const float d = dist[size_t(f) * n + g];
      if (d > threshold || !candidate(f, g)) continue;
      const bool lower = g > 0 && ex.clip(g - 1) == ex.clip(g) && dist[size_t(f) * n + g - 1] < d;
      const bool upper = g + 1 < n && ex.clip(g + 1) == ex.clip(g) && dist[size_t(f) * n + g + 1] < d;
      if (lower || upper) continue;  // not a local minimum along g's clip
      succ[size_t(f)].push_back({ex.next(g), g});
      ++transitions;
    }
  }
  int count = 0;
  const std::vector<int> comp = components(succ, count);
  std::vector<int> size(size_t(count), 0);
  for (int c : comp) ++size[size_t(c)];
  const int largest = int(std::max_element(size.begin(), size.end()) - size.begin());
  MotionGraph gr;
  gr.examples_ = &ex;
  gr.params_ = p;
  gr.kept_.assign(size_t(n), 0);
  for (int f = 0; f < n; ++f) gr.kept_[size_t(f)] = comp[size_t(f)] == largest;
  for (int f = 0; f < n; ++f) {
    auto& s = succ[size_t(f)];
    s.erase(std::remove_if(s.begin(), s.end(), [&](const Succ& x) { return !gr.kept_[size_t(x.to)] || !gr.kept_[size_t(f)]; }),
            s.end());
  }
  gr.node_of_.assign(size_t(n), -1);
  for (int f = 0; f < n; ++f) {
    if (!gr.kept_[size_t(f)]) continue;
    const auto& s = succ[size_t(f)];
    if (s.size() >= 2 || (s.size() == 1 && s[0].matched >= 0)) {
      gr.node_of_[size_t(f)] = gr.node_count();
      gr.node_example_.push_back(f);
      gr.transitions_ += int(std::count_if(s.begin(), s.end(), [](const Succ& x) { return x.matched >= 0; }));
    }
  }
  if (gr.node_example_.empty()) {  // one loop without branches
    for (int f = 0; f < n; ++f) {
      if (gr.kept_[size_t(f)]) {
        gr.node_of_[size_t(f)] = 0;
        gr.node_example_.push_back(f);
        break;
      }
    }
  }
  for (int u = 0; u < gr.node_count(); ++u) {
    gr.edge_begin_.push_back(int(gr.edges_.size()));
    const int f = gr.node_example_[size_t(u)];
    for (const Succ& s : succ[size_t(f)]) {
      GraphEdge e;
      e.from = u;
      e.first = s.to;
      e.matched = s.matched;
      e.steps_begin = int(gr.steps_.size());
      gr.steps_.push_back(s.matched >= 0 ? ex.step(s.matched) : ex.step(f));
      int cur = s.to;
      for (int guard = 0; gr.node_of_[size_t(cur)] < 0; ++guard) {
        if (guard > n || ex.next(cur) < 0) return make_error("motion graph: a path leaves the graph (internal error)");
        gr.steps_.push_back(ex.step(cur));
        cur = ex.next(cur);
      }
      e.to = gr.node_of_[size_t(cur)];
      e.steps_count = int(gr.steps_.size()) - e.steps_begin;
      gr.edges_.push_back(e);
    }
  }
  gr.edge_begin_.push_back(int(gr.edges_.size()));
  return gr;
}

int MotionGraph::kept_count() const { return int(std::count(kept_.begin(), kept_.end(), 1)); }

std::span<const GraphEdge> MotionGraph::edges(int node) const {
  const size_t b = size_t(edge_begin_[size_t(node)]), e = size_t(edge_begin_[size_t(node) + 1]);
  return std::span<const GraphEdge>(edges_).subspan(b, e - b);
}

float MotionGraph::edge_return(const GraphEdge& e, float theta, std::span<const float> values) const {
  float sum = 0.0f, discount = 1.0f;
  for (int k = 0; k < e.steps_count; ++k) {
    const RootDelta& s = steps_[size_t(e.steps_begin + k)];
    sum += discount * heading_reward(s, theta, params_.kappa);
    theta = heading_after(s, theta);
    discount *= params_.discount;
  }
  const HeadingGrid g = grid();
  return sum + discount * g.interpolate(values.data() + size_t(e.to) * size_t(g.cells), theta);
}

MotionGraphMethod::MotionGraphMethod(const MotionGraph& graph, std::span<const float> values, int start)
    : graph_(&graph),
      values_(values),
      start_(start),
      inert_(graph.examples().skeleton().joint_count()),
      pose_(size_t(graph.examples().skeleton().joint_count())) {
  inert_.half_life = graph.params().half_life;
  reset();
}

void MotionGraphMethod::reset() {
  cur_ = start_;
  jumps_ = 0;
  phase_ = 0.0f;
  inert_.reset();
  const auto p = graph_->examples().pose(cur_);
  std::copy(p.begin(), p.end(), pose_.begin());
}

bool MotionGraphMethod::advance(float dt, const Task& task, const RootState& root,
                                std::span<Transform> local_pose, RootDelta& delta) {
  const ExampleSet& ex = graph_->examples();
  const HeadingTask* heading = task.get<HeadingTask>();
  const float step_dt = 1.0f / ex.rate();
  delta = {};
  phase_ += dt * ex.rate();
  while (phase_ >= 1.0f - 1e-5f) {
    phase_ -= 1.0f;
    const float theta = heading ? wrap_angle(heading->heading - (root.yaw + delta.yaw)) : 0.0f;
    RootDelta r;
    int matched = -1;
    const int node = graph_->node_of(cur_);
    if (node >= 0) {
      const GraphEdge* best = nullptr;
      float best_return = -1e30f;
      for (const GraphEdge& e : graph_->edges(node)) {
        const float v = graph_->edge_return(e, theta, values_);
        if (v > best_return) {
          best_return = v;
          best = &e;
        }
      }
      if (!best || !std::isfinite(best_return)) return false;
      r = graph_->steps()[size_t(best->steps_begin)];
      matched = best->matched;
      cur_ = best->first;
    } else {
      r = ex.step(cur_);
      cur_ = ex.next(cur_);
      if (cur_ < 0) return false;
    }
    if (matched >= 0) {
      // The jump replaces frame f (shown last) by its match g, then plays g's next frame: the
      // offsets are f - g (and their velocities), decayed from here on.
      inert_.transition(ex.pose(matched), ex.previous_pose(matched), step_dt);
      ++jumps_;
    }
    const auto p = ex.pose(cur_);
    std::copy(p.begin(), p.end(), pose_.begin());
    inert_.apply(step_dt, pose_);
    append_step(delta, r);
  }
  std::copy(pose_.begin(), pose_.end(), local_pose.begin());
  return true;
}

MethodStatus MotionGraphMethod::status() const {
  MethodStatus s;
  s.state = "motion graph";
  return s;
}

Result<std::unique_ptr<MotionGraphMethod>> make_motion_graph_method(const MotionGraph& graph,
                                                                    std::span<const float> values,
                                                                    int start) {
  const size_t want = size_t(graph.node_count()) * size_t(graph.params().grid);
  if (values.size() != want) {
    return make_error("motion graph: " + std::to_string(values.size()) + " values, expected " +
                      std::to_string(want) + " (nodes x grid)");
  }
  const int n = graph.examples().size();
  int s = std::clamp(start, 0, n - 1);
  for (int k = 0; k < n && !graph.kept(s); ++k) s = (s + 1) % n;
  return std::make_unique<MotionGraphMethod>(graph, values, s);
}

}  // namespace anima::baselines
