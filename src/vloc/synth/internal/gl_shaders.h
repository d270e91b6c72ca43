#pragma once

// GLSL 3.30 core sources of the synth renderer (see gl_renderer.h for the outputs).

namespace vloc::synth::internal {

constexpr int kMaxLamps = 32;

constexpr const char* kSceneVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_clip_from_world;
uniform mat4 u_cam_from_world;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out float v_depth;
invariant gl_Position;  // the depth pre-pass and the lighting pass must rasterise identically
void main() {
  v_world = a_position;
  v_normal = a_normal;
  v_uv = a_uv;
  v_depth = (u_cam_from_world * vec4(a_position, 1.0)).z;
  gl_Position = u_clip_from_world * vec4(a_position, 1.0);
}
)";

// Radiance = albedo * (ambient + skylight near openings + sun * shadow + lamps), then fog.
constexpr const char* kRadianceFragmentShader = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in float v_depth;
uniform sampler2D u_texture;
uniform sampler2DShadow u_shadow;
uniform mat4 u_shadow_from_world;
uniform int u_kind;  // 0 indoor, 1 outdoor, 2 emissive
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
uniform int u_num_lamps;
uniform vec3 u_lamp_position[32];
uniform vec3 u_lamp_color[32];
out vec4 o_color;
void main() {
  vec3 albedo = texture(u_texture, v_uv).rgb;
  vec3 to_camera = u_camera_position - v_world;
  vec3 n = normalize(v_normal);
  if (dot(n, to_camera) < 0.0) n = -n;
  vec3 radiance;
  if (u_kind == 2) {
    radiance = u_emissive * albedo;
  } else {
    vec3 light = vec3(0.0);
    float sun_cos = dot(n, u_sun_direction);
    if (sun_cos > 0.0 && dot(u_sun_color, u_sun_color) > 0.0) {
      vec4 s = u_shadow_from_world * vec4(v_world + 0.02 * n, 1.0);
      float visible = 1.0;
      if (all(greaterThan(s.xyz, vec3(0.0))) && all(lessThan(s.xyz, vec3(1.0)))) {
        visible = texture(u_shadow, vec3(s.xy, s.z - 0.0005));
      }
      light += u_sun_color * sun_cos * visible;
    }
    if (u_kind == 1) {
      light += u_sky * (0.6 + 0.4 * n.z);
    } else {
      float d_open = max(min(v_world.y, u_world_size.x - v_world.x), 0.0);
      light += u_ambient + u_sky * exp(-d_open / u_sky_falloff);
      for (int i = 0; i < u_num_lamps; ++i) {
        vec3 l = u_lamp_position[i] - v_world;
        float d2 = dot(l, l);
        float inv_d = inversesqrt(d2);
        float lambert = max(dot(n, l) * inv_d, 0.0);
        float downward = 0.15 + 0.85 * max(l.z * inv_d, 0.0);
        light += u_lamp_color[i] * (lambert * downward / (d2 + 0.25));
      }
    }
    radiance = albedo * light;
  }
  float fog = exp(-u_fog_density * length(to_camera));
  o_color = vec4(mix(u_fog_color, radiance, fog), 1.0);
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
