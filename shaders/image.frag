#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// An opaque RGBA8 image drawn one texel per pixel from the frame slot's image buffer (binding
// 3): no sampler, no filtering, no blending, the cheapest pixel a CPU rasterizer can draw; or,
// specialised with kSolid = 1, a solid rectangle in the push block's tint. The HUD draws its
// latent plot (one rectangle instead of a triangle pair per point and per variance cell) and its
// panel backgrounds this way.
layout(std430, set = 0, binding = 3) readonly buffer Pixels {
  uint pixels[];
} image;

layout(constant_id = 0) const int kSolid = 0;

layout(location = 0) out vec4 out_color;

void main() {
  if (kSolid != 0) {
    out_color = draw.tint;
  } else {
    ivec2 p = ivec2(gl_FragCoord.xy - draw.model[0].xy);
    out_color = unpackUnorm4x8(image.pixels[p.y * int(draw.model[0].z) + p.x]);
  }
}
