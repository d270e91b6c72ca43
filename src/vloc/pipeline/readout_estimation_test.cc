// The readout estimator on the rendered test scene of tracking/synthetic_scene.h with a planted
// rolling-shutter readout: the map's residual is least near the planted readout, not at 0, even
// when the reference odometry run tracked with the wrong readout (0).

#include "vloc/pipeline/readout_estimation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "vloc/tracking/synthetic_scene.h"

namespace vloc::pipeline {
namespace {

TEST(ParabolaMinimum, IsTheVertexOfThreeBracketingPoints) {
  const double x[3] = {1.0, 2.0, 5.0};
  const double y[3] = {4.0, 1.0, 4.0};  // (x - 3)^2
  ASSERT_TRUE(ParabolaMinimum(x, y).has_value());
  EXPECT_NEAR(*ParabolaMinimum(x, y), 3.0, 1e-12);
  const double rising[3] = {1.0, 2.0, 3.0};
  EXPECT_FALSE(ParabolaMinimum(x, rising).has_value()) << "the middle is not the least";
  const double flat[3] = {1.0, 1.0, 1.0};
  EXPECT_FALSE(ParabolaMinimum(x, flat).has_value());
}

TEST(EstimateReadout, BadGridsAreInvalidArguments) {
  ReadoutEstimationOptions options;
  options.grid_ms = {0, 10};
  EXPECT_FALSE(options.Validate().ok());
  options.grid_ms = {0, 10, 10};
  EXPECT_FALSE(options.Validate().ok());
  options.grid_ms = {0, 10, -5};
  EXPECT_FALSE(options.Validate().ok());
  options.grid_ms = {0, 10, 20};
  EXPECT_TRUE(options.Validate().ok());
}

// A camera turning at up to 0.4 rad/s with a 30 ms readout (10 Hz frames): up to 6 px between
// the top and bottom rows. The reference run tracks with a readout of 0, so its associations
// favour no readout but 0.
TEST(EstimateReadout, FindsAPlantedReadout) {
  constexpr double kPlantedS = 0.030;
  constexpr double kFrameTimeS = 0.1;
  tracking::testing::SyntheticCamera camera;
  camera.rolling_shutter_readout_s = kPlantedS;
  const tracking::testing::SyntheticScene scene(camera);
  std::vector<Rigid3d> poses(3, Rigid3d::Identity());
  for (const Rigid3d& pose : tracking::testing::SmoothTrajectory(21, 0.01, 0.04)) {
    poses.push_back(pose);
  }
  std::vector<Frame> frames;
  for (size_t k = 0; k < poses.size(); ++k) {
    // The camera's rate towards the next pose (what the rolling shutter sees within a frame).
    Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
    if (k + 1 < poses.size()) {
      angular_velocity = LogSO3((poses[k + 1].Inverse() * poses[k]).rotation) / kFrameTimeS;
    }
    frames.push_back(scene.MakeFrame(k, kFrameTimeS * static_cast<double>(k), poses[k],
                                     SensorType::kRgbd, angular_velocity));
  }
  OdometryOptions options = OdometryOptions::ForSensor(SensorType::kRgbd);
  options.frame.orb.num_features = 800;
  ReadoutEstimationOptions estimation;
  estimation.grid_ms = {0, 10, 20, 30, 40, 50, 60};
  estimation.reference_readout_ms = 0.0;
  estimation.passes = 1;
  const Result<ReadoutEstimate> estimate =
      EstimateReadout(options, scene.Calibration(SensorType::kRgbd), SensorType::kRgbd,
                      frames.size(), [&](size_t i) -> Result<Frame> { return frames[i]; },
                      estimation);
  ASSERT_TRUE(estimate.ok()) << estimate.status().ToString();
  ASSERT_EQ(estimate->passes.size(), 1u);
  const ReadoutPass& pass = estimate->passes[0];
  EXPECT_EQ(pass.losses, 0);
  EXPECT_GE(pass.keyframes, 3);
  EXPECT_NEAR(estimate->readout_ms, 1000.0 * kPlantedS, 5.0);
  EXPECT_FALSE(pass.at_grid_end);
  double at_zero = 0.0;
  double least = 1e9;
  for (const ReadoutSample& s : pass.samples) {
    if (s.readout_ms == 0.0) at_zero = s.residuals.RmsPx();
    least = std::min(least, s.residuals.RmsPx());
    // Every readout is scored on the same observations.
    EXPECT_EQ(s.residuals.observations, pass.samples[0].residuals.observations);
  }
  EXPECT_GT(at_zero, 1.1 * least) << "a readout of 0 must fit clearly worse than the best";
}

}  // namespace
}  // namespace vloc::pipeline
