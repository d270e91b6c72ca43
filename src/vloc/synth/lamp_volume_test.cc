// The baked lamp light equals the direct sum at its grid points and approximates it between them.

#include "vloc/synth/lamp_volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "vloc/synth/random.h"

namespace vloc::synth {
namespace {

TEST(LampVolume, MatchesTheDirectSumAtGridPointsAndCloselyBetween) {
  const std::vector<Eigen::Vector3d> lamps = {{3.0, 2.0, 2.28}, {7.5, 4.0, 2.28}, {5.0, 6.5, 2.28}};
  const Eigen::Vector3d size(10.0, 8.0, 2.8);
  const LampVolume volume = BakeLampVolume(lamps, size, 0.15, 0.1);
  ASSERT_EQ(volume.irradiance.size(),
            6u * volume.size[0] * volume.size[1] * volume.size[2]);
  // At a grid point the sample is the sum.
  const Eigen::Vector3d grid_point =
      volume.origin + Eigen::Vector3d(30.5, 20.5, 7.5).cwiseProduct(volume.spacing);
  for (int d = 0; d < 6; ++d) {
    EXPECT_NEAR(volume.Sample(grid_point, d), LampIrradiance(lamps, grid_point, d),
                1e-5 * (1 + LampIrradiance(lamps, grid_point, d)));
  }
  // Between grid points, at least 0.5 m from a lamp (the ceiling is 0.52 m above the lamps):
  // relative to the brightest of the six directions there.
  Random random(5);
  double sum_error = 0.0, max_error = 0.0;
  int n = 0;
  for (int t = 0; t < 3000; ++t) {
    const Eigen::Vector3d p(random.Uniform(0.0, 10.0), random.Uniform(0.0, 8.0),
                            random.Uniform(0.0, 2.8));
    bool near_lamp = false;
    for (const auto& q : lamps) near_lamp |= (q - p).norm() < 0.5;
    if (near_lamp) continue;
    float brightest = 0.0f;
    for (int d = 0; d < 6; ++d) brightest = std::max(brightest, LampIrradiance(lamps, p, d));
    const int d = random.Index(6);
    const double error = std::abs(volume.Sample(p, d) - LampIrradiance(lamps, p, d)) / brightest;
    sum_error += error;
    max_error = std::max(max_error, error);
    ++n;
  }
  std::printf("lamp volume: mean error %.4f, max %.4f of the brightest direction\n", sum_error / n, max_error);
  EXPECT_LT(sum_error / n, 0.005);
  EXPECT_LT(max_error, 0.2);  // at the kink of max(n . l, 0) near lamp height
  // The light pool under a lamp is brighter than the floor between lamps.
  EXPECT_GT(volume.Sample({3.0, 2.0, 0.0}, 4), 2 * volume.Sample({9.0, 7.5, 0.0}, 4));
}

}  // namespace
}  // namespace vloc::synth
