#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_color;
layout(location = 3) in uvec4 in_joints;
layout(location = 4) in vec4 in_weights;

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec3 v_albedo;
layout(location = 3) out vec4 v_light;

void main() {
  // Skinning matrices are in world space already (the model matrix is folded in on the CPU).
  mat4 m = (draw.flags & kFlagSkinned) != 0u ? skin_matrix(in_joints, in_weights) : draw.model;
  // Every matrix here is affine: the w row is never computed.
  vec3 world = (m * vec4(in_position, 1.0)).xyz;
  v_world = world;
  // Skinning and prop matrices are rigid or uniformly scaled, so mat3(m) keeps normals correct
  // up to length, which the fragment shader normalises.
  v_normal = mat3(m) * in_normal;
  v_albedo = draw.tint.rgb * mix(vec3(1.0), in_color.rgb, draw.tint.a);
  // Shadow lookup point pushed along the normal by about two shadow texels (more at grazing
  // angles): removes acne on thin, sun-facing surfaces without a large depth bias. Linear in the
  // vertex position, so interpolating it is exact on flat faces.
  vec3 n = normalize(v_normal);
  float cos_l = clamp(dot(n, frame.light_dir.xyz), 0.0, 1.0);
  float texel_m = frame.light_dir.w * 2.0 * frame.fog.w;
  v_light = frame.light_view_proj * vec4(world + n * texel_m * (1.5 + 2.0 * (1.0 - cos_l)), 1.0);
  gl_Position = frame.view_proj * vec4(world, 1.0);
}
