#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(location = 0) in vec3 v_color;  // display space, from sky.vert
layout(location = 0) out vec4 out_color;

void main() { out_color = vec4(v_color, 1.0); }
