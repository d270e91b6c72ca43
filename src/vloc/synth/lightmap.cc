#include "vloc/synth/lightmap.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vloc/util/check.h"

namespace vloc::synth {
namespace {

double EdgeLength(const Vertex& a, const Vertex& b) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) sum += (b.position[k] - a.position[k]) * (b.position[k] - a.position[k]);
  return std::sqrt(sum);
}

struct Item {
  int mesh = 0;
  int quad = 0;
  int width = 1;
  int height = 1;
};

}  // namespace

Status LightmapOptions::Validate() const {
  if (!(indoor_texel_m > 0) || !(outdoor_texel_m > 0)) {
    return InvalidArgument("synth lightmap: texel sizes must be > 0");
  }
  if (max_quad_texels < 1 || atlas_width < max_quad_texels || max_atlas_height < max_quad_texels) {
    return InvalidArgument("synth lightmap: need 1 <= max_quad_texels <= atlas_width, max_atlas_height");
  }
  return Status::Ok();
}

Result<LightmapLayout> PackLightmaps(const World& world, const LightmapOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  LightmapLayout layout;
  layout.width = options.atlas_width;
  layout.indoor_texel_m = options.indoor_texel_m;
  layout.outdoor_texel_m = options.outdoor_texel_m;
  const std::vector<Mesh>& meshes = world.meshes();
  layout.rects.resize(meshes.size());
  for (int attempt = 0; attempt < 64; ++attempt) {
    std::vector<Item> items;
    for (size_t m = 0; m < meshes.size(); ++m) {
      const Mesh& mesh = meshes[m];
      VLOC_CHECK(mesh.vertices.size() % 4 == 0 && mesh.indices.size() == mesh.vertices.size() / 4 * 6)
          << "mesh " << m << " is not a list of quads";
      const MaterialKind kind = world.materials()[mesh.material].kind;
      const double texel = kind == MaterialKind::kOutdoor ? layout.outdoor_texel_m : layout.indoor_texel_m;
      layout.rects[m].assign(mesh.vertices.size() / 4, LightmapRect());
      for (size_t q = 0; q < mesh.vertices.size() / 4; ++q) {
        Item item;
        item.mesh = static_cast<int>(m);
        item.quad = static_cast<int>(q);
        if (kind != MaterialKind::kEmissive) {
          const Vertex* v = &mesh.vertices[4 * q];
          auto texels = [&](double length) {
            return std::clamp(static_cast<int>(std::ceil(length / texel - 1e-6)), 1,
                              options.max_quad_texels);
          };
          item.width = texels(EdgeLength(v[0], v[1]));
          item.height = texels(EdgeLength(v[0], v[3]));
        }
        items.push_back(item);
      }
    }
    std::stable_sort(items.begin(), items.end(),
                     [](const Item& a, const Item& b) { return a.height > b.height; });
    int x = 0, y = 0, shelf = 0;
    for (const Item& item : items) {
      if (x + item.width > layout.width) {
        x = 0;
        y += shelf;
        shelf = 0;
      }
      layout.rects[item.mesh][item.quad] = {x, y, item.width, item.height};
      x += item.width;
      shelf = std::max(shelf, item.height);
    }
    layout.height = y + shelf;
    if (layout.height <= options.max_atlas_height) return layout;
    layout.indoor_texel_m *= 1.2;
    layout.outdoor_texel_m *= 1.2;
  }
  return InvalidArgument("synth lightmap: the world does not fit a " +
                         std::to_string(options.atlas_width) + " x " +
                         std::to_string(options.max_atlas_height) + " atlas");
}

}  // namespace vloc::synth
