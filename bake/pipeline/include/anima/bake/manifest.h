// Content manifests: JSON files describing what to bake, expanded into hermetic bake steps.
//
// A manifest (schema in docs/content-pipeline.md) lists characters (authored by a program built
// into anima-bake, or imported from a BVH/glTF file), clip sets (clips selected from a character,
// optionally resampled and mirrored, or foot-skate cleaned: kind "cleanup") and models (kind "embed": a latent motion model trained by
// `anima-bake embed` on a character's or clip set's clips; every kind not registered in
// bake/pipeline/src/manifest.cpp is an error). plan_content() validates the
// manifest and expands each entry into one BakeStep: exactly one output file, the input files it
// reads (source files and other steps' outputs) and the anima-bake command line that makes it.
// The same expansion feeds `anima-bake build` and the CMake function anima_add_content(), so a
// build system schedules exactly the steps the tool would run.
//
// Errors are one line, "<manifest>: <JSON path>: <what was expected>", e.g.
// "content/anima.json: characters[0].source: expected 'author' or 'file', got 'authr'".
// Input is untrusted and bounded: manifests over kMaxManifestBytes, nested deeper than
// kMaxManifestDepth or with more than kMaxManifestEntries entries are refused. Planning reads the
// manifest and checks that declared input files exist; it writes nothing. Paths in a plan are
// absolute and lexically normal, so the same manifest gives the same steps from any folder.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/result.h"

namespace anima::bake {

inline constexpr int kManifestVersion = 1;
inline constexpr size_t kMaxManifestBytes = size_t(4) << 20;
inline constexpr int kMaxManifestDepth = 32;
inline constexpr size_t kMaxManifestEntries = 10000;
// The manifest read when plan_content() is given a folder.
inline constexpr const char* kDefaultManifestName = "anima.json";

// The keys a models[] "policy" entry accepts in its "options" object: exactly the keys of
// `anima-bake policy --options` / --set (bake/policy/src/options.cpp; a test keeps them equal).
inline constexpr std::string_view kPolicyOptionKeys[] = {
    "discount", "rho", "c_x", "c_y", "kappa", "neighbours", "step_floor", "grid",
    "velocity_weight", "velocity_scale", "max_sweeps", "tolerance", "refine_steps", "rollouts",
    "rollout_steps", "task_change_steps", "new_samples", "em_iterations", "em_width", "refine_max_variance",
    "pose_degree", "pose_radius", "pose_radius_quantile", "pose_radius_margin", "pose_anchors", "pose_oversample", "threads",
    "seed", "joint", "strike_kappa", "strike_speed", "strike_speed_fraction", "distance_grid",
    "distance_min", "distance_max", "angle_grid", "angle_range", "quality_reference",
    "rollout_predictor",
};

// The keys a clip_sets[] "cleanup" entry accepts in its "options" object, each the
// `anima-bake cleanup` flag of that name with dashes for underscores (a test keeps them in step).
inline constexpr std::string_view kCleanupOptionKeys[] = {
    "ground", "contact_height", "contact_speed", "release_speed", "release_cone", "blend_out",
};

// The keys a models[] "matching" entry accepts in its "options" object, each the
// `anima-bake match-db` flag of that name with dashes for underscores (a test keeps them in step):
// numbers rate, drop_first; joint names left_foot, right_foot, hip; weights an array of 5 numbers.
inline constexpr std::string_view kMatchingOptionKeys[] = {
    "rate", "drop_first", "left_foot", "right_foot", "hip", "weights",
};

// The keys a models[] "embed" entry accepts in its "options" object: exactly the keys of
// `anima-bake embed --options` / --set (bake/latent/src/embed.cpp; a test keeps them equal). The
// planner is built without the latent code, so it checks key names and value types only.
inline constexpr std::string_view kEmbedOptionKeys[] = {
    "latent_dim",
    "mirror",
    "connectivity_weight",
    "connectivity_power",
    "diffusion_rate",
    "kd_clamp",
    "distance_epsilon",
    "neighbor_bonus",
    "scale_diffusion_with_n",
    "scale_weight_with_n",
    "dynamics_gamma",
    "dynamics_input",
    "velocity_term",
    "dynamics_term",
    "first_frames_variance",
    "iterations",
    "gradient_tolerance",
    "function_tolerance",
    "max_seconds",
    "seed",
    "init_scale",
    "init_jitter",
    "init_clip_centred",
    "sample_rate",
    "max_frames",
    "sparse_points",
    "channel_epsilon",
    "threads",
};

struct BakeStep {
  std::string id;                   // "<kind> <name>", e.g. "author humanoid"; unique in a plan
  std::string entry;                // the manifest entry's JSON path, e.g. "characters[0]"
  std::string output;               // the one file the step writes (absolute)
  std::vector<std::string> inputs;  // every file the step reads (absolute), declared order
  std::vector<std::string> args;    // anima-bake arguments, subcommand first
  std::vector<size_t> deps;         // indices of earlier steps whose outputs are in `inputs`
};

struct PlanOptions {
  // Folder that "$motiondata/..." paths resolve against. Empty: entries that use such paths (and
  // entries depending on them) are skipped, which keeps default content hermetic.
  std::string motiondata_dir;
};

struct ContentPlan {
  std::string manifest;              // the manifest path as named in messages
  std::vector<BakeStep> steps;       // topological order: a step's deps precede it
  std::vector<std::string> skipped;  // "characters[1] 'cmu_walk' (needs motion data)"
};

// `content` is a manifest file or a folder holding anima.json. Relative input paths resolve
// against the manifest's folder; entry NAME writes <out_dir>/NAME.anpk.
Result<ContentPlan> plan_content(const std::string& content, const std::string& out_dir,
                                 const PlanOptions& options = {});
// The same from manifest text; `source` names it in errors, `base_dir` resolves relative paths.
Result<ContentPlan> plan_manifest(std::string_view text, std::string_view source,
                                  const std::string& base_dir, const std::string& out_dir,
                                  const PlanOptions& options = {});

// Step lists for humans (text), build farms (json: {"anima_steps": 1, "steps": [...]}) and CMake
// (a script of anima_add_bake_step() calls that ends by setting ANIMA_CONTENT_OUTPUTS; see
// cmake/AnimaBake.cmake). The cmake format refuses strings it cannot quote (';', "]==]").
enum class StepListFormat { kText, kJson, kCmake };
Result<StepListFormat> parse_step_list_format(std::string_view name);
Result<std::string> format_steps(const ContentPlan& plan, StepListFormat format);

}  // namespace anima::bake
