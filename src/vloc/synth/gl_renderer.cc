#include "vloc/synth/gl_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "vloc/synth/internal/gl_shaders.h"
#include "vloc/synth/lamp_volume.h"
#include "vloc/synth/lightmap.h"
#include "vloc/util/check.h"

namespace vloc::synth {
namespace {

using Matrix4f = Eigen::Matrix4f;

Result<GLuint> CompileProgram(const char* vertex_source, const char* fragment_source) {
  auto compile = [](GLenum type, const char* source) -> Result<GLuint> {
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048];
      glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
      glDeleteShader(shader);
      return Internal(std::string("synth renderer: shader does not compile: ") + log);
    }
    return shader;
  };
  VLOC_ASSIGN_OR_RETURN(const GLuint vs, compile(GL_VERTEX_SHADER, vertex_source));
  VLOC_ASSIGN_OR_RETURN(const GLuint fs, compile(GL_FRAGMENT_SHADER, fragment_source));
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(program, sizeof(log), nullptr, log);
    return Internal(std::string("synth renderer: shaders do not link: ") + log);
  }
  return program;
}

// OpenGL clip coordinates from camera coordinates (x right, y down, z forward) for a pinhole
// camera whose pixel (u, v) is centred at integer coordinates with v down: window x = u + 0.5,
// window y = v + 0.5 (image row 0 is OpenGL's row 0, the bottom one, so read-back needs no flip).
Matrix4f ClipFromCam(const PinholeIntrinsics& k, double near_m, double far_m) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * k.fx / k.width;
  p(0, 2) = 2.0 * (k.cx + 0.5) / k.width - 1.0;
  p(1, 1) = 2.0 * k.fy / k.height;
  p(1, 2) = 2.0 * (k.cy + 0.5) / k.height - 1.0;
  p(2, 2) = (far_m + near_m) / (far_m - near_m);
  p(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  p(3, 2) = 1.0;
  return p.cast<float>();
}

constexpr double kNearM = 0.05, kFarM = 400.0;  // clip planes

struct DrawRange {
  int material = 0;
  GLsizei count = 0;
  size_t index_offset = 0;
  GLint base_vertex = 0;
};

}  // namespace

Status GlRendererOptions::Validate() const {
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
    return InvalidArgument("synth renderer: image size must be in 1..8192, got " +
                           std::to_string(width) + "x" + std::to_string(height));
  }
  if (msaa_samples < 1 || msaa_samples > 16) {
    return InvalidArgument("synth renderer: msaa_samples must be in 1..16");
  }
  if (shadow_map_size < 64 || shadow_map_size > 8192) {
    return InvalidArgument("synth renderer: shadow_map_size must be in 64..8192");
  }
  return Status::Ok();
}

struct GlRenderer::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint depth_program = 0, shadow_program = 0;
  GLuint sensor_programs[4] = {0, 0, 0, 0};  // [2 * blur + noise]
  GLuint radiance_program = 0;  // specialised to the lighting (fog or not)
  // Radiance of the views side by side (2 width x height) and its depth, drawn into scene_fbo
  // (or into msaa_fbo and resolved there).
  GLuint msaa_fbo = 0, msaa_color = 0, msaa_depth = 0;
  GLuint scene_fbo = 0, scene_color = 0, scene_depth = 0;  // textures
  GLuint sensor_fbo = 0, sensor_color = 0;  // 8-bit RGBA, 2 width x height
  GLuint depth_fbo = 0, depth_color = 0, depth_depth = 0;
  GLuint shadow_fbo = 0, shadow_texture = 0;
  GLuint empty_vao = 0;
  GLuint vao = 0, vbo = 0, ibo = 0, lightmap_vbo = 0;
  GLuint lightmap_texture = 0;  // baked light, RGBA16F, lightmap.h
  Eigen::Vector2f inverse_atlas_size = Eigen::Vector2f::Ones();
  std::vector<GLuint> textures;
  std::vector<DrawRange> ranges;
  std::vector<Material> materials;  // without texels
  Lighting lighting;
  bool scene_loaded = false;
  std::vector<std::uint8_t> rgba;  // read-back buffer

  bool MakeCurrent() const { return eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context); }
  void ReleaseScene();
  // Draws every material's triangles; binds each material's texture to unit 0 when asked.
  void DrawScene(bool bind_textures) const;
  Status BakeLight(const World& world, const Lighting& lighting, const LightmapLayout& layout);
};

