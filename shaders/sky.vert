#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// The sky as horizontal bands across the screen, dense near the horizon where the gradient is
// steep, with the colour (gradient, sun glow, tone curve) evaluated per vertex: the fragment
// shader only writes the interpolated colour, which is the cheapest pixel a CPU rasterizer
// (lavapipe) can draw, and the sky covers a quarter of the screen or more. Drawn last at the far
// plane, so the depth test leaves it only the pixels no geometry covered. The push block's
// model[0].x is the horizon's NDC y (Renderer::record); rows off the screen collapse to its edge
// and their bands to nothing.
layout(location = 0) out vec3 v_color;

const int kColumns = 4;
// Row offsets above the horizon, in NDC units (negative: below it, where the sky shows beyond
// the ground's edge).
const float kRows[12] = float[12](-0.3, -0.1, -0.03, 0.0, 0.015, 0.04, 0.08, 0.16, 0.32, 0.64,
                                  1.28, 100.0);
// Corners of a band cell's two triangles as (column, row) offsets.
const ivec2 kCorner[6] = ivec2[6](ivec2(0, 0), ivec2(1, 0), ivec2(1, 1), ivec2(0, 0), ivec2(1, 1),
                                  ivec2(0, 1));

void main() {
  int cell = gl_VertexIndex / 6;
  ivec2 c = ivec2(cell % kColumns, cell / kColumns) + kCorner[gl_VertexIndex % 6];
  // NDC y grows downwards: rows above the horizon have smaller y.
  vec2 p = vec2(float(c.x) / float(kColumns) * 2.0 - 1.0,
                clamp(draw.model[0].x - kRows[c.y], -1.0, 1.0));
  vec4 far = frame.inv_view_proj * vec4(p, 1.0, 1.0);
  vec3 dir = normalize(far.xyz / far.w - frame.camera_pos.xyz);
  v_color = to_display(sky_color(dir));
  gl_Position = vec4(p, 1.0, 1.0);
}
