// Every quad of the world gets a rectangle of the lightmap atlas, inside it, overlapping no other,
// with about the requested texel size.

#include "vloc/synth/lightmap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace vloc::synth {
namespace {

const World& TestWorld() {
  static const World world = World::Build({1, 0});
  return world;
}

TEST(Lightmap, EveryQuadHasItsOwnRectangleOfAboutTheTexelSize) {
  const World& world = TestWorld();
  LightmapOptions options;
  auto layout = PackLightmaps(world, options);
  ASSERT_TRUE(layout.ok()) << layout.status().ToString();
  std::printf("lightmap atlas %d x %d, indoor texel %.3f m\n", layout->width, layout->height,
              layout->indoor_texel_m);
  ASSERT_LE(layout->height, options.max_atlas_height);
  std::vector<std::uint8_t> used(static_cast<size_t>(layout->width) * layout->height, 0);
  size_t quads = 0;
  for (size_t m = 0; m < world.meshes().size(); ++m) {
    const Mesh& mesh = world.meshes()[m];
    ASSERT_EQ(layout->rects[m].size(), mesh.vertices.size() / 4);
    const MaterialKind kind = world.materials()[mesh.material].kind;
    for (size_t q = 0; q < layout->rects[m].size(); ++q, ++quads) {
      const LightmapRect& r = layout->rects[m][q];
      ASSERT_GE(r.x, 0);
      ASSERT_GE(r.y, 0);
      ASSERT_LE(r.x + r.width, layout->width);
      ASSERT_LE(r.y + r.height, layout->height);
      for (int y = r.y; y < r.y + r.height; ++y) {
        for (int x = r.x; x < r.x + r.width; ++x) {
          ASSERT_EQ(used[static_cast<size_t>(y) * layout->width + x]++, 0) << "overlap at " << x << "," << y;
        }
      }
      if (kind != MaterialKind::kIndoor) continue;
      const Vertex* v = &mesh.vertices[4 * q];
      const double length = std::hypot(v[1].position[0] - v[0].position[0],
                                        v[1].position[1] - v[0].position[1],
                                        v[1].position[2] - v[0].position[2]);
      const double texel = length / r.width;
      if (r.width > 1 && r.width < options.max_quad_texels) {
        EXPECT_LE(texel, layout->indoor_texel_m * 1.0001);
        EXPECT_GT(texel, layout->indoor_texel_m * (r.width - 1) / r.width * 0.9999);
      }
    }
  }
  EXPECT_GT(quads, 100u);
}

TEST(Lightmap, RejectsBadOptionsAndGrowsTexelsToFit) {
  LightmapOptions bad;
  bad.indoor_texel_m = 0.0;
  EXPECT_FALSE(PackLightmaps(TestWorld(), bad).ok());
  LightmapOptions tight;
  tight.max_atlas_height = 1024;
  tight.max_quad_texels = 512;
  auto layout = PackLightmaps(TestWorld(), tight);
  ASSERT_TRUE(layout.ok()) << layout.status().ToString();
  EXPECT_LE(layout->height, 1024);
  EXPECT_GT(layout->indoor_texel_m, tight.indoor_texel_m);
}

}  // namespace
}  // namespace vloc::synth
