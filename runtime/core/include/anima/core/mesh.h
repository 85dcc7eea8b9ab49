// SkinnedMesh: triangle mesh bound to a skeleton with up to four joint influences per vertex.
//
// Contract: positions, normals, joints and weights have one entry per vertex; indices are a
// triangle list (size divisible by 3) with every index < vertex count; joint indices are
// < skeleton joint count; weights are finite, non-negative and sum to 1 within 1e-3;
// inverse_bind has one matrix per skeleton joint (model space at bind time -> joint space).
// Vertex colours are optional (empty or one per vertex, linear RGB).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "anima/core/result.h"
#include "anima/core/transform.h"

namespace anima {

struct SkinnedMesh {
  std::string name;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec3> colors;
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  std::vector<uint32_t> indices;
  std::vector<glm::mat4> inverse_bind;

  size_t vertex_count() const { return positions.size(); }
  // Checks every rule above against a skeleton of `joint_count` joints.
  Result<void> validate(int joint_count) const;
};

}  // namespace anima