void GlRenderer::Impl::ReleaseScene() {
  if (!textures.empty()) glDeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
  textures.clear();
  if (lightmap_texture) glDeleteTextures(1, &lightmap_texture);
  lightmap_texture = 0;
  if (radiance_program) glDeleteProgram(radiance_program);
  radiance_program = 0;
  for (GLuint* buffer : {&vbo, &ibo, &lightmap_vbo}) {
    if (*buffer) glDeleteBuffers(1, buffer);
    *buffer = 0;
  }
  if (vao) glDeleteVertexArrays(1, &vao);
  vao = 0;
  ranges.clear();
  scene_loaded = false;
}

void GlRenderer::Impl::DrawScene(bool bind_textures) const {
  glBindVertexArray(vao);
  for (const DrawRange& range : ranges) {
    if (bind_textures) {
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, textures[range.material]);
    }
    glDrawElementsBaseVertex(GL_TRIANGLES, range.count, GL_UNSIGNED_INT,
                             reinterpret_cast<const void*>(range.index_offset), range.base_vertex);
  }
}

GlRenderer::GlRenderer(std::unique_ptr<Impl> impl, const GlRendererOptions& options)
    : impl_(std::move(impl)), options_(options) {}

GlRenderer::~GlRenderer() {
  if (!impl_ || impl_->context == EGL_NO_CONTEXT) return;
  Impl& s = *impl_;
  if (s.MakeCurrent()) {
    s.ReleaseScene();
    const GLuint fbos[] = {s.msaa_fbo, s.scene_fbo, s.sensor_fbo, s.depth_fbo, s.shadow_fbo};
    glDeleteFramebuffers(5, fbos);
    const GLuint rbs[] = {s.msaa_color, s.msaa_depth, s.depth_depth};
    glDeleteRenderbuffers(3, rbs);
    const GLuint tex[] = {s.scene_color, s.scene_depth, s.sensor_color, s.depth_color,
                          s.shadow_texture};
    glDeleteTextures(5, tex);
    glDeleteVertexArrays(1, &s.empty_vao);
    for (GLuint p : {s.depth_program, s.shadow_program, s.sensor_programs[0], s.sensor_programs[1],
                     s.sensor_programs[2], s.sensor_programs[3]}) {
      glDeleteProgram(p);
    }
  }
  eglMakeCurrent(s.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  // The display is shared by every renderer of the process, so it is not terminated here.
  eglDestroyContext(s.display, s.context);
}

namespace {

// A 2D texture of `format` with nearest filtering, attached as colour 0 of the bound framebuffer.
GLuint AttachColorTexture(GLenum format, GLenum data_format, GLenum type, int w, int h) {
  GLuint texture = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  glTexImage2D(GL_TEXTURE_2D, 0, format, w, h, 0, data_format, type, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture, 0);
  return texture;
}

GLuint AttachDepthRenderbuffer(int samples, int w, int h) {
  GLuint buffer = 0;
  glGenRenderbuffers(1, &buffer);
  glBindRenderbuffer(GL_RENDERBUFFER, buffer);
  if (samples > 1) {
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT32F, w, h);
  } else {
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
  }
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, buffer);
  return buffer;
}

}  // namespace

