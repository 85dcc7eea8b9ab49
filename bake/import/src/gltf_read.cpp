// Bounds-checked glTF accessor reading and node transforms (see gltf_internal.h). tinygltf parses
// the JSON but leaves most cross-references unchecked, so every index, offset and length is
// verified here before a byte is read.
#include <cmath>
#include <cstring>

#include "gltf_internal.h"

namespace anima::bake::gltf {
namespace {

constexpr size_t kMaxUnbackedValues = size_t(1) << 22;

int component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

int component_bytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

double read_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<int8_t>(*p);
      return normalized ? std::fmax(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::fmax(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? v / 4294967295.0 : v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// The bytes of buffer view `index`, checked against its buffer.
Result<std::pair<const unsigned char*, size_t>> view_bytes(const tinygltf::Model& model, int index,
                                                           const std::string& what) {
  if (index < 0 || static_cast<size_t>(index) >= model.bufferViews.size()) {
    return make_error(what + ": bufferView " + std::to_string(index) + " does not exist (" +
                      std::to_string(model.bufferViews.size()) + " buffer views)");
  }
  const tinygltf::BufferView& view = model.bufferViews[index];
  if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model.buffers.size()) {
    return make_error(what + ": bufferView " + std::to_string(index) + " names buffer " +
                      std::to_string(view.buffer) + ", which does not exist");
  }
  const size_t size = model.buffers[view.buffer].data.size();
  if (view.byteOffset > size || view.byteLength > size - view.byteOffset) {
    return make_error(what + ": bufferView " + std::to_string(index) + " range [" +
                      std::to_string(view.byteOffset) + ", " +
                      std::to_string(view.byteOffset + view.byteLength) + ") exceeds buffer " +
                      std::to_string(view.buffer) + " of " + std::to_string(size) + " bytes");
  }
  return std::pair{model.buffers[view.buffer].data.data() + view.byteOffset, view.byteLength};
}

}  // namespace

Result<AccessorData> read_accessor(const tinygltf::Model& model, int index, const std::string& what,
                                   unsigned allowed_component_counts) {
  const std::string who = what + ": accessor " + std::to_string(index);
  if (index < 0 || static_cast<size_t>(index) >= model.accessors.size()) {
    return make_error(who + " does not exist (" + std::to_string(model.accessors.size()) +
                      " accessors)");
  }
  const tinygltf::Accessor& a = model.accessors[index];
  const int comps = component_count(a.type);
  const int csize = component_bytes(a.componentType);
  if (comps == 0 || csize == 0) return make_error(who + " has an unknown type or componentType");
  if (comps >= 32 || !(allowed_component_counts & (1u << comps))) {
    return make_error(who + " has " + std::to_string(comps) +
                      " components per element, which this use does not accept");
  }
  if (a.type == TINYGLTF_TYPE_MAT2 || a.type == TINYGLTF_TYPE_MAT3) {
    return make_error(who + ": MAT2/MAT3 accessors are not supported");
  }
  if (a.count == 0) return make_error(who + " has count 0 (the spec requires at least 1)");
  if (a.count > kMaxAccessorValues / static_cast<size_t>(comps)) {
    return make_error(who + " has " + std::to_string(a.count) +
                      " elements, more than the limit of " +
                      std::to_string(kMaxAccessorValues / comps));
  }
  if (a.bufferView < 0 && a.count * comps > kMaxUnbackedValues) {
    // Without a buffer view the file's size does not bound the element count.
    return make_error(who + " has " + std::to_string(a.count) +
                      " elements but no bufferView; at most " +
                      std::to_string(kMaxUnbackedValues / comps) + " are accepted");
  }
  const size_t elem = static_cast<size_t>(comps) * csize;
  AccessorData out;
  out.count = a.count;
  out.components = comps;
  out.values.assign(a.count * comps, 0.0);

  if (a.bufferView >= 0) {
    auto bytes = view_bytes(model, a.bufferView, who);
    if (!bytes) return bytes.error();
    const auto [data, length] = *bytes;
    const size_t declared_stride = model.bufferViews[a.bufferView].byteStride;
    const size_t stride = declared_stride ? declared_stride : elem;
    if (stride < elem || stride % csize != 0) {
      return make_error(who + ": byteStride " + std::to_string(stride) +
                        " is smaller than an element (" + std::to_string(elem) +
                        " bytes) or not a multiple of its component size");
    }
    if (a.byteOffset % csize != 0) {
      return make_error(who + ": byteOffset " + std::to_string(a.byteOffset) +
                        " is not a multiple of the component size");
    }
    // Last element's end, computed without overflow: count <= kMaxAccessorValues and stride
    // comes from a size_t the file chose, so divide instead of multiplying.
    if (a.byteOffset > length || elem > length - a.byteOffset ||
        (a.count - 1) > (length - a.byteOffset - elem) / stride) {
      return make_error(who + ": " + std::to_string(a.count) + " elements of " +
                        std::to_string(elem) + " bytes (stride " + std::to_string(stride) +
                        ", offset " + std::to_string(a.byteOffset) + ") exceed bufferView " +
                        std::to_string(a.bufferView) + " of " + std::to_string(length) + " bytes");
    }
    for (size_t i = 0; i < a.count; ++i) {
      const unsigned char* p = data + a.byteOffset + i * stride;
      for (int c = 0; c < comps; ++c) {
        out.values[i * comps + c] = read_component(p + c * csize, a.componentType, a.normalized);
      }
    }
  } else if (!a.sparse.isSparse) {
    return make_error(who + " has neither a bufferView nor sparse values");
  }

  if (a.sparse.isSparse) {
    const int n = a.sparse.count;
    if (n < 1 || static_cast<size_t>(n) > a.count) {
      return make_error(who + ": sparse count " + std::to_string(n) + " is outside [1, " +
                        std::to_string(a.count) + "]");
    }
    const int isize = component_bytes(a.sparse.indices.componentType);
    if (a.sparse.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        a.sparse.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        a.sparse.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      return make_error(who + ": sparse indices must be unsigned byte, short or int");
    }
    auto ib = view_bytes(model, a.sparse.indices.bufferView, who + " sparse indices");
    if (!ib) return ib.error();
    auto vb = view_bytes(model, a.sparse.values.bufferView, who + " sparse values");
    if (!vb) return vb.error();
    const size_t ioff = static_cast<size_t>(std::max(0, a.sparse.indices.byteOffset));
    const size_t voff = static_cast<size_t>(std::max(0, a.sparse.values.byteOffset));
    if (ioff > ib->second || (ib->second - ioff) / isize < static_cast<size_t>(n) ||
        voff > vb->second || (vb->second - voff) / elem < static_cast<size_t>(n)) {
      return make_error(who + ": sparse indices or values exceed their buffer views");
    }
    for (int k = 0; k < n; ++k) {
      const double di = read_component(ib->first + ioff + static_cast<size_t>(k) * isize,
                                       a.sparse.indices.componentType, false);
      const size_t i = static_cast<size_t>(di);
      if (i >= a.count) {
        return make_error(who + ": sparse index " + std::to_string(i) + " is out of range (" +
                          std::to_string(a.count) + " elements)");
      }
      const unsigned char* p = vb->first + voff + static_cast<size_t>(k) * elem;
      for (int c = 0; c < comps; ++c) {
        out.values[i * comps + c] = read_component(p + c * csize, a.componentType, a.normalized);
      }
    }
  }
  for (double v : out.values) {
    if (!std::isfinite(v)) return make_error(who + " holds a non-finite value");
  }
  return out;
}

glm::dmat4 to_dmat4(const Transform& t) {
  glm::dmat4 m = glm::mat4_cast(glm::dquat(t.rotation));
  m[0] *= static_cast<double>(t.scale.x);
  m[1] *= static_cast<double>(t.scale.y);
  m[2] *= static_cast<double>(t.scale.z);
  m[3] = glm::dvec4(glm::dvec3(t.translation), 1.0);
  return m;
}

Transform decompose(const glm::dmat4& m) {
  Transform t;
  t.translation = glm::vec3(m[3]);
  glm::dvec3 c0(m[0]), c1(m[1]), c2(m[2]);
  glm::dvec3 s(glm::length(c0), glm::length(c1), glm::length(c2));
  if (glm::dot(glm::cross(c0, c1), c2) < 0.0) s.x = -s.x;
  t.scale = glm::vec3(s);
  if (std::fabs(s.x) < 1e-12 || std::fabs(s.y) < 1e-12 || std::fabs(s.z) < 1e-12) return t;
  // Gram-Schmidt keeps the rotation orthonormal when the matrix carries a little shear.
  glm::dvec3 x = c0 / s.x;
  glm::dvec3 y = c1 / s.y;
  y = glm::normalize(y - x * glm::dot(x, y));
  const glm::dvec3 z = glm::cross(x, y);
  const glm::dmat3 r(x, y, z);
  t.rotation = glm::quat(glm::normalize(glm::quat_cast(r)));
  return t;
}

Result<Transform> node_transform(const tinygltf::Model& model, int index, float unit_scale) {
  const tinygltf::Node& node = model.nodes[index];
  const std::string who = "node " + std::to_string(index);
  auto finite = [](const std::vector<double>& v) {
    for (double x : v) {
      if (!std::isfinite(x)) return false;
    }
    return true;
  };
  if (!finite(node.matrix) || !finite(node.translation) || !finite(node.rotation) ||
      !finite(node.scale)) {
    return make_error(who + " has a non-finite transform value");
  }
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) return make_error(who + ": matrix must have 16 values");
    glm::dmat4 m;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) m[c][r] = node.matrix[c * 4 + r];
    }
    if (m[0][3] != 0.0 || m[1][3] != 0.0 || m[2][3] != 0.0 || m[3][3] != 1.0) {
      return make_error(who + ": matrix is not affine (last row must be 0 0 0 1)");
    }
    Transform t = decompose(m);
    t.translation *= unit_scale;
    return t;
  }
  Transform t;
  if (!node.translation.empty()) {
    if (node.translation.size() != 3) return make_error(who + ": translation must have 3 values");
    t.translation =
        glm::vec3(node.translation[0], node.translation[1], node.translation[2]) * unit_scale;
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4) return make_error(who + ": rotation must have 4 values");
    glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double len = glm::length(q);
    if (!(len > 1e-6)) return make_error(who + ": rotation is not a unit quaternion");
    t.rotation = glm::quat(q / len);
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3) return make_error(who + ": scale must have 3 values");
    t.scale = glm::vec3(node.scale[0], node.scale[1], node.scale[2]);
  }
  return t;
}

}  // namespace anima::bake::gltf
