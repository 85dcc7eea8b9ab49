#include "anima/core/mesh.h"

#include <cmath>

namespace anima {

Result<void> SkinnedMesh::validate(int joint_count) const {
  const std::string who = "mesh '" + name + "'";
  const size_t n = positions.size();
  if (n == 0) return make_error(who + ": no vertices");
  if (normals.size() != n || joints.size() != n || weights.size() != n ||
      (!colors.empty() && colors.size() != n)) {
    return make_error(who + ": vertex attribute arrays have different lengths");
  }
  if (indices.empty() || indices.size() % 3 != 0) {
    return make_error(who + ": index count " + std::to_string(indices.size()) +
                      " is not a non-zero multiple of 3");
  }
  for (size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] >= n) {
      return make_error(who + ": index " + std::to_string(i) + " = " + std::to_string(indices[i]) +
                        " is out of range (" + std::to_string(n) + " vertices)");
    }
  }
  if (inverse_bind.size() != static_cast<size_t>(joint_count)) {
    return make_error(who + ": " + std::to_string(inverse_bind.size()) +
                      " inverse bind matrices for " + std::to_string(joint_count) + " joints");
  }
  for (size_t v = 0; v < n; ++v) {
    float sum = 0.0f;
    for (int k = 0; k < 4; ++k) {
      if (joints[v][k] >= joint_count) {
        return make_error(who + ": vertex " + std::to_string(v) + " references joint " +
                          std::to_string(joints[v][k]) + " of " + std::to_string(joint_count));
      }
      if (!std::isfinite(weights[v][k]) || weights[v][k] < 0.0f) {
        return make_error(who + ": vertex " + std::to_string(v) + " has an invalid weight");
      }
      sum += weights[v][k];
    }
    if (std::fabs(sum - 1.0f) > 1e-3f) {
      return make_error(who + ": vertex " + std::to_string(v) + " weights sum to " +
                        std::to_string(sum));
    }
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(positions[v][k]) || !std::isfinite(normals[v][k]) ||
          (!colors.empty() && !std::isfinite(colors[v][k]))) {
        return make_error(who + ": vertex " + std::to_string(v) + " is not finite");
      }
    }
  }
  for (size_t j = 0; j < inverse_bind.size(); ++j) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) {
        if (!std::isfinite(inverse_bind[j][c][r])) {
          return make_error(who + ": inverse bind matrix of joint " + std::to_string(j) +
                            " is not finite");
        }
      }
    }
  }
  return {};
}

}  // namespace anima
