#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(location = 0) in vec4 v_far;
layout(location = 0) out vec4 out_color;

void main() {
  vec3 dir = normalize(v_far.xyz / v_far.w - frame.camera_pos.xyz);
  out_color = vec4(to_display(sky_color(dir)), 1.0);
}