Result<std::unique_ptr<GlRenderer>> GlRenderer::Create(const GlRendererOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  auto impl = std::make_unique<Impl>();
  const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) {
    return Internal("synth renderer: EGL has no eglGetPlatformDisplayEXT (need Mesa's EGL)");
  }
  impl->display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (impl->display == EGL_NO_DISPLAY || !eglInitialize(impl->display, &major, &minor)) {
    return Internal("synth renderer: no surfaceless EGL display (install libegl-mesa0 and "
                    "libgl1-mesa-dri)");
  }
  if (!eglBindAPI(EGL_OPENGL_API)) return Internal("synth renderer: EGL cannot bind OpenGL");
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  impl->context = eglCreateContext(impl->display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT,
                                   context_attributes);
  if (impl->context == EGL_NO_CONTEXT || !impl->MakeCurrent()) {
    return Internal("synth renderer: cannot create an OpenGL 3.3 core context (EGL error " +
                    std::to_string(eglGetError()) + ")");
  }
  Impl& s = *impl;
  VLOC_ASSIGN_OR_RETURN(s.depth_program,
                        CompileProgram(internal::kSceneVertexShader, internal::kDepthFragmentShader));
  VLOC_ASSIGN_OR_RETURN(s.shadow_program,
                        CompileProgram(internal::kShadowVertexShader, internal::kShadowFragmentShader));
  for (int variant = 0; variant < 4; ++variant) {
    const std::string source = "#version 330 core\n#define NOISE " + std::to_string(variant % 2) +
                               "\n#define BLUR " + std::to_string(variant / 2) + "\n" +
                               internal::kSensorFragmentShader;
    VLOC_ASSIGN_OR_RETURN(s.sensor_programs[variant],
                          CompileProgram(internal::kFullScreenVertexShader, source.c_str()));
  }
  glGenVertexArrays(1, &s.empty_vao);

  const int w = options.width, h = options.height, w2 = 2 * options.width;
  const int samples = options.msaa_samples;
  glGenFramebuffers(1, &s.scene_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, s.scene_fbo);
  s.scene_color = AttachColorTexture(GL_RGBA16F, GL_RGBA, GL_FLOAT, w2, h);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);  // blur taps between texels
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glGenTextures(1, &s.scene_depth);
  glBindTexture(GL_TEXTURE_2D, s.scene_depth);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, w2, h, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
               nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, s.scene_depth, 0);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    return Internal("synth renderer: radiance framebuffer incomplete");
  }
  if (samples > 1) {
    glGenFramebuffers(1, &s.msaa_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, s.msaa_fbo);
    glGenRenderbuffers(1, &s.msaa_color);
    glBindRenderbuffer(GL_RENDERBUFFER, s.msaa_color);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA16F, w2, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, s.msaa_color);
    s.msaa_depth = AttachDepthRenderbuffer(samples, w2, h);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      return Internal("synth renderer: multisampled framebuffer incomplete");
    }
  }
  glGenFramebuffers(1, &s.sensor_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, s.sensor_fbo);
  s.sensor_color = AttachColorTexture(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, w2, h);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    return Internal("synth renderer: sensor framebuffer incomplete");
  }
  glGenFramebuffers(1, &s.depth_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, s.depth_fbo);
  s.depth_color = AttachColorTexture(GL_R32F, GL_RED, GL_FLOAT, w, h);
  s.depth_depth = AttachDepthRenderbuffer(1, w, h);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    return Internal("synth renderer: depth framebuffer incomplete");
  }
  // Sun shadow map.
  glGenFramebuffers(1, &s.shadow_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, s.shadow_fbo);
  glGenTextures(1, &s.shadow_texture);
  glBindTexture(GL_TEXTURE_2D, s.shadow_texture);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, options.shadow_map_size,
               options.shadow_map_size, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, s.shadow_texture, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    return Internal("synth renderer: shadow framebuffer incomplete");
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (glGetError() != GL_NO_ERROR) return Internal("synth renderer: OpenGL error during setup");
  return std::unique_ptr<GlRenderer>(new GlRenderer(std::move(impl), options));
}

namespace {

// Sun shadow map projection: orthographic along the sun over the building and its surroundings.
// Returns shadow clip coordinates from world coordinates.
Eigen::Matrix4d ShadowClipFromWorld(const World& world, const Lighting& lighting) {
  const Eigen::Vector3d forward = -lighting.sun_direction.normalized();
  const Eigen::Vector3d helper = std::abs(forward.z()) < 0.9 ? Eigen::Vector3d::UnitZ()
                                                             : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d right = forward.cross(helper).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d light_from_world_rotation;
  light_from_world_rotation << right.transpose(), down.transpose(), forward.transpose();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  const Eigen::Vector3d size = world.size();
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1) ? size.x() + 8.0 : -8.0, (c & 2) ? size.y() + 8.0 : -8.0,
                                 (c & 4) ? size.z() + 6.0 : -0.6);
    const Eigen::Vector3d p = light_from_world_rotation * corner;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Eigen::Matrix4d light_clip = Eigen::Matrix4d::Identity();  // maps [lo, hi] to [-1, 1]^3
  for (int k = 0; k < 3; ++k) {
    light_clip(k, k) = 2.0 / (hi[k] - lo[k]);
    light_clip(k, 3) = -(hi[k] + lo[k]) / (hi[k] - lo[k]);
  }
  Eigen::Matrix4d light_from_world = Eigen::Matrix4d::Identity();
  light_from_world.topLeftCorner<3, 3>() = light_from_world_rotation;
  return light_clip * light_from_world;
}

// Per-vertex lightmap attributes (gl_shaders.h locations 3 and 4), parallel to the vertices.
struct LightmapVertex {
  float texel[2];  // atlas texel coordinates of the vertex
  float rect[4];   // first and last texel centre of the quad's rectangle
};

}  // namespace

