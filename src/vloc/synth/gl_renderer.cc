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
// window y = height - (v + 0.5).
Matrix4f ClipFromCam(const PinholeIntrinsics& k, double near_m, double far_m) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * k.fx / k.width;
  p(0, 2) = 2.0 * (k.cx + 0.5) / k.width - 1.0;
  p(1, 1) = -2.0 * k.fy / k.height;
  p(1, 2) = 1.0 - 2.0 * (k.cy + 0.5) / k.height;
  p(2, 2) = (far_m + near_m) / (far_m - near_m);
  p(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  p(3, 2) = 1.0;
  return p.cast<float>();
}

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
  GLuint radiance_programs[3] = {0, 0, 0};  // per MaterialKind, specialised to the lighting
  GLuint msaa_fbo = 0, msaa_color = 0, msaa_depth = 0;
  GLuint resolve_fbo = 0, resolve_color = 0;
  GLuint depth_fbo = 0, depth_color = 0, depth_depth = 0;
  GLuint shadow_fbo = 0, shadow_texture = 0;
  GLuint vao = 0, vbo = 0, ibo = 0;
  std::vector<GLuint> textures;
  std::vector<DrawRange> ranges;
  std::vector<Material> materials;  // without texels
  Lighting lighting;
  Matrix4f shadow_from_world = Matrix4f::Identity();
  Eigen::Vector2f world_size = Eigen::Vector2f::Zero();
  GLuint lamp_texture = 0;
  Eigen::Vector3f lamp_origin = Eigen::Vector3f::Zero(), lamp_spacing = Eigen::Vector3f::Ones(),
                  lamp_grid = Eigen::Vector3f::Ones();
  bool scene_loaded = false;

  bool MakeCurrent() const { return eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context); }
  void ReleaseScene();
  void DrawScene(GLuint program, bool with_materials) const;
};

void GlRenderer::Impl::ReleaseScene() {
  if (!textures.empty()) glDeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
  textures.clear();
  if (lamp_texture) glDeleteTextures(1, &lamp_texture);
  lamp_texture = 0;
  for (GLuint& program : radiance_programs) {
    if (program) glDeleteProgram(program);
    program = 0;
  }
  if (vbo) glDeleteBuffers(1, &vbo);
  if (ibo) glDeleteBuffers(1, &ibo);
  if (vao) glDeleteVertexArrays(1, &vao);
  vbo = ibo = vao = 0;
  ranges.clear();
  scene_loaded = false;
}

void GlRenderer::Impl::DrawScene(GLuint program, bool with_materials) const {
  glBindVertexArray(vao);
  for (const DrawRange& range : ranges) {
    if (with_materials) {
      const Material& material = materials[range.material];
      program = radiance_programs[static_cast<int>(material.kind)];
      glUseProgram(program);
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, textures[range.material]);
      if (material.kind == MaterialKind::kEmissive) {
        Eigen::Vector3f emissive = Eigen::Vector3f::Zero();
        if (material.lamp_group < 0 || lighting.lamp_groups_on[material.lamp_group % 3]) {
          emissive = lighting.lamp_tube_radiance.cast<float>();
        }
        glUniform3fv(glGetUniformLocation(program, "u_emissive"), 1, emissive.data());
      }
    }
    glDrawElementsBaseVertex(GL_TRIANGLES, range.count, GL_UNSIGNED_INT,
                             reinterpret_cast<const void*>(range.index_offset), range.base_vertex);
  }
}

GlRenderer::GlRenderer(std::unique_ptr<Impl> impl, const GlRendererOptions& options)
    : impl_(std::move(impl)), options_(options) {}

