#pragma once

// GlRenderer: rasterises a synth::World with OpenGL 3.3 core through Mesa's software renderer
// (llvmpipe), headless through EGL's surfaceless platform. No display or GPU is needed.
//
// Why OpenGL and not a hand-written rasteriser: llvmpipe gives perspective-correct, mipmapped
// texturing, multisampled edges and exact occlusion, JIT-compiled and spread over every core, in
// a few hundred lines here; a compact CPU rasteriser with the same filtering would be slower.
//
// Colour images: every view (one, or two side by side: left and right of a stereo pair) is the
// scene radiance at the view's pose, then the camera's response of synth/sensor.h with its noise,
// applied in a full-screen pass, into one 8-bit RGBA target read back once. Motion blur: with
// several sub-exposure poses, the radiance is rendered (with its depth) at the middle one and
// averaged over where each pixel's surface point lies in the other sub-exposures (camera motion
// blur by reprojection: exact for static scenes except at occlusion edges, where surfaces hidden
// at the middle pose are missing).
// Depth: camera z in metres from the perspective-correct interpolation of the camera-frame z into
// a 32-bit float target (exact for planar triangles up to float rounding; 0 = nothing hit).
// Camera frame: x right, y down, z forward; pixel (u, v) centred at integer coordinates, v down
// (the renderer draws image row 0 at OpenGL's row 0, so no read-back flips rows). Near and far
// planes 0.05 m and 400 m.
//
// Not thread-safe; one renderer per thread. Each call makes its context current.

#include <cstdint>
#include <memory>
#include <vector>

#include "vloc/geometry/rigid3d.h"
#include "vloc/synth/image.h"
#include "vloc/synth/lighting.h"
#include "vloc/synth/sensor.h"
#include "vloc/synth/world.h"
#include "vloc/util/status.h"

namespace vloc::synth {

struct GlRendererOptions {
  int width = 640;   // of one view
  int height = 480;
  int msaa_samples = 1;         // 1 = no multisampling
  float max_anisotropy = 1.0f;  // > 1 is slow on llvmpipe
  int shadow_map_size = 2048;

  Status Validate() const;
};

// One view of RenderColor: its sub-exposure poses (1..kMaxSubExposures, as many in every view;
// their radiance is averaged as above) and the seed of its sensor noise.
constexpr int kMaxSubExposures = 8;
struct ColorView {
  std::vector<Rigid3d> cam_from_worlds;
  std::uint64_t noise_seed = 0;
};

class GlRenderer {
 public:
  // Fails (kInternal) when no EGL display or OpenGL 3.3 core context can be created.
  static Result<std::unique_ptr<GlRenderer>> Create(const GlRendererOptions& options);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  // Uploads the world's meshes and textures and prepares the lighting. Replaces any scene
  // loaded before.
  Status LoadScene(const World& world, const Lighting& lighting);

  // Renders one or two views (InvalidArgument otherwise, or for views without poses or with
  // different numbers of them) through `sensor` with exposure scaled
  // by `exposure_scale`, into `images` (resized to the number of views). `intrinsics` must have
  // the renderer's width and height.
  Status RenderColor(const std::vector<ColorView>& views, const PinholeIntrinsics& intrinsics,
                     const SensorModel& sensor, double exposure_scale,
                     std::vector<RgbImage>* images);

  // Depth along z of the camera at `cam_from_world`.
  Status RenderDepth(const Rigid3d& cam_from_world, const PinholeIntrinsics& intrinsics,
                     DepthImage* depth);

  const GlRendererOptions& options() const { return options_; }

 private:
  struct Impl;
  explicit GlRenderer(std::unique_ptr<Impl> impl, const GlRendererOptions& options);
  std::unique_ptr<Impl> impl_;
  GlRendererOptions options_;
};

}  // namespace vloc::synth