Status GlRenderer::LoadScene(const World& world, const Lighting& lighting) {
  Impl& s = *impl_;
  if (!s.MakeCurrent()) return Internal("synth renderer: cannot make the context current");
  s.ReleaseScene();
  s.lighting = lighting;
  VLOC_ASSIGN_OR_RETURN(const LightmapLayout layout, PackLightmaps(world, LightmapOptions()));

  // Geometry: one vertex and index buffer, one draw range per material, and the lightmap
  // coordinates of every vertex.
  std::vector<Vertex> vertices;
  std::vector<LightmapVertex> lightmap_vertices;
  std::vector<std::uint32_t> indices;
  for (size_t m = 0; m < world.meshes().size(); ++m) {
    const Mesh& mesh = world.meshes()[m];
    if (mesh.indices.empty()) continue;
    s.ranges.push_back({mesh.material, static_cast<GLsizei>(mesh.indices.size()),
                        indices.size() * sizeof(std::uint32_t), static_cast<GLint>(vertices.size())});
    vertices.insert(vertices.end(), mesh.vertices.begin(), mesh.vertices.end());
    indices.insert(indices.end(), mesh.indices.begin(), mesh.indices.end());
    for (const LightmapRect& r : layout.rects[m]) {
      const float x0 = static_cast<float>(r.x), y0 = static_cast<float>(r.y);
      const float x1 = x0 + r.width, y1 = y0 + r.height;
      // Corners c, c + edge_u, c + edge_u + edge_v, c + edge_v (world.h).
      const float corners[4][2] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
      for (const auto& corner : corners) {
        lightmap_vertices.push_back(
            {{corner[0], corner[1]}, {x0 + 0.5f, y0 + 0.5f, x1 - 0.5f, y1 - 0.5f}});
      }
    }
  }
  VLOC_CHECK(lightmap_vertices.size() == vertices.size());
  glGenVertexArrays(1, &s.vao);
  glBindVertexArray(s.vao);
  glGenBuffers(1, &s.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, s.vbo);
  glBufferData(GL_ARRAY_BUFFER, vertices.size() * sizeof(Vertex), vertices.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<const void*>(offsetof(Vertex, position)));
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<const void*>(offsetof(Vertex, normal)));
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<const void*>(offsetof(Vertex, uv)));
  glGenBuffers(1, &s.lightmap_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, s.lightmap_vbo);
  glBufferData(GL_ARRAY_BUFFER, lightmap_vertices.size() * sizeof(LightmapVertex),
               lightmap_vertices.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, sizeof(LightmapVertex),
                        reinterpret_cast<const void*>(offsetof(LightmapVertex, texel)));
  glVertexAttribPointer(4, 4, GL_FLOAT, GL_FALSE, sizeof(LightmapVertex),
                        reinterpret_cast<const void*>(offsetof(LightmapVertex, rect)));
  for (GLuint i = 0; i < 5; ++i) glEnableVertexAttribArray(i);
  glGenBuffers(1, &s.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, s.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size() * sizeof(std::uint32_t), indices.data(),
               GL_STATIC_DRAW);

  // Textures as sRGB, so that filtering and lighting work on linear albedo; full mipmap chains.
  s.materials.clear();
  s.textures.assign(world.materials().size(), 0);
  glGenTextures(static_cast<GLsizei>(s.textures.size()), s.textures.data());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  for (size_t i = 0; i < world.materials().size(); ++i) {
    const Material& material = world.materials()[i];
    Material header = material;
    header.texture.rgb.clear();
    s.materials.push_back(std::move(header));
    glBindTexture(GL_TEXTURE_2D, s.textures[i]);
    // Four bytes per texel: llvmpipe samples RGBA8 on its fast path, 3-byte texels on a slow one.
    std::vector<std::uint8_t> rgba(material.texture.rgb.size() / 3 * 4, 255);
    for (size_t t = 0, n = material.texture.rgb.size() / 3; t < n; ++t) {
      std::memcpy(&rgba[4 * t], &material.texture.rgb[3 * t], 3);
    }
    glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, material.texture.width, material.texture.height,
                 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    if (options_.max_anisotropy > 1.0f) {
      glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_ANISOTROPY_EXT, options_.max_anisotropy);
    }
  }

  VLOC_RETURN_IF_ERROR(s.BakeLight(world, lighting, layout));

  const std::string source = "#version 330 core\n#define FOG " +
                             std::to_string(lighting.fog_density_per_m > 0.0) + "\n" +
                             internal::kRadianceFragmentShader;
  VLOC_ASSIGN_OR_RETURN(s.radiance_program,
                        CompileProgram(internal::kSceneVertexShader, source.c_str()));
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (glGetError() != GL_NO_ERROR) return Internal("synth renderer: OpenGL error loading the scene");
  s.scene_loaded = true;
  return Status::Ok();
}