GlRenderer::~GlRenderer() {
  if (!impl_ || impl_->context == EGL_NO_CONTEXT) return;
  if (impl_->MakeCurrent()) {
    impl_->ReleaseScene();
    const GLuint fbos[] = {impl_->msaa_fbo, impl_->resolve_fbo, impl_->depth_fbo, impl_->shadow_fbo};
    glDeleteFramebuffers(4, fbos);
    const GLuint rbs[] = {impl_->msaa_color, impl_->msaa_depth, impl_->depth_depth};
    glDeleteRenderbuffers(3, rbs);
    const GLuint tex[] = {impl_->resolve_color, impl_->depth_color, impl_->shadow_texture};
    glDeleteTextures(3, tex);
    glDeleteProgram(impl_->depth_program);
    glDeleteProgram(impl_->shadow_program);
  }
  eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  // The display is shared by every renderer of the process, so it is not terminated here.
  eglDestroyContext(impl_->display, impl_->context);
}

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
  VLOC_ASSIGN_OR_RETURN(impl->depth_program,
                        CompileProgram(internal::kSceneVertexShader, internal::kDepthFragmentShader));
  VLOC_ASSIGN_OR_RETURN(impl->shadow_program,
                        CompileProgram(internal::kShadowVertexShader, internal::kShadowFragmentShader));

  const int w = options.width, h = options.height;
  // Multisampled radiance target and its single-sample resolve texture.
  glGenFramebuffers(1, &impl->msaa_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, impl->msaa_fbo);
  glGenRenderbuffers(1, &impl->msaa_color);
  glBindRenderbuffer(GL_RENDERBUFFER, impl->msaa_color);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, options.msaa_samples, GL_RGBA16F, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, impl->msaa_color);
  glGenRenderbuffers(1, &impl->msaa_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, impl->msaa_depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, options.msaa_samples, GL_DEPTH_COMPONENT32F, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, impl->msaa_depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    return Internal("synth renderer: multisampled framebuffer incomplete");
  }
  glGenFramebuffers(1, &impl->resolve_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, impl->resolve_fbo);
  glGenTextures(1, &impl->resolve_color);
  glBindTexture(GL_TEXTURE_2D, impl->resolve_color);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA16F, w, h, 0, GL_RGBA, GL_FLOAT, nullptr);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, impl->resolve_color, 0);
  // Single-sample depth target: camera z in a float colour attachment.
  glGenFramebuffers(1, &impl->depth_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, impl->depth_fbo);
  glGenTextures(1, &impl->depth_color);
  glBindTexture(GL_TEXTURE_2D, impl->depth_color);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, w, h, 0, GL_RED, GL_FLOAT, nullptr);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, impl->depth_color, 0);
  glGenRenderbuffers(1, &impl->depth_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, impl->depth_depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, impl->depth_depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    return Internal("synth renderer: depth framebuffer incomplete");
  }
  // Sun shadow map.
  glGenFramebuffers(1, &impl->shadow_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, impl->shadow_fbo);
  glGenTextures(1, &impl->shadow_texture);
  glBindTexture(GL_TEXTURE_2D, impl->shadow_texture);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, options.shadow_map_size,
               options.shadow_map_size, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, impl->shadow_texture, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    return Internal("synth renderer: shadow framebuffer incomplete");
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (glGetError() != GL_NO_ERROR) return Internal("synth renderer: OpenGL error during setup");
  return std::unique_ptr<GlRenderer>(new GlRenderer(std::move(impl), options));
}

