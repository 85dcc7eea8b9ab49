// The locomotion baselines of Levine et al. 2012's Fig. 6 for the evaluation harness
// (anima/bake/policy/evaluate.h, `anima-bake evaluate --method`): value iteration for the
// motion-field and motion-graph controllers (anima/baselines), motion matching built from the
// same clips (anima/matching), and the clips a latent model was trained on, so every method runs
// on the same data. Built in process at evaluation time; nothing here writes a pack.
//
// Value iteration (both): Jacobi sweeps from V = 0 until max |V_{k+1} - V_k| < tolerance, with
// every transition's reward and θ interpolation weights precomputed once. Motion fields: the
// states are the example frames, V(i, θ_c) = max_a R(i, a, θ_c) + γ Σ_j w_j V(j, θ'_c) over the
// next state's k nearest examples j. Motion graph: the states are the nodes, V(u, θ_c) = max over
// u's edges of the reward integrated along the edge plus γ^L V(end, θ_L).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "anima/baselines/motion_field.h"
#include "anima/baselines/motion_graph.h"
#include "anima/bake/matching/database.h"
#include "anima/bake/policy/evaluate.h"
#include "anima/character/character_model.h"
#include "anima/core/pack.h"
#include "anima/latent/model.h"
#include "anima/matching/motion_matching.h"

namespace anima::bake::baselines {

struct ValueIterationOptions {
  double tolerance = 1e-3;
  int max_sweeps = 5000;
};

struct ValueIterationReport {
  int sweeps = 0;
  double residual = 0.0;
  double seconds = 0.0;
};

// Values per example x θ cell of `field` (field.params().grid cells).
std::vector<float> field_values(const anima::baselines::MotionField& field,
                                const ValueIterationOptions& options = {},
                                ValueIterationReport* report = nullptr);
// Values per node x θ cell of `graph`.
std::vector<float> graph_values(const anima::baselines::MotionGraph& graph,
                                const ValueIterationOptions& options = {},
                                ValueIterationReport* report = nullptr);

// The clips `model` was trained on, from the CLIP set of `pack` (by the LATM section's clip
// names; a mirrored range is the named clip mirrored), resampled to the model's rate with root
// motion extracted, as a CharacterModel on `skeleton` named after the model. Refuses a clip the
// pack lacks or whose joint count differs.
Result<CharacterModel> latent_training_clips(const latent::LatentModel& model, const Pack& pack,
                                             const Skeleton& skeleton);

// Evaluation subjects; each keeps what it built. `examples` / `model` must outlive them. A
// seed's start is example (SplitMix64 draw) mod the example count (motion matching starts where
// its reset() puts it).
Result<std::unique_ptr<policy::EvalSubject>> make_field_subject(
    const anima::baselines::ExampleSet& examples, const anima::baselines::FieldParams& params,
    const ValueIterationOptions& vi = {}, ValueIterationReport* report = nullptr);
Result<std::unique_ptr<policy::EvalSubject>> make_graph_subject(
    const anima::baselines::ExampleSet& examples, const anima::baselines::GraphParams& params,
    const ValueIterationOptions& vi = {}, ValueIterationReport* report = nullptr,
    std::string* summary = nullptr);
// Motion matching with a feature database built from every clip of `model`.
Result<std::unique_ptr<policy::EvalSubject>> make_matching_subject(
    const CharacterModel& model, const std::string& skeleton_name,
    const anima::matching::MatchingParams& params = {},
    const matching::MatchBuildOptions& build = {});
// Motion matching from a pack's MTCH section (with its SKEL, CLIP and ROLE sections).
Result<std::unique_ptr<policy::EvalSubject>> make_matching_subject(
    const Pack& pack, const anima::matching::MatchingParams& params = {});

}  // namespace anima::bake::baselines
