#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec3 v_albedo;
layout(location = 3) in vec4 v_light;

layout(location = 0) out vec4 out_color;

// The ground: a flat plane facing up, so its lighting is a constant plus the shadowed sun, with
// an anti-aliased procedural grid, a checker and the two axes through the origin. A pipeline of
// its own: it covers most of the screen, and a CPU rasterizer pays for every instruction.

#include "shadow.glsl"

// 1 for the tile under the shadow map's footprint, 0 for the rest of the plane, which the shadow
// map never reaches (see ground.vert): those pixels skip the lookup.
layout(constant_id = 0) const int kShadowed = 1;

// `d` is fwidth(coord), computed once by the caller for all three line sets.
float grid_line(vec2 coord, vec2 d, float width) {
  vec2 g = abs(fract(coord - 0.5) - 0.5) / d;
  float l = min(g.x, g.y);
  return 1.0 - clamp(l - width, 0.0, 1.0);
}

void main() {
  vec3 albedo = v_albedo;
  float dist = length(frame.camera_pos.xyz - v_world);
  vec2 c = v_world.xz;
  vec2 cell = floor(c * 0.5);
  float checker = mod(cell.x + cell.y, 2.0);
  albedo *= mix(0.92, 1.0, checker);
  // Lines fade out with distance before they alias.
  float fade = 1.0 - smoothstep(15.0, 60.0, dist);
  vec2 d = max(fwidth(c), vec2(1e-5));
  float minor = grid_line(c, d, 0.5) * fade;
  float major = grid_line(c * 0.2, d * 0.2, 1.0) * (1.0 - smoothstep(40.0, 120.0, dist));
  albedo = mix(albedo, albedo * 0.55, minor * 0.6);
  albedo = mix(albedo, vec3(0.16, 0.2, 0.26), major * 0.8);
  // The two axes through the origin.
  vec2 axis = abs(c) / d;
  albedo = mix(albedo, vec3(0.55, 0.18, 0.16), (1.0 - clamp(axis.y - 1.0, 0.0, 1.0)) * 0.7);
  albedo = mix(albedo, vec3(0.18, 0.3, 0.6), (1.0 - clamp(axis.x - 1.0, 0.0, 1.0)) * 0.7);
  float ndl = max(frame.light_dir.y, 0.0);
  vec3 color = albedo * (frame.sky_zenith.rgb * 0.75 + frame.light_color.rgb * (ndl * (kShadowed != 0 ? sun_visibility() : 1.0)));
  float fog = 1.0 - exp2(-1.4427 * frame.fog.x * dist);
  out_color = vec4(to_display(mix(color, haze_color(0.02), clamp(fog, 0.0, 1.0))), 1.0);
}
