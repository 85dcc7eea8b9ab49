// The procedural mannequin: one smooth primitive per body segment (tapered capsules for limbs and
// neck, elliptical capsules for the torso, rounded boxes for pelvis, hands and feet, an ellipsoid
// head with a nose so its facing reads), built around the rest pose. Each primitive follows its
// joint rigidly except near its proximal joint, where weights blend half-and-half into the parent
// so bends stay closed. Left limbs are blue, right limbs orange.
#include <cmath>
#include <utility>

#include "anima/content/humanoid.h"
#include "anima/core/pose.h"
#include "authoring_math.h"

namespace anima::content {
namespace {

constexpr int kRingSegments = 18;  // vertices around a tube
constexpr int kCapRings = 5;       // rings per hemispherical cap
constexpr int kBodyRings = 6;      // rings along a tube's body

const glm::vec3 kLeftColor(0.22f, 0.42f, 0.85f);
const glm::vec3 kRightColor(0.88f, 0.42f, 0.18f);
const glm::vec3 kTorsoColor(0.62f, 0.64f, 0.68f);
const glm::vec3 kPelvisColor(0.36f, 0.38f, 0.42f);
const glm::vec3 kSkinColor(0.86f, 0.72f, 0.60f);

struct Skin {
  int joint = 0;
  int parent = -1;       // blend partner near the proximal end, -1 for rigid
  glm::vec3 origin{0};   // proximal joint position (rest, model space)
  glm::vec3 axis{0, 1, 0};
  float blend = 0.0f;    // m along the axis over which the parent's share fades out
};

class MeshBuilder {
 public:
  explicit MeshBuilder(SkinnedMesh& mesh) : mesh_(mesh) {}

  // A grid of rings (each kRingSegments points), closed around, joined ring to ring.
  void add_rings(const std::vector<std::vector<glm::vec3>>& rings, const glm::vec3& color,
                 const Skin& skin) {
    const uint32_t base = static_cast<uint32_t>(mesh_.positions.size());
    const int n = static_cast<int>(rings.size());
    const int m = static_cast<int>(rings.front().size());
    for (const auto& ring : rings) {
      for (const glm::vec3& p : ring) {
        mesh_.positions.push_back(p);
        mesh_.normals.push_back(glm::vec3(0.0f));
        mesh_.colors.push_back(color);
        add_weights(p, skin);
      }
    }
    for (int r = 0; r + 1 < n; ++r) {
      for (int k = 0; k < m; ++k) {
        const uint32_t a = base + r * m + k, b = base + r * m + (k + 1) % m;
        const uint32_t c = a + m, d = b + m;
        // Counter-clockwise seen from outside: normals point away from the primitive.
        add_triangle(a, b, c);
        add_triangle(b, d, c);
      }
    }
  }

  // Normals: area-weighted face normals summed per vertex (rings share vertices, so tubes are
  // smooth); degenerate pole triangles add nothing.
  void finish() {
    for (size_t i = 0; i < mesh_.indices.size(); i += 3) {
      const uint32_t a = mesh_.indices[i], b = mesh_.indices[i + 1], c = mesh_.indices[i + 2];
      const glm::vec3 n = glm::cross(mesh_.positions[b] - mesh_.positions[a],
                                     mesh_.positions[c] - mesh_.positions[a]);
      mesh_.normals[a] += n;
      mesh_.normals[b] += n;
      mesh_.normals[c] += n;
    }
    for (size_t v = 0; v < mesh_.normals.size(); ++v) {
      glm::vec3& n = mesh_.normals[v];
      const float len = glm::length(n);
      // A pole vertex with no area around it points away from its primitive's axis instead.
      n = len > 1e-12f ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
    }
  }

 private:
  void add_triangle(uint32_t a, uint32_t b, uint32_t c) {
    mesh_.indices.insert(mesh_.indices.end(), {a, b, c});
  }

  void add_weights(const glm::vec3& p, const Skin& skin) {
    float self = 1.0f;
    if (skin.parent >= 0 && skin.blend > 0.0f) {
      const float s = glm::dot(p - skin.origin, skin.axis);
      self = s <= 0.0f ? 0.5f : 0.5f + 0.5f * smoothstep(s / skin.blend);
    }
    if (self >= 1.0f) {
      mesh_.joints.push_back(glm::u16vec4(skin.joint, 0, 0, 0));
      mesh_.weights.push_back(glm::vec4(1.0f, 0.0f, 0.0f, 0.0f));
    } else {
      mesh_.joints.push_back(glm::u16vec4(skin.joint, skin.parent, 0, 0));
      mesh_.weights.push_back(glm::vec4(self, 1.0f - self, 0.0f, 0.0f));
    }
  }

