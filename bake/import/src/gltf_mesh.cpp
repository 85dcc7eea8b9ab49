// The skinned mesh of a glTF file: every triangle primitive of the meshes bound to skin 0, merged.
// Positions stay in the bind space glTF gives them (the mesh node's own transform does not apply
// to skinned meshes); joint indices are remapped to the skeleton order; weights are normalized;
// missing normals are computed from the triangles (area-weighted).
#include <algorithm>
#include <cmath>
#include <optional>

#include "gltf_internal.h"

namespace anima::bake::gltf {
namespace {

constexpr unsigned kScalar = 1u << 1;
constexpr unsigned kVec3 = 1u << 3;
constexpr unsigned kVec34 = (1u << 3) | (1u << 4);
constexpr unsigned kVec4 = 1u << 4;
constexpr unsigned kMat4 = 1u << 16;
// Bounds on the merged mesh, so primitives that reuse one large accessor cannot multiply it.
constexpr size_t kMaxVertices = size_t(1) << 24;
constexpr size_t kMaxIndices = size_t(1) << 26;

// Triangle list from a primitive's index stream.
std::vector<uint32_t> triangles(const std::vector<uint32_t>& idx, int mode) {
  std::vector<uint32_t> out;
  if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < idx.size(); ++i) {
      if (i % 2 == 0) {
        out.insert(out.end(), {idx[i], idx[i + 1], idx[i + 2]});
      } else {
        out.insert(out.end(), {idx[i + 1], idx[i], idx[i + 2]});
      }
    }
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 1; i + 1 < idx.size(); ++i) out.insert(out.end(), {idx[0], idx[i], idx[i + 1]});
  } else {
    out.assign(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(idx.size() / 3 * 3));
  }
  return out;
}

// Accessor values are whole numbers here (indices, joint ids) but arrive as doubles.
std::string whole(double v) {
  return v == std::floor(v) && std::fabs(v) < 1e15 ? std::to_string(static_cast<long long>(v))
                                                   : std::to_string(v);
}

class MeshReader {
 public:
  MeshReader(const tinygltf::Model& model, const std::string& source,
             const std::vector<int>& skin_to_joint, float unit_scale,
             std::vector<std::string>& warnings)
      : m_(model),
        source_(source),
        skin_to_joint_(skin_to_joint),
        scale_(unit_scale),
        warnings_(warnings) {}

  Result<void> primitive(int mesh, int p, SkinnedMesh& out);
  void finish(SkinnedMesh& out);

 private:
  Error fail(const std::string& what) const { return make_error(source_ + ": " + what); }
  void warn(const std::string& what) { warnings_.push_back(source_ + ": " + what); }
  Result<AccessorData> attribute(const tinygltf::Primitive& prim, const char* name,
                                 const std::string& who, unsigned comps, size_t count);

  const tinygltf::Model& m_;
  const std::string& source_;
  const std::vector<int>& skin_to_joint_;
  float scale_;
  std::vector<std::string>& warnings_;
  std::vector<uint8_t> has_normal_;
  bool any_color_ = false;
  bool zero_weights_ = false;
};

Result<AccessorData> MeshReader::attribute(const tinygltf::Primitive& prim, const char* name,
                                           const std::string& who, unsigned comps, size_t count) {
  const int index = prim.attributes.at(name);
  auto data = read_accessor(m_, index, who + " " + name, comps);
  if (!data) return fail(data.error().message);
  if (count != 0 && data->count != count) {
    return fail(who + ": " + name + " has " + std::to_string(data->count) +
                " elements but POSITION has " + std::to_string(count));
  }
  return data;
}

