#pragma once

// Test support shared by the pipeline tests: the odometry pipeline run over frames of the
// rendered test scene (tracking/synthetic_scene.h), RGB-D at 10 frames/s.

#include <gtest/gtest.h>

#include <vector>

#include "vloc/pipeline/odometry_pipeline.h"
#include "vloc/tracking/synthetic_scene.h"

namespace vloc::pipeline::testing {

// RGB-D odometry defaults with 800 ORB features: enough on the 640 x 480 scene, and quick.
inline OdometryOptions SceneOdometryOptions(bool threaded, int handoff_frames = 0) {
  OdometryOptions options = OdometryOptions::ForSensor(SensorType::kRgbd);
  options.frame.orb.num_features = 800;
  options.threaded = threaded;
  options.handoff_frames = handoff_frames;
  return options;
}

struct OdometryRun {
  OdometryResult result;
  std::vector<Rigid3d> live;  // cam_from_odom as tracked, one per frame
};

// Frame k of the scene seen from world_from_cam[k], at 0.1 k s. Rendering costs about as much
// as tracking, so tests that run a pipeline several times render once.
inline std::vector<Frame> RenderFrames(const tracking::testing::SyntheticScene& scene,
                                       const std::vector<Rigid3d>& world_from_cam) {
  std::vector<Frame> frames;
  for (size_t k = 0; k < world_from_cam.size(); ++k) {
    frames.push_back(
        scene.MakeFrame(k, 0.1 * static_cast<double>(k), world_from_cam[k], SensorType::kRgbd));
  }
  return frames;
}

inline OdometryRun RunOdometry(const tracking::testing::SyntheticScene& scene,
                               const std::vector<Frame>& frames, const OdometryOptions& options) {
  auto pipeline =
      OdometryPipeline::Create(options, scene.Calibration(SensorType::kRgbd), SensorType::kRgbd);
  EXPECT_TRUE(pipeline.ok()) << pipeline.status().ToString();
  OdometryRun run;
  if (!pipeline.ok()) return run;
  for (const Frame& frame : frames) {
    auto outcome = (*pipeline)->Process(frame);
    EXPECT_TRUE(outcome.ok()) << outcome.status().ToString();
    if (outcome.ok()) run.live.push_back(outcome->cam_from_odom);
  }
  run.result = (*pipeline)->Finish();
  return run;
}

}  // namespace vloc::pipeline::testing