Status GlRenderer::LoadScene(const World& world, const Lighting& lighting) {
  Impl& s = *impl_;
  if (!s.MakeCurrent()) return Internal("synth renderer: cannot make the context current");
  s.ReleaseScene();
  s.lighting = lighting;
  s.world_size = world.size().head<2>().cast<float>();

  // Geometry: one vertex and index buffer, one draw range per material.
  std::vector<Vertex> vertices;
  std::vector<std::uint32_t> indices;
  for (const Mesh& mesh : world.meshes()) {
    if (mesh.indices.empty()) continue;
    s.ranges.push_back({mesh.material, static_cast<GLsizei>(mesh.indices.size()),
                        indices.size() * sizeof(std::uint32_t), static_cast<GLint>(vertices.size())});
    vertices.insert(vertices.end(), mesh.vertices.begin(), mesh.vertices.end());
    indices.insert(indices.end(), mesh.indices.begin(), mesh.indices.end());
  }
  glGenVertexArrays(1, &s.vao);
  glBindVertexArray(s.vao);
  glGenBuffers(1, &s.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, s.vbo);
  glBufferData(GL_ARRAY_BUFFER, vertices.size() * sizeof(Vertex), vertices.data(), GL_STATIC_DRAW);
  glGenBuffers(1, &s.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, s.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size() * sizeof(std::uint32_t), indices.data(),
               GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<const void*>(offsetof(Vertex, position)));
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<const void*>(offsetof(Vertex, normal)));
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<const void*>(offsetof(Vertex, uv)));
  for (GLuint i = 0; i < 3; ++i) glEnableVertexAttribArray(i);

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

  // Lamp light, baked into one 3D texture of six slabs (lamp_volume.h, gl_shaders.h).
  const std::vector<Eigen::Vector3d> lamps = SwitchedOnLamps(world, lighting);
  const bool lamps_on = !lamps.empty() && lighting.lamp_color.squaredNorm() > 0.0;
  if (lamps_on) {
    const LampVolume volume = BakeLampVolume(lamps, world.size());
    const size_t points = volume.irradiance.size() / 6;
    std::vector<float> slabs(6 * points);
    for (size_t d = 0; d < 6; ++d) {
      for (size_t i = 0; i < points; ++i) slabs[d * points + i] = volume.irradiance[6 * i + d];
    }
    glGenTextures(1, &s.lamp_texture);
    glBindTexture(GL_TEXTURE_3D, s.lamp_texture);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_R16F, volume.size[0], volume.size[1], 6 * volume.size[2], 0,
                 GL_RED, GL_FLOAT, slabs.data());
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) {
      glTexParameteri(GL_TEXTURE_3D, wrap, GL_CLAMP_TO_EDGE);
    }
    s.lamp_origin = volume.origin.cast<float>();
    s.lamp_spacing = volume.spacing.cast<float>();
    for (int k = 0; k < 3; ++k) s.lamp_grid[k] = static_cast<float>(volume.size[k]);
  }

  // One radiance program per material kind with only the terms this lighting has.
  const bool has_sun = lighting.sun_color.squaredNorm() > 0.0;
  const bool has_sky = lighting.sky.squaredNorm() > 0.0;
  const bool has_fog = lighting.fog_density_per_m > 0.0;
  for (int kind = 0; kind < 3; ++kind) {
    const std::string source = "#version 330 core\n#define KIND " + std::to_string(kind) +
                               "\n#define SUN " + std::to_string(has_sun) + "\n#define SKY " +
                               std::to_string(has_sky) + "\n#define LAMPS " +
                               std::to_string(lamps_on) + "\n#define FOG " +
                               std::to_string(has_fog) + "\n" + internal::kRadianceFragmentShader;
    VLOC_ASSIGN_OR_RETURN(s.radiance_programs[kind],
                          CompileProgram(internal::kSceneVertexShader, source.c_str()));
  }

  // Sun shadow map: orthographic along the sun over the building and its surroundings.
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
  const Eigen::Matrix4d shadow_clip_from_world = light_clip * light_from_world;
  Eigen::Matrix4d bias = Eigen::Matrix4d::Identity() * 0.5;
  bias(3, 3) = 1.0;
  bias.topRightCorner<3, 1>().setConstant(0.5);
  s.shadow_from_world = (bias * shadow_clip_from_world).cast<float>();

  glBindFramebuffer(GL_FRAMEBUFFER, s.shadow_fbo);
  glViewport(0, 0, options_.shadow_map_size, options_.shadow_map_size);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glClear(GL_DEPTH_BUFFER_BIT);
  if (lighting.sun_color.squaredNorm() > 0.0) {
    glUseProgram(s.shadow_program);
    const Matrix4f m = shadow_clip_from_world.cast<float>();
    glUniformMatrix4fv(glGetUniformLocation(s.shadow_program, "u_shadow_clip_from_world"), 1,
                       GL_FALSE, m.data());
    s.DrawScene(s.shadow_program, false);
  }
  glFinish();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (glGetError() != GL_NO_ERROR) return Internal("synth renderer: OpenGL error loading the scene");
  s.scene_loaded = true;
  return Status::Ok();
}

