// Value iteration and evaluation subjects of the Fig. 6 baselines (anima/bake/baselines/baselines.h).
#include "anima/bake/baselines/baselines.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "anima/core/random.h"
#include "anima/core/sections.h"

namespace anima::bake::baselines {
namespace ab = anima::baselines;
namespace {

// Jacobi sweeps of `backup` (writes V_{k+1} from V_k) until the residual is below tolerance.
template <class Backup>
std::vector<float> iterate(size_t size, const ValueIterationOptions& o, ValueIterationReport* report,
                           Backup backup) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<float> v(size, 0.0f), next(size, 0.0f);
  ValueIterationReport r;
  for (r.sweeps = 1; r.sweeps <= o.max_sweeps; ++r.sweeps) {
    backup(v, next);
    double res = 0.0;
    for (size_t i = 0; i < size; ++i) res = std::max(res, double(std::fabs(next[i] - v[i])));
    v.swap(next);
    r.residual = res;
    if (res < o.tolerance) break;
  }
  r.sweeps = std::min(r.sweeps, o.max_sweeps);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report) *report = r;
  return v;
}

int start_example(int seed, int count) {
  SplitMix64 rng{uint64_t(seed) * 104729u + 7};
  return int(rng.next() % uint64_t(count));
}

class FieldSubject final : public policy::EvalSubject {
 public:
  FieldSubject(ab::MotionField field, std::vector<float> values)
      : field_(std::move(field)), values_(std::move(values)) {}
  std::string name() const override { return "fields"; }
  Result<std::unique_ptr<MotionMethod>> make(int seed) const override {
    auto m = ab::make_motion_field_method(field_, values_, start_example(seed, field_.examples().size()));
    if (!m) return m.error();
    return std::unique_ptr<MotionMethod>(std::move(*m));
  }

 private:
  ab::MotionField field_;
  std::vector<float> values_;
};

class GraphSubject final : public policy::EvalSubject {
 public:
  GraphSubject(ab::MotionGraph graph, std::vector<float> values)
      : graph_(std::move(graph)), values_(std::move(values)) {}
  std::string name() const override { return "graph"; }
  Result<std::unique_ptr<MotionMethod>> make(int seed) const override {
    auto m = ab::make_motion_graph_method(graph_, values_, start_example(seed, graph_.examples().size()));
    if (!m) return m.error();
    return std::unique_ptr<MotionMethod>(std::move(*m));
  }

 private:
  ab::MotionGraph graph_;
  std::vector<float> values_;
};

class MatchingSubject final : public policy::EvalSubject {
 public:
  MatchingSubject(const CharacterModel* model, std::unique_ptr<anima::matching::MatchDatabase> db,
                  std::unique_ptr<anima::matching::MatchingAsset> asset,
                  const anima::matching::MatchingParams& params)
      : model_(model), db_(std::move(db)), asset_(std::move(asset)), params_(params) {}
  std::string name() const override { return "matching"; }
  Result<std::unique_ptr<MotionMethod>> make(int) const override {
    if (asset_) return std::unique_ptr<MotionMethod>(asset_->make_method(params_));
    auto m = anima::matching::make_motion_matching(*model_, *db_, params_);
    if (!m) return m.error();
    return std::unique_ptr<MotionMethod>(std::move(*m));
  }

 private:
  const CharacterModel* model_;
  std::unique_ptr<anima::matching::MatchDatabase> db_;
  std::unique_ptr<anima::matching::MatchingAsset> asset_;
  anima::matching::MatchingParams params_;
};

}  // namespace

