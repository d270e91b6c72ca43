#pragma once

// GLSL 3.30 core sources of the synth renderer (see gl_renderer.h for the outputs).

namespace vloc::synth::internal {

// Per-frame scene shaders: albedo times the baked light (lightmap.h), then fog.
constexpr const char* kSceneVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec2 a_lightmap;       // atlas texels
layout(location = 4) in vec4 a_lightmap_rect;  // first and last texel centre of the quad's rectangle
uniform mat4 u_clip_from_world;
uniform mat4 u_cam_from_world;
out vec3 v_world;
out vec2 v_uv;
out vec2 v_lightmap;
flat out vec4 v_lightmap_rect;
out float v_depth;
void main() {
  v_world = a_position;
  v_uv = a_uv;
  v_lightmap = a_lightmap;
  v_lightmap_rect = a_lightmap_rect;
  v_depth = (u_cam_from_world * vec4(a_position, 1.0)).z;
  gl_Position = u_clip_from_world * vec4(a_position, 1.0);
}
)";

// Output: (radiance, 1); where nothing is drawn the target keeps (0, 0, 0, 0), so alpha is
// surface coverage (the sensor pass fills the rest with the background). The source
// follows "#version 330 core" and "#define FOG 0|1". The light lookup is clamped to the quad's
// texel centres, so bilinear filtering never reads a neighbouring quad's light.
constexpr const char* kRadianceFragmentShader = R"(
in vec3 v_world;
in vec2 v_uv;
in vec2 v_lightmap;
flat in vec4 v_lightmap_rect;
uniform sampler2D u_texture;
uniform sampler2D u_lightmap;
uniform vec2 u_inverse_atlas_size;
uniform vec3 u_camera_position;
uniform vec3 u_fog_color;
uniform float u_fog_density;
out vec4 o_color;
void main() {
  vec3 albedo = texture(u_texture, v_uv).rgb;
  vec2 t = clamp(v_lightmap, v_lightmap_rect.xy, v_lightmap_rect.zw) * u_inverse_atlas_size;
  vec3 radiance = albedo * texture(u_lightmap, t).rgb;
#if FOG
  float fog = exp(-u_fog_density * length(u_camera_position - v_world));
  radiance = mix(u_fog_color, radiance, fog);
#endif
  o_color = vec4(radiance, 1.0);
}
)";

// Light baking: every quad drawn into its rectangle of the lightmap atlas (lightmap.h), the
// fragment shader evaluating the session's light at the texel's world point on the quad's front
// side.
constexpr const char* kBakeVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 3) in vec2 a_lightmap;
uniform vec2 u_inverse_atlas_size;
out vec3 v_world;
// The normal and its axis slab of the baked lamp volume (+x, -x, +y, -y, +z, -z = 0..5,
// lamp_volume.h).
flat out vec3 v_normal;
flat out float v_lamp_slab;
void main() {
  v_world = a_position;
  vec3 n = a_normal;
  v_normal = n;
  vec3 m = abs(n);
  v_lamp_slab = (m.x >= m.y && m.x >= m.z) ? (n.x > 0.0 ? 0.0 : 1.0)
              : (m.y >= m.z) ? (n.y > 0.0 ? 2.0 : 3.0) : (n.z > 0.0 ? 4.0 : 5.0);
  gl_Position = vec4(2.0 * a_lightmap * u_inverse_atlas_size - 1.0, 0.0, 1.0);
}
)";

// Light = ambient + skylight near openings + sun * shadow + lamps (indoor), sky + sun (outdoor),
// the tube radiance (emissive). The source follows a prefix "#version 330 core" and the defines
// KIND (0 indoor, 1 outdoor, 2 emissive) and SUN, SKY, LAMPS (0 or 1). Lamps are one fetch from
// the baked volume of lamp_volume.h, stored as six slabs of `u_lamp_grid.z` layers stacked along
// the texture's z.
constexpr const char* kBakeFragmentShader = R"(
in vec3 v_world;
flat in vec3 v_normal;
flat in float v_lamp_slab;
uniform sampler2DShadow u_shadow;
uniform sampler3D u_lamp_volume;
uniform mat4 u_shadow_from_world;
uniform vec3 u_ambient;
uniform vec3 u_sky;
uniform float u_sky_falloff;
uniform vec3 u_sun_direction;
uniform vec3 u_sun_color;
uniform vec3 u_emissive;
uniform vec2 u_world_size;
uniform vec3 u_lamp_color;
uniform vec3 u_lamp_origin;   // world position of the grid's corner, metres
uniform vec3 u_lamp_spacing;  // metres
uniform vec3 u_lamp_grid;     // grid points along x, y, z
out vec4 o_light;
void main() {
  vec3 light = vec3(0.0);
#if KIND == 2
  light = u_emissive;
#else
  vec3 n = v_normal;
#if SUN
  float sun_cos = dot(n, u_sun_direction);
  if (sun_cos > 0.0) {
    vec4 s = u_shadow_from_world * vec4(v_world + 0.02 * n, 1.0);
    float visible = 1.0;
    if (all(greaterThan(s.xyz, vec3(0.0))) && all(lessThan(s.xyz, vec3(1.0)))) {
      visible = texture(u_shadow, vec3(s.xy, s.z - 0.0005));
    }
    light += u_sun_color * sun_cos * visible;
  }
#endif
#if KIND == 1
  light += u_sky * (0.6 + 0.4 * n.z);
#else
  light += u_ambient;
#if SKY
  float d_open = max(min(v_world.y, u_world_size.x - v_world.x), 0.0);
  light += u_sky * exp(-d_open / u_sky_falloff);
#endif
#if LAMPS
  vec3 g = (v_world - u_lamp_origin) / u_lamp_spacing;
  float layer = clamp(g.z, 0.5, u_lamp_grid.z - 0.5) + v_lamp_slab * u_lamp_grid.z;
  vec3 tc = vec3(g.x / u_lamp_grid.x, g.y / u_lamp_grid.y, layer / (6.0 * u_lamp_grid.z));
  light += u_lamp_color * texture(u_lamp_volume, tc).r;
#endif
#endif
#endif
  o_light = vec4(light, 1.0);
}
)";