Result<void> MeshReader::primitive(int mesh, int p, SkinnedMesh& out) {
  const tinygltf::Primitive& prim = m_.meshes[mesh].primitives[p];
  const std::string who = "mesh " + std::to_string(mesh) + " primitive " + std::to_string(p);
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    warn(who + " draws points or lines (mode " + std::to_string(mode) + "); skipped");
    return {};
  }
  const auto& attrs = prim.attributes;
  if (!attrs.count("POSITION")) return fail(who + " has no POSITION attribute");
  if (!attrs.count("JOINTS_0") || !attrs.count("WEIGHTS_0")) {
    warn(who + " has no JOINTS_0/WEIGHTS_0; skipped");
    return {};
  }
  if (attrs.count("JOINTS_1")) warn(who + " has more than four influences; only JOINTS_0 is kept");
  auto pos = attribute(prim, "POSITION", who, kVec3, 0);
  if (!pos) return pos.error();
  const size_t n = pos->count;
  const size_t base = out.positions.size();
  if (base + n > kMaxVertices) {
    return fail(who + ": the skinned mesh would exceed " + std::to_string(kMaxVertices) +
                " vertices");
  }
  auto joints = attribute(prim, "JOINTS_0", who, kVec4, n);
  if (!joints) return joints.error();
  auto weights = attribute(prim, "WEIGHTS_0", who, kVec4, n);
  if (!weights) return weights.error();
  std::optional<AccessorData> normals, colors;
  if (attrs.count("NORMAL")) {
    auto r = attribute(prim, "NORMAL", who, kVec3, n);
    if (!r) return r.error();
    normals = std::move(*r);
  }
  if (attrs.count("COLOR_0")) {
    auto r = attribute(prim, "COLOR_0", who, kVec34, n);
    if (!r) return r.error();
    colors = std::move(*r);
  }
  glm::vec3 base_color(1.0f);
  if (prim.material >= 0 && static_cast<size_t>(prim.material) < m_.materials.size()) {
    const auto& f = m_.materials[prim.material].pbrMetallicRoughness.baseColorFactor;
    if (f.size() >= 3 && std::isfinite(f[0]) && std::isfinite(f[1]) && std::isfinite(f[2])) {
      base_color = glm::vec3(f[0], f[1], f[2]);
      if (base_color != glm::vec3(1.0f)) any_color_ = true;
    }
  }
  if (colors) any_color_ = true;

  std::vector<uint32_t> index_stream;
  if (prim.indices >= 0) {
    auto idx = read_accessor(m_, prim.indices, who + " indices", kScalar);
    if (!idx) return fail(idx.error().message);
    index_stream.reserve(idx->count);
    for (size_t i = 0; i < idx->count; ++i) {
      const double v = idx->values[i];
      if (v < 0 || v >= static_cast<double>(n) || v != std::floor(v)) {
        return fail(who + ": index " + std::to_string(i) + " = " + whole(v) + " is out of range (" +
                    std::to_string(n) + " vertices)");
      }
      index_stream.push_back(static_cast<uint32_t>(v));
    }
  } else {
    index_stream.resize(n);
    for (size_t i = 0; i < n; ++i) index_stream[i] = static_cast<uint32_t>(i);
  }
  const std::vector<uint32_t> tris = triangles(index_stream, mode);
  if (out.indices.size() + tris.size() > kMaxIndices) {
    return fail(who + ": the skinned mesh would exceed " + std::to_string(kMaxIndices) +
                " indices");
  }

  for (size_t v = 0; v < n; ++v) {
    out.positions.push_back(
        glm::vec3(pos->values[v * 3], pos->values[v * 3 + 1], pos->values[v * 3 + 2]) * scale_);
    glm::vec3 nrm(0.0f);
    if (normals)
      nrm =
          glm::vec3(normals->values[v * 3], normals->values[v * 3 + 1], normals->values[v * 3 + 2]);
    const float len = glm::length(nrm);
    has_normal_.push_back(len > 1e-12f);
    out.normals.push_back(len > 1e-12f ? nrm / len : glm::vec3(0.0f));
    glm::vec3 color = base_color;
    if (colors) {
      const int c = colors->components;
      color *=
          glm::vec3(colors->values[v * c], colors->values[v * c + 1], colors->values[v * c + 2]);
    }
    out.colors.push_back(color);

    glm::u16vec4 j(0);
    glm::vec4 w(0.0f);
    float sum = 0.0f;
    for (int k = 0; k < 4; ++k) {
      const double wk = weights->values[v * 4 + k];
      const double jk = joints->values[v * 4 + k];
      if (wk < 0.0) {
        return fail(who + ": vertex " + std::to_string(v) + " has a negative weight");
      }
      if (wk == 0.0) continue;  // an unused slot may hold any index
      if (jk < 0 || jk >= static_cast<double>(skin_to_joint_.size()) || jk != std::floor(jk)) {
        return fail(who + ": vertex " + std::to_string(v) + " uses joint " + whole(jk) +
                    " but skin 0 has " + std::to_string(skin_to_joint_.size()) + " joints");
      }
      j[k] = static_cast<uint16_t>(skin_to_joint_[static_cast<size_t>(jk)]);
      w[k] = static_cast<float>(wk);
      sum += w[k];
    }
    if (sum > 0.0f) {
      w /= sum;
    } else {
      zero_weights_ = true;
      w = glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
    }
    out.joints.push_back(j);
    out.weights.push_back(w);
  }
  for (uint32_t i : tris) out.indices.push_back(static_cast<uint32_t>(base) + i);
  return {};
}

