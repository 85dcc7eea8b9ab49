#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

// One rectangle of the ground plane from the vertex index alone (no vertex buffer): the push
// block's model[0] holds its corners (x0, z0, x1, z1). The renderer draws the rectangles where a
// caster's shadow can fall with the shadowed pipeline, then the whole plane with the unshadowed
// one, which the depth test keeps off the pixels those rectangles already wrote: only pixels a
// shadow can darken pay for the lookup (see Renderer::draw_ground).
layout(location = 0) out vec3 v_ground;  // xy: world x/z, z: view depth
layout(location = 1) out vec4 v_light;

// Corners of the two triangles (counter-clockwise seen from above, as make_ground).
const ivec2 kCorner[6] = ivec2[6](ivec2(0, 0), ivec2(0, 1), ivec2(1, 1), ivec2(0, 0), ivec2(1, 1),
                                  ivec2(1, 0));

void main() {
  ivec2 g = kCorner[gl_VertexIndex % 6];
  vec4 r = draw.model[0];
  vec3 world = vec3(g.x == 0 ? r.x : r.z, 0.0, g.y == 0 ? r.y : r.w);
  gl_Position = frame.view_proj * vec4(world, 1.0);
  // The clip w of a perspective projection is the view depth; unlike the distance to the eye it
  // interpolates exactly across large triangles.
  v_ground = vec3(world.xz, gl_Position.w);
  // As scene.vert's normal offset for an upward normal.
  float cos_l = clamp(frame.light_dir.y, 0.0, 1.0);
  float texel_m = frame.light_dir.w * 2.0 * frame.fog.w;
  world.y += texel_m * (1.5 + 2.0 * (1.0 - cos_l));
  v_light = frame.light_view_proj * vec4(world, 1.0);
}