// Full-screen triangle for the post pass (draw 3 vertices without attributes).
constexpr const char* kFullScreenVertexShader = R"(#version 330 core
void main() {
  vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

// The camera's response of synth/sensor.h on the rendered radiance (alpha = surface coverage, the
// rest is background), with Gaussian noise from an integer hash of the pixel and the view's seed
// (Box-Muller). The source follows "#version 330 core", "#define NOISE 0|1" and "#define BLUR
// 0|1". BLUR: the pixel's surface point (from the depth; the far plane where nothing was hit) is
// moved into each sub-exposure's camera and the radiance sampled (bilinearly) where it projects
// there, within the pixel's view; the samples are averaged.
constexpr const char* kSensorFragmentShader = R"(
uniform sampler2D u_radiance;
uniform vec3 u_background;
uniform float u_exposure;
uniform vec3 u_white_balance;
uniform float u_contrast;
uniform float u_black_level;
uniform float u_inv_gamma;
uniform float u_read2;
uniform float u_shot;
uniform int u_view_width;
uniform uint u_seed0;
uniform uint u_seed1;
#if BLUR
uniform sampler2D u_depth;
uniform int u_count;
uniform mat4 u_cam_from_middle[16];  // [8 * view + sub-exposure]
uniform vec4 u_pinhole;              // fx, fy, cx, cy
uniform vec2 u_near_far;
uniform vec2 u_view_size;
uniform vec2 u_inverse_target_size;
#endif
out vec4 o_color;
uint Hash(uint x) {
  x ^= x >> 16; x *= 0x7feb352du;
  x ^= x >> 15; x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
float Uniform01(uint h) { return (float(h >> 8) + 0.5) * (1.0 / 16777216.0); }
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  bool right = p.x >= u_view_width;
  uint u = uint(right ? p.x - u_view_width : p.x);
#if BLUR
  float d = texelFetch(u_depth, p, 0).r;
  float near = u_near_far.x, far = u_near_far.y;
  float z = d >= 1.0 ? far : 2.0 * far * near / ((far + near) - (2.0 * d - 1.0) * (far - near));
  vec3 x = vec3((float(u) - u_pinhole.z) / u_pinhole.x * z, (float(p.y) - u_pinhole.w) / u_pinhole.y * z, z);
  int first = right ? 8 : 0;
  vec4 accumulated = vec4(0.0);
  for (int k = 0; k < u_count; ++k) {
    vec4 y = u_cam_from_middle[first + k] * vec4(x, 1.0);
    vec2 q = u_pinhole.xy * y.xy / max(y.z, 1e-3) + u_pinhole.zw;
    q = clamp(q, vec2(0.0), u_view_size - 1.0);
    if (right) q.x += float(u_view_width);
    accumulated += texture(u_radiance, (q + 0.5) * u_inverse_target_size);
  }
  accumulated /= float(u_count);
#else
  vec4 accumulated = texelFetch(u_radiance, p, 0);
#endif
  vec3 radiance = accumulated.rgb + (1.0 - accumulated.a) * u_background;
  vec3 y = 1.0 - exp(-u_exposure * max(radiance, vec3(0.0)));
  y = clamp(0.5 + u_contrast * (u_white_balance * y - 0.5) + u_black_level, 0.0, 1.0);
  vec3 value = 255.0 * pow(y, vec3(u_inv_gamma));
#if NOISE
  uint h1 = Hash(Hash(u + 65536u * uint(p.y)) ^ (right ? u_seed1 : u_seed0));
  uint h2 = Hash(h1), h3 = Hash(h2), h4 = Hash(h3);
  float r1 = sqrt(-2.0 * log(Uniform01(h1))), a1 = 6.2831853 * Uniform01(h2);
  float r2 = sqrt(-2.0 * log(Uniform01(h3))), a2 = 6.2831853 * Uniform01(h4);
  vec3 n = vec3(r1 * cos(a1), r1 * sin(a1), r2 * cos(a2));
  value += sqrt(u_read2 + u_shot * value) * n;
#endif
  o_color = vec4(clamp(value, 0.0, 255.0) * (1.0 / 255.0), 1.0);
}
)";

constexpr const char* kDepthFragmentShader = R"(#version 330 core
in float v_depth;
out vec4 o_depth;
void main() { o_depth = vec4(v_depth, 0.0, 0.0, 1.0); }
)";

constexpr const char* kShadowVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_shadow_clip_from_world;
void main() { gl_Position = u_shadow_clip_from_world * vec4(a_position, 1.0); }
)";

constexpr const char* kShadowFragmentShader = R"(#version 330 core
void main() {}
)";

}  // namespace vloc::synth::internal
