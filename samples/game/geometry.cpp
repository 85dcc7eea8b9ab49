#include "geometry.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <tuple>

#include "anima/core/pose.h"

namespace game {
namespace {

constexpr float kPi = 3.14159265358979f;

void add_quad(MeshData& m, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
}

// Unit-ish basis with `dir` as its y axis.
void basis(const glm::vec3& dir, glm::vec3& x, glm::vec3& z) {
  const glm::vec3 ref = std::fabs(dir.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  x = glm::normalize(glm::cross(ref, dir));
  z = glm::cross(x, dir);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A capsule-like solid from a to b: rings of `seg` vertices on a tapered tube with rounded ends.
void add_capsule(MeshData& m, const glm::vec3& a, const glm::vec3& b, float ra, float rb,
                 uint32_t color, uint16_t joint) {
  const glm::vec3 axis = b - a;
  const float len = glm::length(axis);
  if (len < 1e-5f) return;
  const glm::vec3 dir = axis / len;
  glm::vec3 x, z;
  basis(dir, x, z);
  constexpr int kSeg = 8;
  constexpr int kCap = 2;  // rings per hemisphere
  // Ring parameters: (position along axis, radius, normal tilt)
  struct Ring {
    glm::vec3 centre;
    float radius;
    float tilt;  // normal's axis component
  };
  std::vector<Ring> rings;
  for (int i = kCap; i >= 1; --i) {
    const float ang = 0.5f * kPi * i / kCap;
    rings.push_back({a - dir * (ra * std::sin(ang)), ra * std::cos(ang), -std::sin(ang)});
  }
  rings.push_back({a, ra, 0.0f});
  rings.push_back({b, rb, 0.0f});
  for (int i = 1; i <= kCap; ++i) {
    const float ang = 0.5f * kPi * i / kCap;
    rings.push_back({b + dir * (rb * std::sin(ang)), rb * std::cos(ang), std::sin(ang)});
  }
  const uint32_t base = static_cast<uint32_t>(m.vertices.size());
  Vertex tip_a, tip_b;
  tip_a.position = a - dir * ra;
  tip_a.normal = -dir;
  tip_b.position = b + dir * rb;
  tip_b.normal = dir;
  for (const Ring& r : rings) {
    for (int s = 0; s < kSeg; ++s) {
      const float t = 2.0f * kPi * s / kSeg;
      const glm::vec3 radial = std::cos(t) * x + std::sin(t) * z;
      Vertex v;
      v.position = r.centre + radial * r.radius;
      v.normal =
          glm::normalize(radial * std::sqrt(std::max(0.0f, 1.0f - r.tilt * r.tilt)) + dir * r.tilt);
      v.color = color;
      v.joints = glm::u16vec4(joint, 0, 0, 0);
      m.vertices.push_back(v);
    }
  }
  tip_a.color = tip_b.color = color;
  tip_a.joints = tip_b.joints = glm::u16vec4(joint, 0, 0, 0);
  const uint32_t ia = static_cast<uint32_t>(m.vertices.size());
  m.vertices.push_back(tip_a);
  const uint32_t ib = static_cast<uint32_t>(m.vertices.size());
  m.vertices.push_back(tip_b);
  const int n_rings = static_cast<int>(rings.size());
  for (int r = 0; r + 1 < n_rings; ++r) {
    for (int s = 0; s < kSeg; ++s) {
      const uint32_t i0 = base + r * kSeg + s, i1 = base + r * kSeg + (s + 1) % kSeg;
      const uint32_t j0 = i0 + kSeg, j1 = i1 + kSeg;
      // Rings go from a to b; (x, z, dir) is right-handed, so this winding faces outwards.
      m.indices.insert(m.indices.end(), {i0, j1, i1, i0, j0, j1});
    }
  }
  for (int s = 0; s < kSeg; ++s) {
    const uint32_t i0 = base + s, i1 = base + (s + 1) % kSeg;
    m.indices.insert(m.indices.end(), {ia, i0, i1});
    const uint32_t k0 = base + (n_rings - 1) * kSeg + s,
                   k1 = base + (n_rings - 1) * kSeg + (s + 1) % kSeg;
    m.indices.insert(m.indices.end(), {ib, k1, k0});
  }
}

}  // namespace

uint32_t pack_color(const glm::vec3& c) {
  auto q = [](float v) {
    return static_cast<uint32_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
  };
  return q(c.x) | q(c.y) << 8 | q(c.z) << 16 | 0xff000000u;
}

MeshData make_ground(float h) {
  MeshData m;
  for (auto [x, z] : {std::pair{-h, -h}, std::pair{-h, h}, std::pair{h, h}, std::pair{h, -h}}) {
    Vertex v;
    v.position = {x, 0.0f, z};
    v.normal = {0, 1, 0};
    m.vertices.push_back(v);
  }
  add_quad(m, 0, 1, 2, 3);
  return m;
}

MeshData make_cylinder(float radius, float height, int segments, const glm::vec3& a,
                       const glm::vec3& b, float stripe, bool caps) {
  MeshData m;
  segments = std::max(segments, 3);
  const int bands = stripe > 0.0f ? std::max(1, static_cast<int>(std::ceil(height / stripe))) : 1;
  for (int band = 0; band < bands; ++band) {
    const float y0 = height * band / bands, y1 = height * (band + 1) / bands;
    const uint32_t col = pack_color(band % 2 == 0 ? a : b);
    const uint32_t base = static_cast<uint32_t>(m.vertices.size());
    for (int s = 0; s <= segments; ++s) {
      const float t = 2.0f * kPi * s / segments;
      const glm::vec3 n(std::sin(t), 0.0f, std::cos(t));
      for (float y : {y0, y1}) {
        Vertex v;
        v.position = n * radius + glm::vec3(0, y, 0);
        v.normal = n;
        v.color = col;
        m.vertices.push_back(v);
      }
    }
    for (int s = 0; s < segments; ++s) {
      const uint32_t i = base + 2 * s;
      add_quad(m, i, i + 2, i + 3, i + 1);
    }
  }
  // Top and bottom caps.
  for (float y : {0.0f, height}) {
    if (!caps) break;
    const glm::vec3 n(0, y > 0 ? 1.0f : -1.0f, 0);
    const uint32_t col = pack_color(y > 0 ? ((bands - 1) % 2 == 0 ? a : b) : a);
    const uint32_t centre = static_cast<uint32_t>(m.vertices.size());
    Vertex c;
    c.position = {0, y, 0};
    c.normal = n;
    c.color = col;
    m.vertices.push_back(c);
    for (int s = 0; s < segments; ++s) {
      const float t = 2.0f * kPi * s / segments;
      Vertex v = c;
      v.position = glm::vec3(std::sin(t) * radius, y, std::cos(t) * radius);
      m.vertices.push_back(v);
    }
    for (int s = 0; s < segments; ++s) {
      const uint32_t i0 = centre + 1 + s, i1 = centre + 1 + (s + 1) % segments;
      if (y > 0) {
        m.indices.insert(m.indices.end(), {centre, i0, i1});
      } else {
        m.indices.insert(m.indices.end(), {centre, i1, i0});
      }
    }
  }
  return m;
}

MeshData make_box(const glm::vec3& e, const glm::vec3& color) {
  MeshData m;
  const uint32_t col = pack_color(color);
  const glm::vec3 normals[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  for (const glm::vec3& n : normals) {
    glm::vec3 u, w;
    basis(n, u, w);
    const uint32_t base = static_cast<uint32_t>(m.vertices.size());
    for (auto [su, sw] :
         {std::pair{-1.f, -1.f}, std::pair{1.f, -1.f}, std::pair{1.f, 1.f}, std::pair{-1.f, 1.f}}) {
      Vertex v;
      v.position = (n + u * su + w * sw) * e;
      v.normal = n;
      v.color = col;
      m.vertices.push_back(v);
    }
    // basis(n) gives u x n = ... choose the winding that faces along n.
    const glm::vec3 p0 = m.vertices[base].position, p1 = m.vertices[base + 1].position,
                    p2 = m.vertices[base + 2].position;
    if (glm::dot(glm::cross(p1 - p0, p2 - p0), n) > 0.0f) {
      add_quad(m, base, base + 1, base + 2, base + 3);
    } else {
      add_quad(m, base, base + 3, base + 2, base + 1);
    }
  }
  return m;
}

MeshData make_target(float radius, float thickness) {
  MeshData m;
  const glm::vec3 red(0.75f, 0.06f, 0.05f), white(0.9f, 0.88f, 0.84f);
  constexpr int kSeg = 32;
  constexpr int kRings = 5;
  for (float side : {1.0f, -1.0f}) {
    const glm::vec3 n(0, 0, side);
    const float z = 0.5f * thickness * side;
    const uint32_t centre = static_cast<uint32_t>(m.vertices.size());
    Vertex c;
    c.position = {0, 0, z};
    c.normal = n;
    c.color = pack_color(side > 0 ? red : white);
    m.vertices.push_back(c);
    for (int r = 1; r <= kRings; ++r) {
      // Duplicate each ring so colours change sharply at ring boundaries.
      for (int dup = 0; dup < 2; ++dup) {
        const int colour_ring = dup == 0 ? r - 1 : r;
        const glm::vec3 col = side < 0 ? white : (colour_ring % 2 == 0 ? red : white);
        for (int s = 0; s < kSeg; ++s) {
          const float t = 2.0f * kPi * s / kSeg;
          Vertex v;
          v.position =
              glm::vec3(std::cos(t), std::sin(t), 0) * (radius * r / kRings) + glm::vec3(0, 0, z);
          v.normal = n;
          v.color = pack_color(col);
          m.vertices.push_back(v);
        }
      }
    }
    auto ring_start = [&](int r, int dup) { return centre + 1 + ((r - 1) * 2 + dup) * kSeg; };
    auto tri = [&](uint32_t a, uint32_t b, uint32_t cc) {
      if (side > 0) {
        m.indices.insert(m.indices.end(), {a, b, cc});
      } else {
        m.indices.insert(m.indices.end(), {a, cc, b});
      }
    };
    for (int s = 0; s < kSeg; ++s) {
      tri(centre, ring_start(1, 0) + s, ring_start(1, 0) + (s + 1) % kSeg);
    }
    for (int r = 1; r < kRings; ++r) {
      const uint32_t inner = ring_start(r, 1), outer = ring_start(r + 1, 0);
      for (int s = 0; s < kSeg; ++s) {
        const uint32_t s1 = (s + 1) % kSeg;
        tri(inner + s, outer + s, outer + s1);
        tri(inner + s, outer + s1, inner + s1);
      }
    }
  }
  // Rim.
  // Without caps: they would be coplanar with the faces and z-fight.
  MeshData rim = make_cylinder(radius, thickness, kSeg, glm::vec3(0.3f, 0.28f, 0.26f),
                               glm::vec3(1.0f), 0.0f, false);
  for (Vertex& v : rim.vertices) {
    // Cylinder along y -> along z, centred.
    v.position = glm::vec3(v.position.x, v.position.z, v.position.y - 0.5f * thickness);
    v.normal = glm::vec3(v.normal.x, v.normal.z, v.normal.y);
  }
  // Swapping y and z mirrors the mesh: flip the winding back.
  for (size_t i = 0; i + 2 < rim.indices.size(); i += 3)
    std::swap(rim.indices[i + 1], rim.indices[i + 2]);
  append_mesh(m, rim);
  return m;
}

void append_mesh(MeshData& a, const MeshData& b, const glm::vec3& t) {
  const uint32_t base = static_cast<uint32_t>(a.vertices.size());
  for (Vertex v : b.vertices) {
    v.position += t;
    a.vertices.push_back(v);
  }
  for (uint32_t i : b.indices) a.indices.push_back(base + i);
}

MeshData make_bone_body(const anima::Skeleton& skeleton, const glm::vec3& color,
                        std::vector<glm::mat4>& inverse_bind) {
  const int n = skeleton.joint_count();
  std::vector<glm::mat4> rest(static_cast<size_t>(n));
  anima::fk_matrices(skeleton, skeleton.rest_pose(), rest);
  inverse_bind.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    inverse_bind[static_cast<size_t>(i)] = glm::inverse(rest[static_cast<size_t>(i)]);

  // Scale radii with the skeleton's height so that centimetre or tiny rigs still look right.
  float lo = 1e9f, hi = -1e9f;
  for (const glm::mat4& m : rest) lo = std::min(lo, m[3].y), hi = std::max(hi, m[3].y);
  const float height = std::max(hi - lo, 0.2f);
  const float unit = height / 1.7f;

  MeshData mesh;
  const auto parents = skeleton.parents();
  const auto names = skeleton.names();
  std::vector<int> children(static_cast<size_t>(n), 0);
  for (int i = 1; i < n; ++i) children[static_cast<size_t>(parents[static_cast<size_t>(i)])]++;
  const uint32_t body = pack_color(color);
  const uint32_t dark = pack_color(color * 0.45f);
  for (int i = 1; i < n; ++i) {
    const int p = parents[static_cast<size_t>(i)];
    const glm::vec3 a(rest[static_cast<size_t>(p)][3]), b(rest[static_cast<size_t>(i)][3]);
    const float len = glm::length(b - a);
    if (len < 0.01f * unit) continue;
    const std::string nm = lower(names[static_cast<size_t>(p)]);
    float r = std::clamp(0.16f * len, 0.025f * unit, 0.07f * unit);
    if (nm.find("spine") != std::string::npos || nm.find("chest") != std::string::npos ||
        nm.find("hip") != std::string::npos || nm.find("pelvis") != std::string::npos ||
        nm.find("abdomen") != std::string::npos) {
      r = 0.11f * unit;
    }
    const bool limb_end = children[static_cast<size_t>(i)] == 0;
    add_capsule(mesh, a, b, r, limb_end ? r * 0.8f : r * 0.85f,
                (nm.find("hand") != std::string::npos || nm.find("foot") != std::string::npos)
                    ? dark
                    : body,
                static_cast<uint16_t>(p));
  }
  // Head: a sphere above the joint named like a head, else above the highest leaf.
  int head = -1;
  for (int i = 0; i < n; ++i) {
    if (lower(names[static_cast<size_t>(i)]).find("head") != std::string::npos) {
      head = i;
      if (children[static_cast<size_t>(i)] == 0) break;
    }
  }
  if (head < 0) {
    float best = -1e9f;
    for (int i = 0; i < n; ++i) {
      if (children[static_cast<size_t>(i)] == 0 && rest[static_cast<size_t>(i)][3].y > best) {
        best = rest[static_cast<size_t>(i)][3].y, head = i;
      }
    }
  }
  if (head >= 0) {
    const glm::vec3 c =
        glm::vec3(rest[static_cast<size_t>(head)][3]) + glm::vec3(0, 0.08f * unit, 0);
    add_capsule(mesh, c - glm::vec3(0, 0.02f * unit, 0), c + glm::vec3(0, 0.03f * unit, 0),
                0.1f * unit, 0.095f * unit, body, static_cast<uint16_t>(head));
  }
  return mesh;
}

MeshData simplify_clustered(const MeshData& mesh, float cell) {
  if (cell <= 0.0f || mesh.vertices.empty()) return mesh;
  using Key = std::tuple<int, int, int, int>;  // grid cell and dominant joint
  auto key_of = [&](const Vertex& v) {
    int best = 0;
    for (int i = 1; i < 4; ++i) {
      if (v.weights[i] > v.weights[best]) best = i;
    }
    const glm::ivec3 c(glm::floor(v.position / cell));
    return Key{c.x, c.y, c.z, int(v.joints[best])};
  };
  // Representative per cluster: the vertex nearest to its cell's centre.
  std::map<Key, uint32_t> rep;
  std::vector<Key> keys(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vertex& v = mesh.vertices[i];
    keys[i] = key_of(v);
    const glm::vec3 centre = (glm::floor(v.position / cell) + 0.5f) * cell;
    auto [it, fresh] = rep.emplace(keys[i], static_cast<uint32_t>(i));
    if (!fresh && glm::length(v.position - centre) <
                      glm::length(mesh.vertices[it->second].position - centre)) {
      it->second = static_cast<uint32_t>(i);
    }
  }
  MeshData out;
  std::map<uint32_t, uint32_t> index_of;
  std::vector<uint32_t> remap(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const uint32_t r = rep[keys[i]];
    auto [it, fresh] = index_of.emplace(r, static_cast<uint32_t>(out.vertices.size()));
    if (fresh) out.vertices.push_back(mesh.vertices[r]);
    remap[i] = it->second;
  }
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t a = remap[mesh.indices[t]], b = remap[mesh.indices[t + 1]],
                   c = remap[mesh.indices[t + 2]];
    if (a == b || b == c || a == c) continue;
    out.indices.insert(out.indices.end(), {a, b, c});
  }
  if (out.indices.empty()) return mesh;
  return out;
}

MeshData mesh_from_skinned(const anima::SkinnedMesh& src, const glm::vec3& color) {
  MeshData m;
  m.vertices.resize(src.vertex_count());
  for (size_t i = 0; i < src.vertex_count(); ++i) {
    Vertex& v = m.vertices[i];
    v.position = src.positions[i];
    v.normal = i < src.normals.size() ? src.normals[i] : glm::vec3(0, 1, 0);
    v.color = pack_color(i < src.colors.size() ? src.colors[i] : color);
    v.joints = src.joints[i];
    v.weights = src.weights[i];
  }
  m.indices = src.indices;
  return m;
}

}  // namespace game