void MeshReader::finish(SkinnedMesh& out) {
  if (zero_weights_) warn("some vertices have no joint weight; bound them to the root joint");
  if (!any_color_) out.colors.clear();
  // Area-weighted normals for vertices that came without one.
  std::vector<glm::vec3> accum(out.positions.size(), glm::vec3(0.0f));
  for (size_t t = 0; t + 2 < out.indices.size(); t += 3) {
    const uint32_t a = out.indices[t], b = out.indices[t + 1], c = out.indices[t + 2];
    const glm::vec3 face =
        glm::cross(out.positions[b] - out.positions[a], out.positions[c] - out.positions[a]);
    accum[a] += face;
    accum[b] += face;
    accum[c] += face;
  }
  for (size_t v = 0; v < out.positions.size(); ++v) {
    if (has_normal_[v]) continue;
    const float len = glm::length(accum[v]);
    out.normals[v] = len > 1e-20f ? accum[v] / len : glm::vec3(0.0f, 1.0f, 0.0f);
  }
}

}  // namespace

Result<void> import_skinned_mesh(const tinygltf::Model& model, const std::string& source,
                                 const std::vector<int>& skin_to_joint, float unit_scale,
                                 std::vector<glm::mat4> inverse_bind,
                                 std::vector<std::string>& warnings,
                                 std::optional<SkinnedMesh>& out) {
  std::vector<int> meshes;
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    const tinygltf::Node& node = model.nodes[i];
    if (node.skin != 0 || node.mesh < 0) continue;
    if (static_cast<size_t>(node.mesh) >= model.meshes.size()) {
      return make_error(source + ": node " + std::to_string(i) + " uses mesh " +
                        std::to_string(node.mesh) + ", which does not exist");
    }
    if (std::find(meshes.begin(), meshes.end(), node.mesh) == meshes.end())
      meshes.push_back(node.mesh);
  }
  if (meshes.empty()) return {};

  const tinygltf::Skin& skin = model.skins[0];
  if (skin.inverseBindMatrices >= 0) {
    auto ibm = read_accessor(model, skin.inverseBindMatrices, "skin 0 inverseBindMatrices", kMat4);
    if (!ibm) return make_error(source + ": " + ibm.error().message);
    if (ibm->count < skin.joints.size()) {
      return make_error(source + ": skin 0 has " + std::to_string(ibm->count) +
                        " inverse bind matrices for " + std::to_string(skin.joints.size()) +
                        " joints");
    }
    for (size_t k = 0; k < skin.joints.size(); ++k) {
      glm::mat4 m;
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) m[c][r] = static_cast<float>(ibm->values[k * 16 + c * 4 + r]);
      }
      m[3] = glm::vec4(glm::vec3(m[3]) * unit_scale, m[3][3]);
      inverse_bind[skin_to_joint[k]] = m;
    }
  } else {
    for (size_t k = 0; k < skin.joints.size(); ++k)
      inverse_bind[skin_to_joint[k]] = glm::mat4(1.0f);
  }

  SkinnedMesh mesh;
  mesh.name = model.meshes[meshes[0]].name.empty() ? "mesh" : model.meshes[meshes[0]].name;
  MeshReader reader(model, source, skin_to_joint, unit_scale, warnings);
  for (int mi : meshes) {
    for (size_t p = 0; p < model.meshes[mi].primitives.size(); ++p) {
      if (auto r = reader.primitive(mi, static_cast<int>(p), mesh); !r) return r;
    }
  }
  if (mesh.positions.empty() || mesh.indices.empty()) {
    warnings.push_back(source + ": the skinned mesh has no triangles; imported without a mesh");
    return {};
  }
  reader.finish(mesh);
  mesh.inverse_bind = std::move(inverse_bind);
  if (auto r = mesh.validate(static_cast<int>(mesh.inverse_bind.size())); !r) {
    return make_error(source + ": " + r.error().message);
  }
  out = std::move(mesh);
  return {};
}

}  // namespace anima::bake::gltf
