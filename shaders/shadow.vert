#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 3) in uvec4 in_joints;
layout(location = 4) in vec4 in_weights;

void main() {
  // World-space skinning matrices, as in scene.vert; all matrices are affine.
  mat4 m = (draw.flags & kFlagSkinned) != 0u ? skin_matrix(in_joints, in_weights) : draw.model;
  gl_Position = frame.light_view_proj * vec4((m * vec4(in_position, 1.0)).xyz, 1.0);
}
