#pragma once

// GlRenderer: rasterises a synth::World with OpenGL 3.3 core through Mesa's software renderer
// (llvmpipe), headless through EGL's surfaceless platform. No display or GPU is needed.
//
// Why OpenGL and not a hand-written rasteriser: llvmpipe gives perspective-correct, mipmapped,
// anisotropically filtered texturing, 4x multisampled edges, exact occlusion and a sun shadow
// map in ~400 lines here, and renders a 640x480 stereo pair with depth in a few milliseconds
// on two cores, faster than a compact CPU rasteriser with the same filtering would be.
//
// Outputs per view: linear scene radiance (RGB float, before the camera's response) and depth
// along the camera z axis in metres, rendered into a 32-bit float colour attachment from the
// perspective-correct interpolation of the camera-frame z (exact for planar triangles up to float
// rounding; 0 = nothing hit). Camera frame: x right, y down, z forward; pixel (u, v) centred at
// integer coordinates, v down. Near and far planes 0.05 m and 400 m.
//
// Not thread-safe; one renderer per thread. Each call makes its context current.

#include <memory>

#include "vloc/geometry/rigid3d.h"
#include "vloc/synth/image.h"
#include "vloc/synth/lighting.h"
#include "vloc/synth/world.h"
#include "vloc/util/status.h"

namespace vloc::synth {

struct GlRendererOptions {
  int width = 640;
  int height = 480;
  int msaa_samples = 4;       // 1 = no multisampling
  float max_anisotropy = 1.0f;  // > 1 is slow on llvmpipe
  int shadow_map_size = 2048;

  Status Validate() const;
};

class GlRenderer {
 public:
  // Fails (kInternal) when no EGL display or OpenGL 3.3 core context can be created.
  static Result<std::unique_ptr<GlRenderer>> Create(const GlRendererOptions& options);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  // Uploads the world's meshes and textures, and renders the sun's shadow map for `lighting`.
  // Replaces any scene loaded before.
  Status LoadScene(const World& world, const Lighting& lighting);

  // Renders the loaded scene. `intrinsics` must have the renderer's width and height. Either
  // output may be null.
  Status Render(const Rigid3d& cam_from_world, const PinholeIntrinsics& intrinsics,
                RadianceImage* radiance, DepthImage* depth);

  const GlRendererOptions& options() const { return options_; }

 private:
  struct Impl;
  explicit GlRenderer(std::unique_ptr<Impl> impl, const GlRendererOptions& options);
  std::unique_ptr<Impl> impl_;
  GlRendererOptions options_;
};

}  // namespace vloc::synth
