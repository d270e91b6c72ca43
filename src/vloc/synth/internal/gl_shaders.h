#pragma once

// GLSL 3.30 core sources of the synth renderer (see gl_renderer.h for the outputs).

namespace vloc::synth::internal {

constexpr const char* kSceneVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_clip_from_world;
uniform mat4 u_cam_from_world;
uniform vec3 u_camera_position;
out vec3 v_world;
// The normal of the side the camera sees (the sign of n . (camera - p) is the same at every
// vertex of a planar triangle), and its axis slab of the baked lamp volume (+x, -x, +y, -y, +z,
// -z = 0..5, lamp_volume.h).
flat out vec3 v_normal;
flat out float v_lamp_slab;
out vec2 v_uv;
out float v_depth;
invariant gl_Position;  // the depth pre-pass and the lighting pass must rasterise identically
void main() {
  v_world = a_position;
  vec3 n = a_normal;
  if (dot(n, u_camera_position - a_position) < 0.0) n = -n;
  v_normal = n;
  vec3 m = abs(n);
  v_lamp_slab = (m.x >= m.y && m.x >= m.z) ? (n.x > 0.0 ? 0.0 : 1.0)
              : (m.y >= m.z) ? (n.y > 0.0 ? 2.0 : 3.0) : (n.z > 0.0 ? 4.0 : 5.0);
  v_uv = a_uv;
  v_depth = (u_cam_from_world * vec4(a_position, 1.0)).z;
  gl_Position = u_clip_from_world * vec4(a_position, 1.0);
}
)";

// Radiance = albedo * (ambient + skylight near openings + sun * shadow + lamps), then fog. The
// source follows a prefix "#version 330 core" and the defines KIND (0 indoor, 1 outdoor, 2
// emissive) and SUN, SKY, LAMPS, FOG (0 or 1): one program per material kind and session, so that
// llvmpipe, which runs both sides of a branch, evaluates only the terms a session has. Lamps are
// one fetch from the baked volume of lamp_volume.h, stored as six slabs of `u_lamp_grid.z`
// layers stacked along the texture's z.
constexpr const char* kRadianceFragmentShader = R"(
in vec3 v_world;
flat in vec3 v_normal;
flat in float v_lamp_slab;
in vec2 v_uv;
uniform sampler2D u_texture;
uniform sampler2DShadow u_shadow;
uniform sampler3D u_lamp_volume;
uniform mat4 u_shadow_from_world;
uniform vec3 u_camera_position;
uniform vec3 u_ambient;
uniform vec3 u_sky;
uniform float u_sky_falloff;
uniform vec3 u_sun_direction;
uniform vec3 u_sun_color;
uniform vec3 u_emissive;
uniform vec2 u_world_size;
uniform vec3 u_fog_color;
uniform float u_fog_density;
uniform vec3 u_lamp_color;
uniform vec3 u_lamp_origin;   // world position of the grid's corner, metres
uniform vec3 u_lamp_spacing;  // metres
uniform vec3 u_lamp_grid;     // grid points along x, y, z
out vec4 o_color;
void main() {
  vec3 albedo = texture(u_texture, v_uv).rgb;
  vec3 radiance;
#if KIND == 2
  radiance = u_emissive * albedo;
#else
  vec3 n = v_normal;
  vec3 light = vec3(0.0);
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
  radiance = albedo * light;
#endif
#if FOG
  float fog = exp(-u_fog_density * length(u_camera_position - v_world));
  radiance = mix(u_fog_color, radiance, fog);
#endif
  o_color = vec4(radiance, 1.0);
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
