#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec3 v_albedo;
layout(location = 3) in vec4 v_light;

layout(location = 0) out vec4 out_color;

#include "shadow.glsl"

vec3 finish(vec3 color, float dist) {
  // Distance fog towards the sky colour at the horizon.
  float fog = 1.0 - exp2(-1.4427 * frame.fog.x * dist);
  return to_display(mix(color, haze_color(0.02), clamp(fog, 0.0, 1.0)));
}

void main() {
  vec3 n = normalize(v_normal);
  vec3 albedo = v_albedo;
  vec3 to_eye = frame.camera_pos.xyz - v_world;
  float dist = length(to_eye);
  vec3 v = to_eye / max(dist, 1e-4);

  vec3 color;
  if ((draw.flags & kFlagUnlit) != 0u) {
    color = albedo;
  } else {
    float ndl = max(dot(n, frame.light_dir.xyz), 0.0);
    float vis = ndl > 0.0 ? sun_visibility() : 0.0;
    vec3 h = normalize(frame.light_dir.xyz + v);
    // x^48 by squaring: pow() is a log and an exp per pixel on a CPU rasterizer.
    float x2 = max(dot(n, h), 0.0);
    x2 *= x2;
    float x4 = x2 * x2, x16 = x4 * x4 * x4 * x4;
    float spec = x16 * x16 * x16 * 0.25;
    float hemi = n.y * 0.5 + 0.5;
    vec3 ambient = mix(frame.ground_bounce.rgb, frame.sky_zenith.rgb * 0.75, hemi);
    float r1 = 1.0 - max(dot(n, v), 0.0);
    float rim = r1 * r1 * r1 * 0.25;
    color = albedo * (ambient + frame.light_color.rgb * ndl * vis) +
            frame.light_color.rgb * spec * vis + frame.sky_horizon.rgb * rim * hemi;
  }
  out_color = vec4(finish(color + albedo * draw.emissive, dist), 1.0);
}
