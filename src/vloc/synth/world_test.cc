#include "vloc/synth/world.h"

#include <gtest/gtest.h>

namespace vloc::synth {
namespace {

TEST(World, RayCastHitsTheFloorExactly) {
  const World world = World::Build({});
  const auto hit = world.RayCast({24.0, 8.0, 1.3}, {0.0, 0.0, -1.0});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 1.3 - 0.0, 0.01);
}

}  // namespace
}  // namespace vloc::synth