Status GlRenderer::Impl::BakeLight(const World& world, const Lighting& lighting,
                                   const LightmapLayout& layout) {
  // Sun shadow map.
  const Eigen::Matrix4d shadow_clip_from_world = ShadowClipFromWorld(world, lighting);
  Eigen::Matrix4d bias = Eigen::Matrix4d::Identity() * 0.5;
  bias(3, 3) = 1.0;
  bias.topRightCorner<3, 1>().setConstant(0.5);
  const Matrix4f shadow_from_world = (bias * shadow_clip_from_world).cast<float>();
  const bool has_sun = lighting.sun_color.squaredNorm() > 0.0;
  glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
  GLint shadow_size = 0;
  glBindTexture(GL_TEXTURE_2D, shadow_texture);
  glGetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_WIDTH, &shadow_size);
  glViewport(0, 0, shadow_size, shadow_size);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glClear(GL_DEPTH_BUFFER_BIT);
  if (has_sun) {
    glUseProgram(shadow_program);
    const Matrix4f m = shadow_clip_from_world.cast<float>();
    glUniformMatrix4fv(glGetUniformLocation(shadow_program, "u_shadow_clip_from_world"), 1,
                       GL_FALSE, m.data());
    DrawScene(false);
  }
  glDisable(GL_DEPTH_TEST);

  // Lamp light, baked into one 3D texture of six slabs (lamp_volume.h, gl_shaders.h).
  const std::vector<Eigen::Vector3d> lamps = SwitchedOnLamps(world, lighting);
  const bool lamps_on = !lamps.empty() && lighting.lamp_color.squaredNorm() > 0.0;
  GLuint lamp_texture = 0;
  Eigen::Vector3f lamp_origin = Eigen::Vector3f::Zero(), lamp_spacing = Eigen::Vector3f::Ones(),
                  lamp_grid = Eigen::Vector3f::Ones();
  if (lamps_on) {
    // Sampled only by the bake; lamp light is smooth at this spacing away from the tubes (a
    // quarter of the grid points of lamp_volume.h's defaults, 1 s less setup per session).
    const LampVolume volume = BakeLampVolume(lamps, world.size(), 0.25, 0.15);
    const size_t points = volume.irradiance.size() / 6;
    std::vector<float> slabs(6 * points);
    for (size_t d = 0; d < 6; ++d) {
      for (size_t i = 0; i < points; ++i) slabs[d * points + i] = volume.irradiance[6 * i + d];
    }
    glGenTextures(1, &lamp_texture);
    glBindTexture(GL_TEXTURE_3D, lamp_texture);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_R16F, volume.size[0], volume.size[1], 6 * volume.size[2], 0,
                 GL_RED, GL_FLOAT, slabs.data());
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) {
      glTexParameteri(GL_TEXTURE_3D, wrap, GL_CLAMP_TO_EDGE);
    }
    lamp_origin = volume.origin.cast<float>();
    lamp_spacing = volume.spacing.cast<float>();
    for (int k = 0; k < 3; ++k) lamp_grid[k] = static_cast<float>(volume.size[k]);
  }

  // The lightmap atlas and a framebuffer to bake into.
  inverse_atlas_size = Eigen::Vector2f(1.0f / layout.width, 1.0f / layout.height);
  GLuint bake_fbo = 0;
  glGenFramebuffers(1, &bake_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, bake_fbo);
  glGenTextures(1, &lightmap_texture);
  glBindTexture(GL_TEXTURE_2D, lightmap_texture);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA16F, layout.width, layout.height, 0, GL_RGBA, GL_FLOAT,
               nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, lightmap_texture, 0);
  Status status = Status::Ok();
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    status = Internal("synth renderer: lightmap framebuffer incomplete");
  }
  glViewport(0, 0, layout.width, layout.height);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, shadow_texture);
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_3D, lamp_texture);

  // One program per material kind with only the terms this lighting has.
  GLuint programs[3] = {0, 0, 0};
  const Eigen::Vector2f world_size = world.size().head<2>().cast<float>();
  for (int kind = 0; kind < 3 && status.ok(); ++kind) {
    const std::string source =
        "#version 330 core\n#define KIND " + std::to_string(kind) + "\n#define SUN " +
        std::to_string(has_sun) + "\n#define SKY " + std::to_string(lighting.sky.squaredNorm() > 0.0) +
        "\n#define LAMPS " + std::to_string(lamps_on) + "\n" + internal::kBakeFragmentShader;
    auto program = CompileProgram(internal::kBakeVertexShader, source.c_str());
    if (!program.ok()) {
      status = program.status();
      break;
    }
    const GLuint p = programs[kind] = *program;
    glUseProgram(p);
    auto set3 = [&](const char* name, const Eigen::Vector3d& v) {
      const Eigen::Vector3f f = v.cast<float>();
      glUniform3fv(glGetUniformLocation(p, name), 1, f.data());
    };
    auto set3f = [&](const char* name, const Eigen::Vector3f& v) {
      glUniform3fv(glGetUniformLocation(p, name), 1, v.data());
    };
    glUniform2fv(glGetUniformLocation(p, "u_inverse_atlas_size"), 1, inverse_atlas_size.data());
    glUniformMatrix4fv(glGetUniformLocation(p, "u_shadow_from_world"), 1, GL_FALSE,
                       shadow_from_world.data());
    set3("u_ambient", lighting.ambient);
    set3("u_sky", lighting.sky);
    glUniform1f(glGetUniformLocation(p, "u_sky_falloff"), static_cast<float>(lighting.sky_falloff_m));
    set3("u_sun_direction", lighting.sun_direction.normalized());
    set3("u_sun_color", lighting.sun_color);
    glUniform2fv(glGetUniformLocation(p, "u_world_size"), 1, world_size.data());
    set3("u_lamp_color", lighting.lamp_color);
    set3f("u_lamp_origin", lamp_origin);
    set3f("u_lamp_spacing", lamp_spacing);
    set3f("u_lamp_grid", lamp_grid);
    glUniform1i(glGetUniformLocation(p, "u_shadow"), 1);
    glUniform1i(glGetUniformLocation(p, "u_lamp_volume"), 2);
  }
  if (status.ok()) {
    glBindVertexArray(vao);
    for (const DrawRange& range : ranges) {
      const Material& material = materials[range.material];
      const GLuint p = programs[static_cast<int>(material.kind)];
      glUseProgram(p);
      if (material.kind == MaterialKind::kEmissive) {
        Eigen::Vector3f emissive = Eigen::Vector3f::Zero();
        if (material.lamp_group < 0 || lighting.lamp_groups_on[material.lamp_group % 3]) {
          emissive = lighting.lamp_tube_radiance.cast<float>();
        }
        glUniform3fv(glGetUniformLocation(p, "u_emissive"), 1, emissive.data());
      }
      glDrawElementsBaseVertex(GL_TRIANGLES, range.count, GL_UNSIGNED_INT,
                               reinterpret_cast<const void*>(range.index_offset), range.base_vertex);
    }
    glFinish();
  }
  for (GLuint p : programs) {
    if (p) glDeleteProgram(p);
  }
  if (lamp_texture) glDeleteTextures(1, &lamp_texture);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteFramebuffers(1, &bake_fbo);
  return status;
}

