// Internal to the glTF importer: bounds-checked accessor reading and node transforms over a
// tinygltf::Model. Included only by bake/import/src/*.cpp (it pulls in tiny_gltf.h).
#pragma once

#include <tiny_gltf.h>

#include <optional>
#include <string>
#include <vector>

#include "anima/core/mesh.h"
#include "anima/core/result.h"
#include "anima/core/transform.h"

namespace anima::bake::gltf {

// Values of one accessor, converted to double (normalized integers mapped to [0, 1] or [-1, 1]
// as the spec says), sparse substitution applied. values.size() == count * components.
struct AccessorData {
  std::vector<double> values;
  size_t count = 0;
  int components = 0;
};

// Largest number of values (count * components) one accessor may produce.
inline constexpr size_t kMaxAccessorValues = size_t(1) << 26;

// Reads accessor `index` after checking every index, offset, stride and length against the
// buffers. `what` names the use in errors ("accessor 4 (POSITION of mesh 0 primitive 1)").
// `allowed_component_counts` has bit n set when an element of n components is acceptable (SCALAR
// 1, VEC3 3, VEC4 4, MAT4 16).
Result<AccessorData> read_accessor(const tinygltf::Model& model, int index, const std::string& what,
                                   unsigned allowed_component_counts);

// The node's local transform: TRS properties, or its matrix decomposed into TRS. Checks lengths
// and finiteness. Translation multiplied by `unit_scale`.
Result<Transform> node_transform(const tinygltf::Model& model, int node, float unit_scale);

// Matrix (column-major, exact) to TRS: scale from column lengths (x negated for a mirroring
// matrix), rotation from the orthonormalized columns. Shear is lost.
Transform decompose(const glm::dmat4& m);
glm::dmat4 to_dmat4(const Transform& t);

// The primitives of every mesh instanced by a node with skin 0, merged into one SkinnedMesh (left
// empty when there is none). skin_to_joint maps skin 0's joint list to skeleton joints;
// inverse_bind holds one matrix per skeleton joint, already filled for joints that are not skin
// joints; the skin's own matrices (reordered) fill the rest.
Result<void> import_skinned_mesh(const tinygltf::Model& model, const std::string& source,
                                 const std::vector<int>& skin_to_joint, float unit_scale,
                                 std::vector<glm::mat4> inverse_bind,
                                 std::vector<std::string>& warnings,
                                 std::optional<SkinnedMesh>& out);

}  // namespace anima::bake::gltf
