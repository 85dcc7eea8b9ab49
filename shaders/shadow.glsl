// Sun shadow lookup shared by scene.frag and ground.frag. Needs `v_light` (the light-space
// position from the vertex shader) declared before inclusion.

layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;

// Bilinear PCF from one textureGather: the four depth comparisons around the lookup point,
// weighted by its position between texel centres. Samplers on CPU drivers (lavapipe) often lack
// linear filtering of depth formats, and one gather costs about one fetch there. The light-space
// position comes from the vertex shader, already pushed along the normal. The light's projection
// is orthographic (w = 1), and lookups outside the map read the sampler's white border, which
// compares as lit: no division and no bounds test per pixel. Depths beyond the light's far plane
// are clamped to it, so they compare as lit too.
float sun_visibility() {
  float size = frame.fog.y;  // shadow map texels per side
  vec2 st = v_light.xy * (0.5 * size) + (0.5 * size - 0.5);
  vec2 f = fract(st);
  vec4 g = textureGather(shadow_map, (floor(st) + 1.0) * frame.light_dir.w,
                         min(v_light.z - 0.0004, 1.0));
  // Gather order: (0,1) (1,1) (1,0) (0,0) in texel offsets.
  return mix(mix(g.w, g.z, f.x), mix(g.x, g.y, f.x), f.y);
}
