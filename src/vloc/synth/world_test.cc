#include "vloc/synth/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace vloc::synth {
namespace {

TEST(World, RayCastHitsTheFloorExactly) {
  const World world = World::Build({});
  const auto hit = world.RayCast({24.0, 8.0, 1.3}, {0.0, 0.0, -1.0});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 1.3 - 0.0, 0.01);
}

// Each Voronoi region of a triangle: above the interior, beside an edge, beyond a vertex.
TEST(World, ClosestPointOnTriangleInEveryRegion) {
  const Triangle t{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 0};
  EXPECT_TRUE(ClosestPointOnTriangle({0.5, 0.5, 3}, t).isApprox(Eigen::Vector3d(0.5, 0.5, 0)));
  EXPECT_TRUE(ClosestPointOnTriangle({1, -1, 1}, t).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(ClosestPointOnTriangle({-1, 1, 0}, t).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_TRUE(ClosestPointOnTriangle({2, 2, 0}, t).isApprox(Eigen::Vector3d(1, 1, 0)));
  EXPECT_TRUE(ClosestPointOnTriangle({-1, -1, 0}, t).isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(ClosestPointOnTriangle({3, -0.5, 0}, t).isApprox(Eigen::Vector3d(2, 0, 0)));
  EXPECT_TRUE(ClosestPointOnTriangle({-0.5, 3, 1}, t).isApprox(Eigen::Vector3d(0, 2, 0)));
}

TEST(World, DistanceToSurfaceIsToTheNearestTriangle) {
  const std::vector<Triangle> triangles = {{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 0},
                                           {{0, 0, 5}, {2, 0, 5}, {0, 2, 5}, 0}};
  EXPECT_DOUBLE_EQ(DistanceToSurface({0.5, 0.5, 1}, triangles), 1.0);
  EXPECT_DOUBLE_EQ(DistanceToSurface({0.5, 0.5, 4}, triangles), 1.0);
  EXPECT_DOUBLE_EQ(DistanceToSurface({3, 0, 5}, triangles), 1.0);
  EXPECT_TRUE(std::isinf(DistanceToSurface({0, 0, 0}, {})));
}

}  // namespace
}  // namespace vloc::synth
