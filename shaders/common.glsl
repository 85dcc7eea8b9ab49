// Shared declarations of the sample game's shaders. Must match samples/game/renderer.h
// (FrameUniforms, DrawPush) byte for byte: std140 uniform block, 96-byte push-constant block.

layout(std140, set = 0, binding = 0) uniform Frame {
  mat4 view_proj;
  mat4 inv_view_proj;
  mat4 light_view_proj;
  vec4 camera_pos;     // xyz: eye, w: time in seconds
  vec4 light_dir;      // xyz: unit vector towards the sun, w: shadow-map texel size in uv
  vec4 light_color;    // rgb: sun radiance
  vec4 sky_zenith;     // rgb
  vec4 sky_horizon;    // rgb
  vec4 ground_bounce;  // rgb: ambient light from below
  vec4 fog;            // x: density per metre, y: shadow map size (texels), z: exposure, w: shadow radius (m)
} frame;

layout(std430, set = 0, binding = 1) readonly buffer Joints {
  mat4 joints[];
} skin;

layout(push_constant) uniform Draw {
  mat4 model;
  vec4 tint;         // rgb multiplies the albedo; a: 1 uses vertex colours, 0 ignores them
  uint joint_base;   // first skinning matrix of this draw in `skin.joints`
  uint flags;        // kFlag* below
  float emissive;    // added glow (hit flashes)
  float pad;
} draw;

const uint kFlagSkinned = 1u;
const uint kFlagGround = 2u;
const uint kFlagUnlit = 4u;

// The blend of a vertex's four world-space skinning matrices.
mat4 skin_matrix(uvec4 j, vec4 w) {
  // Weights are normalised again so that 8-bit or float rounding never scales the mesh.
  w /= max(w.x + w.y + w.z + w.w, 1e-6);
  return w.x * skin.joints[draw.joint_base + j.x] + w.y * skin.joints[draw.joint_base + j.y] +
         w.z * skin.joints[draw.joint_base + j.z] + w.w * skin.joints[draw.joint_base + j.w];
}

// Filmic tone curve (Narkowicz's ACES fit) followed by display encoding, so that the UNORM
// targets hold display-ready values and the HUD (which expects UNORM) blends correctly. The
// encoding is gamma 2 (a square root) rather than the exact sRGB curve: on a CPU rasterizer
// (lavapipe) pow() per pixel costs more than the visible difference is worth.
vec3 to_display(vec3 c) {
  c *= frame.fog.z;
  c = clamp((c * (2.51 * c + 0.03)) / (c * (2.43 * c + 0.59) + 0.14), 0.0, 1.0);
  return sqrt(c);
}

// Cheap gradient used by the fog (no sun glow).
vec3 haze_color(float up) {
  return mix(frame.sky_horizon.rgb, frame.sky_zenith.rgb, sqrt(sqrt(clamp(up, 0.0, 1.0))));
}

vec3 sky_color(vec3 dir) {
  float up = clamp(dir.y, -1.0, 1.0);
  vec3 c = haze_color(up);
  // Below the horizon the sky fades into the fog colour the ground reaches far away.
  c = mix(c, frame.sky_horizon.rgb * 0.9, smoothstep(0.0, -0.2, up));
  // The sun's glow, sun^8 by squaring (pow() is a log and an exp on a CPU rasterizer). Evaluated
  // per vertex of the sky's bands, so no sharp disc: it would fall between the vertices.
  float s8 = max(dot(dir, frame.light_dir.xyz), 0.0);
  s8 *= s8;
  s8 *= s8;
  s8 *= s8;
  c += frame.light_color.rgb * (0.02 * s8);
  return c;
}