  SkinnedMesh& mesh_;
};

// Two unit vectors perpendicular to `axis`, the first as close to `hint` as possible.
void basis(const glm::vec3& axis, const glm::vec3& hint, glm::vec3& u, glm::vec3& w) {
  u = hint - axis * glm::dot(hint, axis);
  if (glm::dot(u, u) < 1e-8f) u = std::fabs(axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1);
  u = glm::normalize(u);
  w = glm::cross(axis, u);
}

// Tapered capsule from a to b with elliptical cross-sections: radii (r0 along `hint`, r0 * depth
// across) at a, scaled by taper toward b.
std::vector<std::vector<glm::vec3>> capsule_rings(const glm::vec3& a, const glm::vec3& b, float r0,
                                                  float r1, float depth, const glm::vec3& hint) {
  const glm::vec3 axis = glm::normalize(b - a);
  glm::vec3 u, w;
  basis(axis, hint, u, w);
  std::vector<std::vector<glm::vec3>> rings;
  auto ring = [&](const glm::vec3& c, float r) {
    std::vector<glm::vec3> pts;
    for (int k = 0; k < kRingSegments; ++k) {
      const float phi = 2.0f * kPi * static_cast<float>(k) / kRingSegments;
      pts.push_back(c + u * (r * std::cos(phi)) + w * (r * depth * std::sin(phi)));
    }
    rings.push_back(std::move(pts));
  };
  for (int i = 0; i <= kCapRings; ++i) {  // cap around a: from the pole to the equator
    const float th = -0.5f * kPi + 0.5f * kPi * static_cast<float>(i) / kCapRings;
    ring(a + axis * (r0 * std::sin(th)), r0 * std::cos(th));
  }
  for (int i = 1; i < kBodyRings; ++i) {
    const float t = static_cast<float>(i) / kBodyRings;
    ring(glm::mix(a, b, t), r0 + (r1 - r0) * t);
  }
  for (int i = 0; i <= kCapRings; ++i) {  // cap around b: from the equator to the pole
    const float th = 0.5f * kPi * static_cast<float>(i) / kCapRings;
    ring(b + axis * (r1 * std::sin(th)), r1 * std::cos(th));
  }
  return rings;
}

// Rounded box (superellipsoid, exponent e < 1 squares it off) with centre c and half extents h
// along the frame (x, y, z).
std::vector<std::vector<glm::vec3>> box_rings(const glm::vec3& c, const glm::vec3& h, float e,
                                              const glm::mat3& frame = glm::mat3(1.0f)) {
  auto spow = [](float v, float p) { return std::copysign(std::pow(std::fabs(v), p), v); };
  std::vector<std::vector<glm::vec3>> rings;
  const int lat = 10;
  for (int i = 0; i <= lat; ++i) {
    const float v = -0.5f * kPi + kPi * static_cast<float>(i) / lat;  // latitude along y
    std::vector<glm::vec3> pts;
    for (int k = 0; k < kRingSegments; ++k) {
      const float u = 2.0f * kPi * static_cast<float>(k) / kRingSegments;
      const glm::vec3 local(h.x * spow(std::cos(v), e) * spow(std::cos(u), e), h.y * spow(std::sin(v), e),
                            -h.z * spow(std::cos(v), e) * spow(std::sin(u), e));
      pts.push_back(c + frame * local);
    }
    rings.push_back(std::move(pts));
  }
  return rings;
}

}  // namespace

SkinnedMesh humanoid_mesh(const Skeleton& skeleton) {
  using namespace dims;
  SkinnedMesh mesh;
  mesh.name = "humanoid";
  const int n = skeleton.joint_count();
  std::vector<Transform> model(n);
  fk_transforms(skeleton, skeleton.rest_pose(), model);
  mesh.inverse_bind.resize(n);
  for (int j = 0; j < n; ++j) mesh.inverse_bind[j] = glm::inverse(transform_to_mat4(model[j]));
  auto at = [&](int j) { return model[j].translation; };
  const glm::vec3 up(0, 1, 0), side(1, 0, 0);

  MeshBuilder b(mesh);
  auto rigid = [](int joint) { return Skin{joint, -1, {}, {0, 1, 0}, 0.0f}; };
  auto blended = [&](int joint, int parent, float blend) {
    const glm::vec3 axis = glm::normalize(at(joint + 1 < n ? joint + 1 : joint) - at(joint));
    return Skin{joint, parent, at(joint), axis, blend};
  };

  // Torso: pelvis box, abdomen and chest as elliptical capsules, shoulder girdle, neck, head.
  b.add_rings(box_rings(at(kHips) + glm::vec3(0, -0.03f, -0.01f), {0.165f, 0.10f, 0.115f}, 0.45f),
              kPelvisColor, rigid(kHips));
  b.add_rings(capsule_rings(at(kSpine) - up * 0.02f, at(kChest), 0.135f, 0.145f, 0.72f, side),
              kTorsoColor, Skin{kSpine, kHips, at(kSpine), up, 0.06f});
  b.add_rings(capsule_rings(at(kChest), at(kUpperChest), 0.15f, 0.165f, 0.68f, side), kTorsoColor,
              Skin{kChest, kSpine, at(kChest), up, 0.06f});
  b.add_rings(capsule_rings(at(kUpperChest) + up * 0.02f, at(kUpperChest) + up * 0.06f, 0.17f,
                            0.15f, 0.62f, side),
              kTorsoColor, Skin{kUpperChest, kChest, at(kUpperChest), up, 0.05f});
  b.add_rings(capsule_rings(at(kNeck) - up * 0.02f, at(kHead), 0.05f, 0.048f, 1.0f, side),
              kSkinColor, Skin{kNeck, kUpperChest, at(kNeck), up, 0.04f});
  b.add_rings(box_rings(at(kHead) + glm::vec3(0, 0.075f, 0.01f), {0.082f, 0.105f, 0.098f}, 0.85f),
              kSkinColor, rigid(kHead));
  b.add_rings(box_rings(at(kHead) + glm::vec3(0, 0.07f, 0.105f), {0.018f, 0.022f, 0.022f}, 0.7f),
              glm::vec3(0.75f, 0.55f, 0.45f), rigid(kHead));

  for (int s = 0; s < 2; ++s) {
    const float x = side_sign(s);
    const glm::vec3 color = s == kLeft ? kLeftColor : kRightColor;
    const glm::vec3 dark = color * 0.6f;
    const glm::vec3 light = glm::mix(color, glm::vec3(1.0f), 0.35f);
    const int sh = s == kLeft ? kLeftShoulder : kRightShoulder;
    const int leg = s == kLeft ? kLeftUpperLeg : kRightUpperLeg;
    // Arm: clavicle, upper arm, forearm, hand (palm down in the rest pose).
    b.add_rings(capsule_rings(at(sh), at(sh + 1), 0.045f, 0.05f, 0.9f, up), kTorsoColor,
                rigid(sh));
    b.add_rings(capsule_rings(at(sh + 1), at(sh + 2), 0.052f, 0.04f, 1.0f, up), color,
                blended(sh + 1, sh, 0.05f));
    b.add_rings(capsule_rings(at(sh + 2), at(sh + 3), 0.04f, 0.03f, 1.0f, up), color,
                blended(sh + 2, sh + 1, 0.05f));
    b.add_rings(box_rings(at(sh + 3) + side * (x * 0.085f), {0.085f, 0.022f, 0.045f}, 0.6f), light,
                rigid(sh + 3));
    // Leg: thigh, shin, foot, toes.
    b.add_rings(capsule_rings(at(leg), at(leg + 1), 0.08f, 0.055f, 1.0f, side), color,
                blended(leg, kHips, 0.06f));
    b.add_rings(capsule_rings(at(leg + 1), at(leg + 2), 0.052f, 0.038f, 1.0f, side), color,
                blended(leg + 1, leg, 0.05f));
    const float heel_z = at(leg + 2).z - kHeelBack;
    const float ball_z = at(leg + 3).z;
    b.add_rings(box_rings(glm::vec3(at(leg + 2).x, 0.045f, 0.5f * (heel_z + ball_z)),
                          {0.045f, 0.045f, 0.5f * (ball_z - heel_z)}, 0.4f),
                dark, rigid(leg + 2));
    b.add_rings(box_rings(glm::vec3(at(leg + 3).x, 0.02f, ball_z + 0.5f * kToeLength),
                          {0.043f, 0.02f, 0.5f * kToeLength}, 0.4f),
                dark, rigid(leg + 3));
  }
  b.finish();
  return mesh;
}

}  // namespace anima::content
