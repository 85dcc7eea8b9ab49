// Procedural geometry for the sample scene: ground, props, and a bone-capsule body that lets any
// skeleton without a MESH section (imported BVH, tests) be drawn skinned.
//
// All meshes are built once at start-up, counter-clockwise front faces, metres, +Y up. Colours
// are linear RGB packed into Vertex::color.
#pragma once

#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "anima/core/mesh.h"
#include "anima/core/skeleton.h"
#include "renderer.h"

namespace game {

uint32_t pack_color(const glm::vec3& linear_rgb);

// A square on y = 0 centred at the origin.
MeshData make_ground(float half_size);
// Cylinder from y = 0 to y = height, optionally with caps; `stripes` alternates two colours in
// bands of `stripe_height` metres (0: plain `a`).
MeshData make_cylinder(float radius, float height, int segments, const glm::vec3& a,
                       const glm::vec3& b = glm::vec3(1.0f), float stripe_height = 0.0f,
                       bool caps = true);
MeshData make_box(const glm::vec3& half_extent, const glm::vec3& color);
// A disc facing +Z of `radius` and `thickness` with concentric coloured rings.
MeshData make_target(float radius, float thickness);
// Appends `b` to `a`, offset by `translation`.
void append_mesh(MeshData& a, const MeshData& b, const glm::vec3& translation = glm::vec3(0.0f));

// A skinned body of tapered capsules, one per bone (parent -> child in the rest pose), each bound
// rigidly to its parent joint, plus a head sphere. Fills `inverse_bind` (one per joint).
MeshData make_bone_body(const anima::Skeleton& skeleton, const glm::vec3& color,
                        std::vector<glm::mat4>& inverse_bind);
// A coarser copy for distant characters: vertices are clustered on a grid of `cell` metres (per
// dominant joint, so body parts never merge across a joint), each cluster keeps its most central
// vertex, and triangles that collapse are dropped. Deterministic, O(vertices + triangles).
MeshData simplify_clustered(const MeshData& mesh, float cell);
// Converts a pack's skinned mesh (vertex colours default to `color`).
MeshData mesh_from_skinned(const anima::SkinnedMesh& mesh, const glm::vec3& color);

}  // namespace game
