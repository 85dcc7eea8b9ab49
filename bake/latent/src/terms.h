// Internal: the objective's terms on Eigen matrices (bake/latent/src only; never installed).
//
// Each term returns its value and, when the gradient pointers are non-null, *adds* its gradient
// to them, so the caller sums terms into one buffer. Hyperparameter gradients are with respect to
// their logarithms. A term returns false when its kernel matrix is not positive definite.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "anima/bake/latent/objective.h"

namespace anima::bake::latent::detail {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

// Row indices derived from the segments.
struct Structure {
  std::vector<int> velocity_t;  // velocity row r pairs frames (t - 1, t), t = velocity_t[r]
  std::vector<int> dynamics_t;  // dynamics row r predicts x_t from x_{t-1}, x_{t-2}
  std::vector<int> first_frames;  // first two frames of each segment (fewer for short ones)
  std::vector<int> segment_of;    // frame -> segment index
};
Structure make_structure(const std::vector<Segment>& segments, int frame_count);

// Gaussian-process marginal likelihood -1/2 tr(K⁻¹ Z Zᵀ) - d/2 ln|K| for the columns of Z, with
// dL/dK = 1/2 (K⁻¹ Z Zᵀ K⁻¹ - d K⁻¹) and the column inner products z_kᵀ K⁻¹ z_k.
struct GpMarginal {
  double value = 0.0;
  Mat dK;       // filled when gradients are wanted
  Mat alpha;    // K⁻¹ Z
  Vec inner;    // per column
};
bool gp_marginal(const Mat& K, const Mat& Z, bool want_gradient, GpMarginal& out);

// An uninitialised rows x cols matrix whose storage the kernel backs with transparent huge pages
// where it can (madvise before the first touch; Linux, for blocks of 4 MB or more). Every
// evaluation allocates and frees several N x N matrices, and with 4 KB pages faulting them in
// again was 10-20 % of the CPU at N = 1,773 (docs/benchmarks.md).
Mat fresh_matrix(Eigen::Index rows, Eigen::Index cols);

// Squared Euclidean distances between the rows of A.
Mat squared_distances(const Mat& A);

// For rows grouped into segments (seg[i]) with squared distances D2: the fraction of rows whose
// nearest row (leaving out their own segment's rows within ±ConnectivityStats::kNearWindow)
// belongs to another segment, and the smallest and mean distance from a row to another segment,
// in units of the mean distance between consecutive rows of one segment. All 0 with one segment.
void cross_segment_geometry(const Mat& D2, const std::vector<int>& seg, double& nearest_fraction,
                            double& gap_min, double& gap_mean);

// L_Y + ... for the pose GP; la = ln α, lw = ln W.
bool pose_term(const Mat& X, const double la[3], const Mat& Y, const Vec& lw, double& value,
               Mat* gX, double* gla, Vec* glw);

bool velocity_term(const Mat& X, const Structure& s, const double lb[4], const Mat& Ydot,
                   const Vec& lwv, double& value, Mat* gX, double* glb, Vec* glwv);

bool dynamics_term(const Mat& X, const Structure& s, const ObjectiveOptions& o, double& value,
                   Mat* gX);

struct ConnectivityInfo {
  Mat kd;  // filled when requested
  int significant = 0;
  double eig_seconds = 0.0;
};
bool connectivity_term(const Mat& X, const Structure& s, const ObjectiveOptions& o,
                       double& value, Mat* gX, ConnectivityInfo* info);

}  // namespace anima::bake::latent::detail
