#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// A triangle covering the screen. Each corner carries its point on the far plane in homogeneous
// world coordinates: that is linear in screen space (w is 1 at every corner, so interpolation is
// linear too), which leaves the fragment shader one division instead of a matrix product.
layout(location = 0) out vec4 v_far;

void main() {
  vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2) * 2.0 - 1.0;
  v_far = frame.inv_view_proj * vec4(p, 1.0, 1.0);
  gl_Position = vec4(p, 1.0, 1.0);  // at the far plane: drawn last, only where nothing is
}
