#include "vloc/tracking/tracking_frame.h"

#include <gtest/gtest.h>

#include <random>

namespace vloc::tracking {
namespace {

TrackingCamera RollingCamera(double readout_s) {
  TrackingCamera camera;
  camera.intrinsics.fx = 500;
  camera.intrinsics.fy = 500;
  camera.intrinsics.cx = 320;
  camera.intrinsics.cy = 240;
  camera.intrinsics.baseline_m = 0.08;
  camera.width = 640;
  camera.height = 480;
  camera.rolling_shutter_readout_s = readout_s;
  return camera;
}

// Points in the camera at the principal row's time, and the frame a rolling shutter turning at
// `w` records of them: each point where the camera of its row's time sees it, with its depth.
struct Recorded {
  std::vector<Eigen::Vector2d> truth;  // projections at the principal row's time
  TrackingFrame frame;
};

Recorded Record(const TrackingCamera& camera, const Eigen::Vector3d& w) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto& k = camera.intrinsics;
  Recorded out;
  for (int i = 0; i < 200; ++i) {
    const double z = 2.0 + 1.5 * (unit(rng) + 1.0);
    const double y = 0.4 * z * unit(rng);  // y first, as gcc drew them (vloc/testing/random.h)
    const Eigen::Vector3d pc(0.55 * z * unit(rng), y, z);
    Eigen::Vector3d seen = pc;
    for (int step = 0; step < 6; ++step) {
      const double v = k.fy * seen.y() / seen.z() + k.cy;
      seen = ExpSO3(RowTime(camera, v) * w) * pc;
    }
    Keypoint kp;
    kp.x = static_cast<float>(k.fx * seen.x() / seen.z() + k.cx);
    kp.y = static_cast<float>(k.fy * seen.y() / seen.z() + k.cy);
    out.frame.features.keypoints.push_back(kp);
    out.frame.depth_m.push_back(static_cast<float>(seen.z()));
    out.frame.right_u.push_back(static_cast<float>(kp.x - k.fx * k.baseline_m / seen.z()));
    out.truth.emplace_back(k.fx * pc.x() / pc.z() + k.cx, k.fy * pc.y() / pc.z() + k.cy);
  }
  out.frame.grid = std::make_shared<const KeypointGrid>(out.frame.features.keypoints, 16.0F);
  return out;
}

double MaxError(const Recorded& recorded) {
  double worst = 0;
  for (size_t i = 0; i < recorded.truth.size(); ++i) {
    const Keypoint& kp = recorded.frame.features.keypoints[i];
    worst = std::max(worst, (Eigen::Vector2d(kp.x, kp.y) - recorded.truth[i]).norm());
  }
  return worst;
}

TEST(RollingShutter, CompensationMovesKeypointsToThePrincipalRowsTime) {
  const TrackingCamera camera = RollingCamera(0.03);
  const Eigen::Vector3d w(0.4, 1.5, -0.3);  // rad/s
  Recorded recorded = Record(camera, w);
  const double distortion = MaxError(recorded);
  EXPECT_GT(distortion, 5.0) << "the test must distort";
  const std::vector<float> disparity_before = [&] {
    std::vector<float> d;
    for (size_t i = 0; i < recorded.frame.size(); ++i) {
      d.push_back(recorded.frame.features.keypoints[i].x - recorded.frame.right_u[i]);
    }
    return d;
  }();

  CompensateRollingShutter(camera, w, &recorded.frame);
  // The rotation is undone up to rounding.
  EXPECT_LT(MaxError(recorded), 0.05) << "distortion was " << distortion << " px";
  EXPECT_EQ(recorded.frame.angular_velocity, w);
  ASSERT_EQ(recorded.frame.detected_pixels.size(), recorded.frame.size());
  for (size_t i = 0; i < recorded.frame.size(); ++i) {
    const Keypoint& kp = recorded.frame.features.keypoints[i];
    EXPECT_NEAR(kp.x - recorded.frame.right_u[i], disparity_before[i], 1e-3) << i;
    // The observation at the detected position keeps the same disparity.
    const optim::PixelObservation detected = recorded.frame.DetectedObservation(i);
    EXPECT_FLOAT_EQ(static_cast<float>(detected.pixel.y()), recorded.frame.detected_pixels[i].y);
    EXPECT_NEAR(detected.pixel.x() - detected.right_u, disparity_before[i], 1e-3) << i;
  }
  // The grid indexes the moved keypoints.
  std::vector<int> found;
  const Keypoint& first = recorded.frame.features.keypoints[0];
  recorded.frame.grid->Query(first.x, first.y, 0.01F, 0, 7, &found);
  EXPECT_NE(std::find(found.begin(), found.end(), 0), found.end());

  // A second call starts again from the detected positions: a wrong rate then the right one
  // gives the same as the right one alone.
  Recorded again = Record(camera, w);
  CompensateRollingShutter(camera, Eigen::Vector3d(-1.0, 0.5, 2.0), &again.frame);
  EXPECT_GT(MaxError(again), 1.0);
  CompensateRollingShutter(camera, w, &again.frame);
  EXPECT_LT(MaxError(again), 0.05);
}

TEST(RollingShutter, GlobalShutterFramesAreLeftAlone) {
  const TrackingCamera rolling = RollingCamera(0.03);
  Recorded recorded = Record(rolling, Eigen::Vector3d(0.4, 1.5, -0.3));
  const std::vector<Keypoint> before = recorded.frame.features.keypoints;
  CompensateRollingShutter(RollingCamera(0.0), Eigen::Vector3d(0.4, 1.5, -0.3), &recorded.frame);
  EXPECT_TRUE(recorded.frame.detected_pixels.empty());
  for (size_t i = 0; i < before.size(); ++i) {
    EXPECT_EQ(recorded.frame.features.keypoints[i].x, before[i].x);
    EXPECT_EQ(recorded.frame.features.keypoints[i].y, before[i].y);
  }
}

}  // namespace
}  // namespace vloc::tracking
