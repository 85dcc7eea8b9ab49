#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// A screen-space rectangle from the vertex index: the push block's model[0] is (x, y, width,
// height) in pixels, model[1].xy the viewport size (Renderer::draw_image).
void main() {
  const vec2 kCorner[6] = vec2[6](vec2(0, 0), vec2(1, 0), vec2(1, 1), vec2(0, 0), vec2(1, 1),
                                  vec2(0, 1));
  vec2 px = draw.model[0].xy + kCorner[gl_VertexIndex % 6] * draw.model[0].zw;
  gl_Position = vec4(px / draw.model[1].xy * 2.0 - 1.0, 0.0, 1.0);
}
