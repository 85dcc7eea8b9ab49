#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

// The ground plane as 3x3 tiles from the vertex index alone (no vertex buffer): the middle tile
// is the shadow map's footprint on the ground, the eight around it reach out to the plane's edge.
// The renderer draws the middle tile (vertices 0-5) with the shadowed ground pipeline and the
// rest (vertices 6-53) with the unshadowed one, so only pixels the shadow map can darken pay for
// its lookup. The push block's model matrix carries the layout: model[0] = (x0, z0, x1, z1) of
// the middle tile, model[1].x = half size of the plane.
layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec3 v_albedo;
layout(location = 3) out vec4 v_light;

const int kTileOrder[9] = int[9](4, 0, 1, 2, 3, 5, 6, 7, 8);  // middle tile first
// Corners of a tile's two triangles (counter-clockwise seen from above, as make_ground).
const ivec2 kCorner[6] = ivec2[6](ivec2(0, 0), ivec2(0, 1), ivec2(1, 1), ivec2(0, 0), ivec2(1, 1),
                                  ivec2(1, 0));

void main() {
  int tile = kTileOrder[gl_VertexIndex / 6];
  ivec2 g = ivec2(tile % 3, tile / 3) + kCorner[gl_VertexIndex % 6];
  float h = draw.model[1].x;
  vec4 r = draw.model[0];
  float xs[4] = float[4](-h, r.x, r.z, h);
  float zs[4] = float[4](-h, r.y, r.w, h);
  vec3 world = vec3(xs[g.x], 0.0, zs[g.y]);
  v_world = world;
  v_normal = vec3(0.0, 1.0, 0.0);
  v_albedo = draw.tint.rgb;
  // As scene.vert's normal offset for an upward normal.
  float cos_l = clamp(frame.light_dir.y, 0.0, 1.0);
  float texel_m = frame.light_dir.w * 2.0 * frame.fog.w;
  world.y += texel_m * (1.5 + 2.0 * (1.0 - cos_l));
  v_light = frame.light_view_proj * vec4(world, 1.0);
  gl_Position = frame.view_proj * vec4(v_world, 1.0);
}