std::vector<float> field_values(const ab::MotionField& field, const ValueIterationOptions& o,
                                ValueIterationReport* report) {
  const ab::ExampleSet& ex = field.examples();
  const ab::HeadingGrid grid = field.grid();
  const int n = ex.size(), cells = grid.cells, actions = field.action_count();
  const float gamma = field.params().discount;
  // Per (example, action): the next state's neighbours; per cell: reward and θ' interpolation.
  struct Transition {
    ab::FieldNeighbours next;
    bool valid = false;
  };
  std::vector<Transition> tr(size_t(n) * size_t(actions));
  std::vector<float> reward(tr.size() * size_t(cells)), cw(tr.size() * size_t(cells) * 2);
  std::vector<int> cc(cw.size());
  ab::FieldState s = field.make_state(), out = field.make_state();
  ab::FeatureWorkspace ws = ex.workspace();
  ab::FieldNeighbours nb;
  for (int i = 0; i < n; ++i) {
    field.example_state(i, s);
    field.neighbours(s.features, nb);
    for (int a = 0; a < actions && a <= nb.count; ++a) {
      Transition& t = tr[size_t(i) * actions + a];
      RootDelta root;
      field.step(s, nb, a, out, root, ws);
      field.neighbours(out.features, t.next);
      t.valid = true;
      for (int c = 0; c < cells; ++c) {
        const size_t k = (size_t(i) * actions + a) * cells + c;
        reward[k] = ab::heading_reward(root, grid.at(c), field.params().kappa);
        grid.weights(ab::heading_after(root, grid.at(c)), &cc[2 * k], &cw[2 * k]);
      }
    }
  }
  return iterate(size_t(n) * cells, o, report, [&](const std::vector<float>& v, std::vector<float>& next) {
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < cells; ++c) {
        float best = -1e30f;
        for (int a = 0; a < actions; ++a) {
          const Transition& t = tr[size_t(i) * actions + a];
          if (!t.valid) continue;
          const size_t k = (size_t(i) * actions + a) * cells + c;
          float val = 0.0f;
          for (int j = 0; j < t.next.count; ++j) {
            const float* row = v.data() + size_t(t.next.index[j]) * cells;
            val += t.next.weight[j] * (cw[2 * k] * row[cc[2 * k]] + cw[2 * k + 1] * row[cc[2 * k + 1]]);
          }
          best = std::max(best, reward[k] + gamma * val);
        }
        next[size_t(i) * cells + c] = best;
      }
    }
  });
}

std::vector<float> graph_values(const ab::MotionGraph& graph, const ValueIterationOptions& o,
                                ValueIterationReport* report) {
  const ab::HeadingGrid grid = graph.grid();
  const int cells = grid.cells;
  const auto edges = graph.all_edges();
  const float gamma = graph.params().discount;
  // Per (edge, cell): the reward integrated along the edge, γ^L and the end θ's cells.
  std::vector<float> reward(edges.size() * size_t(cells)), discount(reward.size()), cw(2 * reward.size());
  std::vector<int> cc(cw.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    for (int c = 0; c < cells; ++c) {
      float theta = grid.at(c), sum = 0.0f, d = 1.0f;
      for (int k = 0; k < edges[e].steps_count; ++k) {
        const RootDelta& s = graph.steps()[size_t(edges[e].steps_begin + k)];
        sum += d * ab::heading_reward(s, theta, graph.params().kappa);
        theta = ab::heading_after(s, theta);
        d *= gamma;
      }
      const size_t k = e * cells + c;
      reward[k] = sum;
      discount[k] = d;
      grid.weights(theta, &cc[2 * k], &cw[2 * k]);
    }
  }
  return iterate(size_t(graph.node_count()) * cells, o, report,
                 [&](const std::vector<float>& v, std::vector<float>& next) {
                   std::fill(next.begin(), next.end(), -1e30f);
                   for (size_t e = 0; e < edges.size(); ++e) {
                     const float* row = v.data() + size_t(edges[e].to) * cells;
                     float* dst = next.data() + size_t(edges[e].from) * cells;
                     for (int c = 0; c < cells; ++c) {
                       const size_t k = e * cells + c;
                       const float val = reward[k] + discount[k] * (cw[2 * k] * row[cc[2 * k]] +
                                                                    cw[2 * k + 1] * row[cc[2 * k + 1]]);
                       dst[c] = std::max(dst[c], val);
                     }
                   }
                 });
}