Status GlRenderer::Render(const Rigid3d& cam_from_world, const PinholeIntrinsics& intrinsics,
                          RadianceImage* radiance, DepthImage* depth) {
  Impl& s = *impl_;
  if (!s.scene_loaded) return InvalidArgument("synth renderer: Render() before LoadScene()");
  if (intrinsics.width != options_.width || intrinsics.height != options_.height) {
    return InvalidArgument("synth renderer: intrinsics are for " + std::to_string(intrinsics.width) +
                           "x" + std::to_string(intrinsics.height) + ", renderer is " +
                           std::to_string(options_.width) + "x" + std::to_string(options_.height));
  }
  if (!s.MakeCurrent()) return Internal("synth renderer: cannot make the context current");
  const int w = options_.width, h = options_.height;
  const Matrix4f cam_from_world_m = cam_from_world.ToMatrix4().cast<float>();
  const Matrix4f clip_from_world = ClipFromCam(intrinsics, 0.05, 400.0) * cam_from_world_m;
  const Eigen::Vector3f camera_position = cam_from_world.Inverse().translation.cast<float>();
  glViewport(0, 0, w, h);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  std::vector<float> rows;

  if (radiance != nullptr) {
    const Lighting& l = s.lighting;
    glBindFramebuffer(GL_FRAMEBUFFER, s.msaa_fbo);
    const Eigen::Vector3d bg = l.fog_density_per_m > 0.0 ? l.fog_color : l.background;
    glClearColor(static_cast<float>(bg.x()), static_cast<float>(bg.y()), static_cast<float>(bg.z()), 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    // Depth pre-pass with the cheap shader, so the lighting shader runs once per visible pixel.
    glUseProgram(s.depth_program);
    glUniformMatrix4fv(glGetUniformLocation(s.depth_program, "u_clip_from_world"), 1, GL_FALSE,
                       clip_from_world.data());
    glUniformMatrix4fv(glGetUniformLocation(s.depth_program, "u_cam_from_world"), 1, GL_FALSE,
                       cam_from_world_m.data());
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    s.DrawScene(s.depth_program, false);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    for (const GLuint p : s.radiance_programs) {
      glUseProgram(p);
      auto set3 = [&](const char* name, const Eigen::Vector3d& v) {
        const Eigen::Vector3f f = v.cast<float>();
        glUniform3fv(glGetUniformLocation(p, name), 1, f.data());
      };
      auto set3f = [&](const char* name, const Eigen::Vector3f& v) {
        glUniform3fv(glGetUniformLocation(p, name), 1, v.data());
      };
      glUniformMatrix4fv(glGetUniformLocation(p, "u_clip_from_world"), 1, GL_FALSE, clip_from_world.data());
      glUniformMatrix4fv(glGetUniformLocation(p, "u_cam_from_world"), 1, GL_FALSE, cam_from_world_m.data());
      glUniformMatrix4fv(glGetUniformLocation(p, "u_shadow_from_world"), 1, GL_FALSE,
                         s.shadow_from_world.data());
      set3f("u_camera_position", camera_position);
      set3("u_ambient", l.ambient);
      set3("u_sky", l.sky);
      glUniform1f(glGetUniformLocation(p, "u_sky_falloff"), static_cast<float>(l.sky_falloff_m));
      set3("u_sun_direction", l.sun_direction.normalized());
      set3("u_sun_color", l.sun_color);
      set3("u_fog_color", l.fog_color);
      glUniform1f(glGetUniformLocation(p, "u_fog_density"), static_cast<float>(l.fog_density_per_m));
      glUniform2fv(glGetUniformLocation(p, "u_world_size"), 1, s.world_size.data());
      set3("u_lamp_color", l.lamp_color);
      set3f("u_lamp_origin", s.lamp_origin);
      set3f("u_lamp_spacing", s.lamp_spacing);
      set3f("u_lamp_grid", s.lamp_grid);
      glUniform1i(glGetUniformLocation(p, "u_texture"), 0);
      glUniform1i(glGetUniformLocation(p, "u_shadow"), 1);
      glUniform1i(glGetUniformLocation(p, "u_lamp_volume"), 2);
    }
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, s.shadow_texture);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_3D, s.lamp_texture);
    const GLuint p = s.radiance_programs[0];
    s.DrawScene(p, true);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, s.msaa_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, s.resolve_fbo);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, s.resolve_fbo);
    rows.resize(static_cast<size_t>(3) * w * h);
    glReadPixels(0, 0, w, h, GL_RGB, GL_FLOAT, rows.data());
    *radiance = RadianceImage(w, h);
    const size_t row_floats = static_cast<size_t>(3) * w;
    for (int v = 0; v < h; ++v) {  // OpenGL's first row is the bottom one
      std::memcpy(&radiance->data[v * row_floats], &rows[(h - 1 - v) * row_floats],
                  row_floats * sizeof(float));
    }
  }
  if (depth != nullptr) {
    glBindFramebuffer(GL_FRAMEBUFFER, s.depth_fbo);
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const GLuint p = s.depth_program;
    glUseProgram(p);
    glUniformMatrix4fv(glGetUniformLocation(p, "u_clip_from_world"), 1, GL_FALSE, clip_from_world.data());
    glUniformMatrix4fv(glGetUniformLocation(p, "u_cam_from_world"), 1, GL_FALSE, cam_from_world_m.data());
    s.DrawScene(p, false);
    rows.resize(static_cast<size_t>(w) * h);
    glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, rows.data());
    *depth = DepthImage(w, h);
    for (int v = 0; v < h; ++v) {
      std::memcpy(&depth->data[static_cast<size_t>(v) * w], &rows[static_cast<size_t>(h - 1 - v) * w],
                  w * sizeof(float));
    }
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (glGetError() != GL_NO_ERROR) return Internal("synth renderer: OpenGL error while rendering");
  return Status::Ok();
}

}  // namespace vloc::synth