namespace {

Status CheckIntrinsics(const PinholeIntrinsics& k, const GlRendererOptions& options) {
  if (k.width != options.width || k.height != options.height) {
    return InvalidArgument("synth renderer: intrinsics are for " + std::to_string(k.width) + "x" +
                           std::to_string(k.height) + ", renderer is " +
                           std::to_string(options.width) + "x" + std::to_string(options.height));
  }
  return Status::Ok();
}

}  // namespace

Status GlRenderer::RenderColor(const std::vector<ColorView>& views,
                               const PinholeIntrinsics& intrinsics, const SensorModel& sensor,
                               double exposure_scale, std::vector<RgbImage>* images) {
  Impl& s = *impl_;
  if (!s.scene_loaded) return InvalidArgument("synth renderer: RenderColor() before LoadScene()");
  VLOC_RETURN_IF_ERROR(CheckIntrinsics(intrinsics, options_));
  if (views.empty() || views.size() > 2) {
    return InvalidArgument("synth renderer: RenderColor() takes 1 or 2 views, got " +
                           std::to_string(views.size()));
  }
  const size_t sub_exposures = views[0].cam_from_worlds.size();
  for (const ColorView& view : views) {
    if (view.cam_from_worlds.empty() || view.cam_from_worlds.size() != sub_exposures ||
        sub_exposures > static_cast<size_t>(kMaxSubExposures)) {
      return InvalidArgument("synth renderer: views need the same number (1.." +
                             std::to_string(kMaxSubExposures) + ") of poses");
    }
  }
  if (!s.MakeCurrent()) return Internal("synth renderer: cannot make the context current");
  const int w = options_.width, h = options_.height;
  const int num_views = static_cast<int>(views.size());
  const Matrix4f clip_from_cam = ClipFromCam(intrinsics, kNearM, kFarM);

  // Radiance and depth at the middle sub-exposure's pose; the others come from reprojecting it.
  const size_t middle = sub_exposures / 2;
  const bool msaa = options_.msaa_samples > 1;
  glBindFramebuffer(GL_FRAMEBUFFER, msaa ? s.msaa_fbo : s.scene_fbo);
  glViewport(0, 0, num_views * w, h);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  const GLuint program = s.radiance_program;
  glUseProgram(program);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, s.lightmap_texture);
  glUniform1i(glGetUniformLocation(program, "u_texture"), 0);
  glUniform1i(glGetUniformLocation(program, "u_lightmap"), 1);
  glUniform2fv(glGetUniformLocation(program, "u_inverse_atlas_size"), 1, s.inverse_atlas_size.data());
  const Eigen::Vector3f fog_color = s.lighting.fog_color.cast<float>();
  glUniform3fv(glGetUniformLocation(program, "u_fog_color"), 1, fog_color.data());
  glUniform1f(glGetUniformLocation(program, "u_fog_density"),
              static_cast<float>(s.lighting.fog_density_per_m));
  for (int v = 0; v < num_views; ++v) {
    const Rigid3d& cam_from_world = views[v].cam_from_worlds[middle];
    const Matrix4f cam_from_world_m = cam_from_world.ToMatrix4().cast<float>();
    const Eigen::Vector3f camera_position = cam_from_world.Inverse().translation.cast<float>();
    const Matrix4f clip_from_world = clip_from_cam * cam_from_world_m;
    glViewport(v * w, 0, w, h);
    glUniformMatrix4fv(glGetUniformLocation(program, "u_clip_from_world"), 1, GL_FALSE,
                       clip_from_world.data());
    glUniformMatrix4fv(glGetUniformLocation(program, "u_cam_from_world"), 1, GL_FALSE,
                       cam_from_world_m.data());
    glUniform3fv(glGetUniformLocation(program, "u_camera_position"), 1, camera_position.data());
    s.DrawScene(true);
  }
  glDisable(GL_DEPTH_TEST);
  if (msaa) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, s.msaa_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, s.scene_fbo);
    glBlitFramebuffer(0, 0, num_views * w, h, 0, 0, num_views * w, h,
                      GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT, GL_NEAREST);
  }

  // The camera's response, into 8 bits.
  const bool noisy = sensor.read_noise > 0.0 || sensor.shot_noise > 0.0;
  const bool blur = sub_exposures > 1;
  const GLuint p = s.sensor_programs[2 * blur + noisy];
  glBindFramebuffer(GL_FRAMEBUFFER, s.sensor_fbo);
  glViewport(0, 0, num_views * w, h);
  glUseProgram(p);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, s.scene_color);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, s.scene_depth);
  const Lighting& l = s.lighting;
  const Eigen::Vector3f background =
      (l.fog_density_per_m > 0.0 ? l.fog_color : l.background).cast<float>();
  const Eigen::Vector3f white_balance = sensor.white_balance.cast<float>();
  glUniform1i(glGetUniformLocation(p, "u_radiance"), 0);
  if (blur) {
    // Sub-exposure k's camera from the rendered (middle) camera, per view.
    std::vector<float> cam_from_middle(16 * kMaxSubExposures * 2, 0.0f);
    for (int v = 0; v < num_views; ++v) {
      const Rigid3d middle_from_world = views[v].cam_from_worlds[middle];
      for (size_t k = 0; k < sub_exposures; ++k) {
        const Matrix4f m =
            (views[v].cam_from_worlds[k] * middle_from_world.Inverse()).ToMatrix4().cast<float>();
        std::memcpy(&cam_from_middle[16 * (v * kMaxSubExposures + k)], m.data(), 16 * sizeof(float));
      }
    }
    glUniformMatrix4fv(glGetUniformLocation(p, "u_cam_from_middle"), 2 * kMaxSubExposures, GL_FALSE,
                       cam_from_middle.data());
    glUniform1i(glGetUniformLocation(p, "u_depth"), 1);
    glUniform1i(glGetUniformLocation(p, "u_count"), static_cast<GLint>(sub_exposures));
    glUniform4f(glGetUniformLocation(p, "u_pinhole"), static_cast<float>(intrinsics.fx),
                static_cast<float>(intrinsics.fy), static_cast<float>(intrinsics.cx),
                static_cast<float>(intrinsics.cy));
    glUniform2f(glGetUniformLocation(p, "u_near_far"), static_cast<float>(kNearM),
                static_cast<float>(kFarM));
    glUniform2f(glGetUniformLocation(p, "u_view_size"), static_cast<float>(w), static_cast<float>(h));
    glUniform2f(glGetUniformLocation(p, "u_inverse_target_size"), 1.0f / (2 * w), 1.0f / h);
  }
  glUniform3fv(glGetUniformLocation(p, "u_background"), 1, background.data());
  glUniform1f(glGetUniformLocation(p, "u_exposure"), static_cast<float>(sensor.exposure * exposure_scale));
  glUniform3fv(glGetUniformLocation(p, "u_white_balance"), 1, white_balance.data());
  glUniform1f(glGetUniformLocation(p, "u_contrast"), static_cast<float>(sensor.contrast));
  glUniform1f(glGetUniformLocation(p, "u_black_level"), static_cast<float>(sensor.black_level));
  glUniform1f(glGetUniformLocation(p, "u_inv_gamma"), static_cast<float>(1.0 / sensor.gamma));
  glUniform1f(glGetUniformLocation(p, "u_read2"), static_cast<float>(sensor.read_noise * sensor.read_noise));
  glUniform1f(glGetUniformLocation(p, "u_shot"), static_cast<float>(sensor.shot_noise));
  glUniform1i(glGetUniformLocation(p, "u_view_width"), w);
  auto seed32 = [](std::uint64_t seed) {
    return static_cast<GLuint>(seed ^ (seed >> 32));
  };
  glUniform1ui(glGetUniformLocation(p, "u_seed0"), seed32(views[0].noise_seed));
  glUniform1ui(glGetUniformLocation(p, "u_seed1"), seed32(views.back().noise_seed));
  glBindVertexArray(s.empty_vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);

  // One read-back of all views; split into RGB images.
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  s.rgba.resize(static_cast<size_t>(4) * num_views * w * h);
  glReadPixels(0, 0, num_views * w, h, GL_RGBA, GL_UNSIGNED_BYTE, s.rgba.data());
  images->resize(views.size());
  for (int v = 0; v < num_views; ++v) {
    RgbImage& image = (*images)[v];
    if (image.width != w || image.height != h) image = RgbImage(w, h);
    for (int row = 0; row < h; ++row) {
      const std::uint8_t* in = &s.rgba[4 * (static_cast<size_t>(row) * num_views * w + v * w)];
      std::uint8_t* out = image.at(0, row);
      for (int u = 0; u < w; ++u, in += 4, out += 3) {
        out[0] = in[0];
        out[1] = in[1];
        out[2] = in[2];
      }
    }
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (glGetError() != GL_NO_ERROR) return Internal("synth renderer: OpenGL error while rendering");
  return Status::Ok();
}

