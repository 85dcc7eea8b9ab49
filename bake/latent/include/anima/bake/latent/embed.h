// `anima-bake embed` as a library call: clips -> dataset -> trained latent model -> the runtime
// model description, with everything the runtime needs precomputed (docs/latent-model.md).
//
// Pose channels whose standard deviation (velocity channels whose RMS) is below
// channel_epsilon are not modelled: for such a channel N ln w - ½ w² zᵀK⁻¹z has no maximum.
// The precomputation after training is O(N³) (three Cholesky factorisations and inverses).
// Options are settable by key (set_embed_option), shared by the manifest and the command line;
// embed_option_help() lists every key with its default.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/bake/latent/dataset.h"
#include "anima/bake/latent/objective.h"
#include "anima/bake/latent/train.h"
#include "anima/core/clip.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"
#include "anima/latent/model.h"

namespace anima::bake {
class PackWriter;
}

namespace anima::bake::latent {

struct EmbedOptions {
  DatasetOptions dataset;
  ObjectiveOptions objective;
  InitOptions init;
  TrainOptions train;
  bool scale_diffusion_with_n = false;  // β <- β N / 400 (GPCM's scale_beta)
  bool scale_weight_with_n = false;     // w_c <- w_c 250000 / N² (GPCM's scale_weight)
  int sparse_points = 64;               // inducing points of the sparse predictor (0: none)
  double channel_epsilon = 1e-6;
};

// "locomotion": latent_dim 4, mirroring on, clip-centred initialisation. "strikes": latent_dim 5,
// mirroring off, plain PCA initialisation (Levine et al. 2012 §7).
Result<void> apply_embed_preset(EmbedOptions& options, std::string_view preset);
// key=value, e.g. "latent_dim" "5", "connectivity_weight" "0.1", "mirror" "true".
Result<void> set_embed_option(EmbedOptions& options, std::string_view key, std::string_view value);
// One line per key: "key (default): meaning".
std::string embed_option_help();
// Every key set_embed_option accepts, in embed_option_help() order.
std::vector<std::string> embed_option_keys();

struct Embedding {
  Dataset dataset;
  ObjectiveOptions objective;  // as used (after the N scaling switches)
  std::vector<int> pose_channels;
  std::vector<int> velocity_channels;
  TrainResult train;
  ConnectivityStats connectivity;
  anima::latent::LatentModelDesc model;
  double precompute_seconds = 0.0;
};

Result<Embedding> embed(const Skeleton& skeleton, std::string skeleton_name,
                        std::span<const Clip> clips, const EmbedOptions& options);

// The runtime description from a trained parameter vector (used by embed; public for tests).
Result<anima::latent::LatentModelDesc> build_model_desc(
    const Dataset& dataset, const std::vector<int>& pose_channels,
    const std::vector<int>& velocity_channels, const ObjectiveOptions& objective,
    std::span<const double> params, int sparse_points, std::string skeleton_name);

// The embed report: options, per-term objective values before and after, iterations, wall
// time, stop reason, hyperparameters, connectivity statistics, clips (JSON object text).
std::string embedding_report_json(const Embedding& e);

// LATM v1 payload (what anima::latent::decode_latent_model reads) and a PackWriter helper.
std::vector<std::byte> encode_latent_model(const anima::latent::LatentModelDesc& desc);
Result<void> add_latent_model(PackWriter& writer, std::string name,
                              const anima::latent::LatentModelDesc& desc);

}  // namespace anima::bake::latent
