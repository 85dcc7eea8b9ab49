#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

// The ground: a flat plane facing up, so its lighting is a constant plus the shadowed sun, with
// an anti-aliased procedural grid, a checker and the two axes through the origin. A pipeline of
// its own: it covers most of the screen, and a CPU rasterizer (lavapipe) pays for every
// instruction and every interpolated input of every pixel, so the inputs are three floats (four
// more in the shadowed rectangles).

layout(location = 0) in vec3 v_ground;  // xy: world x/z, z: view depth (the fog's distance)
layout(location = 1) in vec4 v_light;   // light-space position (shadowed rectangles only)

layout(location = 0) out vec4 out_color;

#include "shadow.glsl"

// 1 for the rectangles where a caster's shadow can fall, 0 for the rest of the plane, where no
// shadow falls (see ground.vert and Renderer::draw_ground): those pixels skip the lookup.
layout(constant_id = 0) const int kShadowed = 1;

void main() {
  vec2 c = v_ground.xy;
  float depth = v_ground.z;
  vec3 albedo = draw.tint.rgb;
  vec2 cell = floor(c * 0.5);
  albedo *= 0.92 + 0.08 * abs(cell.x + cell.y - 2.0 * floor((cell.x + cell.y) * 0.5));
  // Grid lines of constant width on screen: the distance to the nearest line in pixels (one
  // reciprocal of the screen-space derivative for all three line sets). The lines fade out with
  // distance before they alias.
  vec2 px = 1.0 / max(fwidth(c), vec2(1e-5));
  vec2 gm = abs(fract(c - 0.5) - 0.5) * px;
  vec2 gM = abs(fract(c * 0.2 - 0.5) - 0.5) * (px * 5.0);
  vec2 ga = abs(c) * px;
  float minor = clamp(1.5 - min(gm.x, gm.y), 0.0, 1.0) * clamp((60.0 - depth) * (1.0 / 45.0), 0.0, 1.0);
  float major = clamp(2.0 - min(gM.x, gM.y), 0.0, 1.0) * clamp((120.0 - depth) * (1.0 / 80.0), 0.0, 1.0);
  albedo *= 1.0 - 0.27 * minor;
  albedo = mix(albedo, vec3(0.16, 0.2, 0.26), major * 0.8);
  albedo = mix(albedo, vec3(0.55, 0.18, 0.16), clamp(2.0 - ga.y, 0.0, 1.0) * 0.7);
  albedo = mix(albedo, vec3(0.18, 0.3, 0.6), clamp(2.0 - ga.x, 0.0, 1.0) * 0.7);
  float sun = max(frame.light_dir.y, 0.0);
  if (kShadowed != 0) sun *= sun_visibility();
  vec3 color = albedo * (frame.sky_zenith.rgb * 0.75 + frame.light_color.rgb * sun);
  float fog = 1.0 - exp2(-1.4427 * frame.fog.x * depth);
  out_color = vec4(to_display(mix(color, haze_color(0.02), fog)), 1.0);
}
