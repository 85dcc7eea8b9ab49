// Latent motion model: the trained GPLVM of Levine et al. 2012 §4 as the runtime reads it.
//
// LatentModelDesc is the editable description `anima-bake embed` fills (docs/latent-model.md):
// latent points X, and for each of the three Gaussian processes (pose, velocity, dynamics) the
// precomputed weights K⁻¹ Z and inverse kernel K⁻¹ that make a prediction O(N) for the mean
// and O(N²) for the variance. LatentModel::create checks every rule (sizes, index ranges,
// positive hyperparameters, finite values) and builds the immutable model, deriving the velocity
// and dynamics GP inputs from X. read_latent_model() decodes a pack's LATM section, checking every
// count against the section size before it allocates; errors read
// "section LATM 'name': <what> at byte <offset>".
//
// Kernels (hyperparameters as in the paper; α3 and β4 are noise precisions):
//   pose      k(x, x')  = α1 exp(-α2/2 |x - x'|²)                       (+ 1/α3 on K's diagonal)
//   velocity  k(x, ẋ; x', ẋ') = β1 ẋᵀẋ' exp(-β2/2 |x - x'|² - β3/2 |ẋ - ẋ'|²)  (+ 1/β4)
//   dynamics  k(u, u') = γ1 exp(-γ2/2 |u - u'|²), u = [x_{t-1}, x_{t-2}] or [x_{t-1}, ẋ_{t-1}]
//             (+ γ3, a noise variance)
// Numbers are doubles: K⁻¹ of a GP with small noise is ill-conditioned and the variance
// k(x,x) - kᵀK⁻¹k cancels, which float32 cannot represent. Immutable and thread-safe once built.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/pack.h"
#include "anima/core/result.h"
#include "anima/core/section_registry.h"

namespace anima::latent {

inline constexpr uint32_t kSectionLatentModel = fourcc("LATM");
// Section versions are never reused. 1: first release.
inline constexpr uint16_t kLatentModelSectionVersion = 1;
inline constexpr int kMaxLatentDim = 16;
inline constexpr int kMaxLatentFrames = 20000;

enum class DynamicsInput : int32_t { kPreviousTwo = 0, kPreviousVelocity = 1 };

struct LatentClipRange {
  std::string name;
  int32_t start = 0;  // first frame (row of X)
  int32_t count = 0;
  bool mirrored = false;
};

struct LatentModelDesc {
  std::string skeleton;  // name of the SKEL section the poses belong to
  int32_t joint_count = 0;
  int32_t latent_dim = 0;
  float sample_rate = 30.0f;
  std::vector<double> x;  // frame_count x latent_dim, row-major
  std::vector<LatentClipRange> clips;  // tile [0, frame_count) in order

  // Pose GP. Channels of the pose vector (pose_vector.h) that varied in the data are modelled;
  // the others are constant at pose_mean.
  std::vector<double> pose_mean;       // pose_vector_size(joint_count)
  std::vector<int32_t> pose_channels;  // increasing indices of modelled channels
  std::vector<double> pose_scale;      // W, one per modelled channel
  double alpha[3] = {1.0, 1.0, 100.0};
  std::vector<double> pose_weights;  // frame_count x channels: K⁻¹ (Y - b) W W⁻¹ = K⁻¹ (Y - b)
  std::vector<double> pose_kinv;     // frame_count x frame_count
  double mu_sigma = 0.0;             // mean of s²(x_i) over the training points

  // Velocity GP over consecutive frames (t - 1, t) of one clip; not centred.
  std::vector<int32_t> velocity_frames;    // t per row, rows = velocity_frames.size()
  std::vector<int32_t> velocity_channels;  // modelled channels of the velocity vector
  std::vector<double> velocity_scale;      // W_Ẏ
  double beta[4] = {1.0, 1.0, 1.0, 100.0};
  std::vector<double> velocity_weights;  // rows x channels: K⁻¹ Ẏ
  std::vector<double> velocity_kinv;     // rows x rows

  // Second-order dynamics GP; rows predict x_t for t = dynamics_frames[r].
  DynamicsInput dynamics_input = DynamicsInput::kPreviousTwo;
  double gamma[3] = {0.005, 0.5, 1e-4};
  std::vector<int32_t> dynamics_frames;
  std::vector<double> dynamics_weights;  // rows x latent_dim: K⁻¹ X_out
  std::vector<double> dynamics_kinv;     // rows x rows

  // Optional sparse pose predictor (subset of regressors over m inducing points; m = 0: none).
  std::vector<double> sparse_points;   // m x latent_dim
  std::vector<double> sparse_weights;  // m x pose channels
  std::vector<double> sparse_vinv;     // m x m: K_mm⁻¹ - Σ, for the variance

  int frame_count() const { return latent_dim > 0 ? static_cast<int>(x.size()) / latent_dim : 0; }
};

class LatentModel {
 public:
  LatentModel() = default;
  static Result<LatentModel> create(LatentModelDesc desc);

  const LatentModelDesc& desc() const { return desc_; }
  int latent_dim() const { return desc_.latent_dim; }
  int frame_count() const { return n_; }
  int joint_count() const { return desc_.joint_count; }
  int pose_dim() const { return static_cast<int>(desc_.pose_mean.size()); }
  int velocity_dim() const { return velocity_dim_; }
  int velocity_rows() const { return static_cast<int>(desc_.velocity_frames.size()); }
  int dynamics_rows() const { return static_cast<int>(desc_.dynamics_frames.size()); }
  int sparse_count() const { return static_cast<int>(desc_.sparse_points.size()) / desc_.latent_dim; }
  std::span<const double> latent_point(int frame) const;
  // Noise variances of the three GPs: 1/α3, 1/β4, γ3.
  double pose_noise() const { return 1.0 / desc_.alpha[2]; }
  double velocity_noise() const { return 1.0 / desc_.beta[3]; }
  double dynamics_noise() const { return desc_.gamma[2]; }

  // Derived inputs (row-major): velocity rows (x_t, x_t - x_{t-1}), dynamics rows u.
  std::span<const double> velocity_positions() const { return vel_pos_; }
  std::span<const double> velocity_steps() const { return vel_step_; }
  std::span<const double> dynamics_inputs() const { return dyn_u_; }
  // Per pose channel: 1/W² for modelled channels, 0 for constant ones (variance = s² · this).
  std::span<const double> pose_variance_scale() const { return pose_var_scale_; }
  // W (g_y(x_i) - b) over the modelled channels for every training frame (frames x channels).
  std::span<const double> frame_reconstructions() const { return recon_; }

 private:
  LatentModelDesc desc_;
  int n_ = 0;
  int velocity_dim_ = 0;
  std::vector<double> vel_pos_, vel_step_, dyn_u_, pose_var_scale_, recon_;
};

// Section payload decoder, reading through the shared anima::PayloadReader (anima/core/payload.h).
// The bake side's encoder (anima/bake/latent_section.h, through anima::bake::PayloadWriter)
// writes exactly this; layout in docs/latent-model.md and docs/pack-format.md.
Result<LatentModel> decode_latent_model(const PackSection& section);
// An empty name selects the first LATM section.
Result<LatentModel> read_latent_model(const Pack& pack, std::string_view name = {});

// The latent module's section kinds (LATM v1) for a SectionRegistry
// (anima::default_section_registry() in anima/registry/registry.h lists them).
std::span<const SectionKind> section_kinds();

}  // namespace anima::latent