Result<CharacterModel> latent_training_clips(const latent::LatentModel& model, const Pack& pack,
                                             const Skeleton& skeleton) {
  auto set = read_clip_set(pack);
  if (!set) return make_error("no clips for the baselines: " + set.error().message);
  const latent::LatentModelDesc& d = model.desc();
  std::vector<Clip> clips;
  for (const latent::LatentClipRange& r : d.clips) {
    std::string base = r.name;
    const std::string suffix = "~mirror";
    if (r.mirrored && base.size() > suffix.size() && base.ends_with(suffix)) base.resize(base.size() - suffix.size());
    const auto it = std::find_if(set->clips.begin(), set->clips.end(), [&](const Clip& c) { return c.name() == base; });
    if (it == set->clips.end()) {
      return make_error("clip set '" + set->name + "' has no clip '" + base + "' (latent model clip '" + r.name + "')");
    }
    if (it->joint_count() != skeleton.joint_count()) {
      return make_error("clip '" + base + "' has " + std::to_string(it->joint_count()) +
                        " joints, the model's skeleton " + std::to_string(skeleton.joint_count()));
    }
    Clip c = *it;
    if (std::abs(c.sample_rate() - d.sample_rate) > 1e-4f * d.sample_rate) c = clip_resample(c, d.sample_rate);
    c = clip_extract_root_motion(c);
    if (r.mirrored) c = clip_mirror(c, skeleton, r.name);
    clips.push_back(std::move(c));
  }
  return CharacterModel::create(d.skeleton, skeleton, std::move(clips));
}

Result<std::unique_ptr<policy::EvalSubject>> make_field_subject(const ab::ExampleSet& examples,
                                                                const ab::FieldParams& params,
                                                                const ValueIterationOptions& vi,
                                                                ValueIterationReport* report) {
  auto field = ab::MotionField::create(examples, params);
  if (!field) return field.error();
  std::vector<float> values = field_values(*field, vi, report);
  return std::unique_ptr<policy::EvalSubject>(new FieldSubject(std::move(*field), std::move(values)));
}

Result<std::unique_ptr<policy::EvalSubject>> make_graph_subject(const ab::ExampleSet& examples,
                                                                const ab::GraphParams& params,
                                                                const ValueIterationOptions& vi,
                                                                ValueIterationReport* report,
                                                                std::string* summary) {
  auto graph = ab::MotionGraph::create(examples, params);
  if (!graph) return graph.error();
  if (summary) {
    *summary = std::to_string(graph->kept_count()) + " of " + std::to_string(examples.size()) +
               " frames kept, " + std::to_string(graph->node_count()) + " nodes, " +
               std::to_string(graph->all_edges().size()) + " edges, " +
               std::to_string(graph->transition_count()) + " transitions";
  }
  std::vector<float> values = graph_values(*graph, vi, report);
  return std::unique_ptr<policy::EvalSubject>(new GraphSubject(std::move(*graph), std::move(values)));
}

Result<std::unique_ptr<policy::EvalSubject>> make_matching_subject(
    const CharacterModel& model, const std::string& skeleton_name,
    const anima::matching::MatchingParams& params, const matching::MatchBuildOptions& build) {
  auto desc = matching::build_match_database(model.skeleton(), skeleton_name, model.name(), model.clips(), build);
  if (!desc) return desc.error();
  auto db = anima::matching::MatchDatabase::create(std::move(*desc));
  if (!db) return db.error();
  auto owned = std::make_unique<anima::matching::MatchDatabase>(std::move(*db));
  if (auto bound = anima::matching::bind_database(model, *owned); !bound) return bound.error();
  return std::unique_ptr<policy::EvalSubject>(new MatchingSubject(&model, std::move(owned), nullptr, params));
}

Result<std::unique_ptr<policy::EvalSubject>> make_matching_subject(
    const Pack& pack, const anima::matching::MatchingParams& params) {
  auto asset = anima::matching::MatchingAsset::from_pack(pack);
  if (!asset) return asset.error();
  return std::unique_ptr<policy::EvalSubject>(new MatchingSubject(nullptr, nullptr, std::move(*asset), params));
}

}  // namespace anima::bake::baselines
