// Sun shadow lookup shared by scene.frag and ground.frag. Needs `v_light` (the light-space
// position from the vertex shader) declared before inclusion.

layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;

// Bilinear PCF from one textureGather: the four depth comparisons around the lookup point,
// weighted by its position between texel centres. Samplers on CPU drivers (lavapipe) often lack
// linear filtering of depth formats, and one gather costs about one fetch there. The light-space
// position comes from the vertex shader, already pushed along the normal.
float sun_visibility() {
  vec3 p = v_light.xyz / v_light.w;
  vec2 uv = p.xy * 0.5 + 0.5;
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || p.z >= 1.0) return 1.0;
  float texel = frame.light_dir.w;
  vec2 st = uv / texel - 0.5;
  vec2 f = fract(st);
  vec4 g = textureGather(shadow_map, (floor(st) + 1.0) * texel, p.z - 0.0004);
  // Gather order: (0,1) (1,1) (1,0) (0,0) in texel offsets.
  return mix(mix(g.w, g.z, f.x), mix(g.x, g.y, f.x), f.y);
}

