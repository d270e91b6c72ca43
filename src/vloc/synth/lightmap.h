#pragma once

// Lightmap atlas of the synthetic world: every quad of every mesh (world.h) gets its own
// rectangle of texels in one 2D atlas, so that the session's light (sun with shadows, sky near
// the openings, ambient, lamps; all of it static) is baked once per session and the per-frame
// shader is one albedo fetch times one light fetch.
//
// Texel (i, j) of a quad's rectangle (i along edge_u, j along edge_v) holds the light at
// c + ((i + 0.5) / width) * edge_u + ((j + 0.5) / height) * edge_v: texel centres tile the quad
// exactly, so a lookup clamped to the rectangle's texel centres never reads another quad.
// Texel sizes: about `indoor_texel_m` on indoor surfaces, `outdoor_texel_m` outside, one texel
// for emissive ones (lamp tubes have a constant radiance); at most `max_quad_texels` per side.
// When the atlas would exceed `max_atlas_height`, every texel size grows by 20 % until it fits.

#include <vector>

#include "vloc/synth/world.h"
#include "vloc/util/status.h"

namespace vloc::synth {

struct LightmapOptions {
  double indoor_texel_m = 0.04;
  double outdoor_texel_m = 0.25;
  int max_quad_texels = 1024;
  int atlas_width = 2048;
  int max_atlas_height = 4096;

  Status Validate() const;
};

struct LightmapRect {
  int x = 0, y = 0;           // first texel in the atlas
  int width = 1, height = 1;  // texels along edge_u, edge_v
};

struct LightmapLayout {
  int width = 0;   // atlas texels
  int height = 0;
  double indoor_texel_m = 0.0;  // after any growth
  double outdoor_texel_m = 0.0;
  std::vector<std::vector<LightmapRect>> rects;  // [mesh][quad]
};

// Packs the rectangles (shelf packing, tallest first). InvalidArgument for bad options.
Result<LightmapLayout> PackLightmaps(const World& world, const LightmapOptions& options);

}  // namespace vloc::synth