Status GlRenderer::RenderDepth(const Rigid3d& cam_from_world, const PinholeIntrinsics& intrinsics,
                               DepthImage* depth) {
  Impl& s = *impl_;
  if (!s.scene_loaded) return InvalidArgument("synth renderer: RenderDepth() before LoadScene()");
  VLOC_RETURN_IF_ERROR(CheckIntrinsics(intrinsics, options_));
  if (!s.MakeCurrent()) return Internal("synth renderer: cannot make the context current");
  const int w = options_.width, h = options_.height;
  const Matrix4f cam_from_world_m = cam_from_world.ToMatrix4().cast<float>();
  const Matrix4f clip_from_world = ClipFromCam(intrinsics, kNearM, kFarM) * cam_from_world_m;
  glBindFramebuffer(GL_FRAMEBUFFER, s.depth_fbo);
  glViewport(0, 0, w, h);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const GLuint p = s.depth_program;
  glUseProgram(p);
  glUniformMatrix4fv(glGetUniformLocation(p, "u_clip_from_world"), 1, GL_FALSE, clip_from_world.data());
  glUniformMatrix4fv(glGetUniformLocation(p, "u_cam_from_world"), 1, GL_FALSE, cam_from_world_m.data());
  s.DrawScene(false);
  glDisable(GL_DEPTH_TEST);
  if (depth->width != w || depth->height != h) *depth = DepthImage(w, h);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, depth->data.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (glGetError() != GL_NO_ERROR) return Internal("synth renderer: OpenGL error while rendering");
  return Status::Ok();
}

}  // namespace vloc::synth
