// The odometry pipeline with the mapper on its own thread and inline, on the rendered test scene
// of tracking/synthetic_scene.h: the deterministic hand-off gives the threaded run exactly the
// inline run's trajectory, and the default (newest snapshot, never wait) tracks as accurately.

#include "vloc/pipeline/odometry_pipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "vloc/pipeline/pipeline_test_util.h"

namespace vloc::pipeline {
namespace {

using testing::OdometryRun;

OdometryRun RunPipeline(const tracking::testing::SyntheticScene& scene,
                        const std::vector<Rigid3d>& world_from_cam, bool threaded,
                        int handoff_frames) {
  return testing::RunOdometry(scene, testing::RenderFrames(scene, world_from_cam),
                              testing::SceneOdometryOptions(threaded, handoff_frames));
}

double TrajectoryRmse(const Trajectory& trajectory, const std::vector<Rigid3d>& world_from_cam) {
  double sum_sq = 0;
  for (size_t k = 0; k < trajectory.size(); ++k) {
    sum_sq +=
        (trajectory[k].world_from_cam.translation - world_from_cam[k].translation).squaredNorm();
  }
  return std::sqrt(sum_sq / static_cast<double>(trajectory.size()));
}

class OdometryPipelineTest : public ::testing::Test {
 protected:
  OdometryPipelineTest() : scene_(tracking::testing::SyntheticCamera{}) {}
  tracking::testing::SyntheticScene scene_;
  const std::vector<Rigid3d> poses_ = tracking::testing::SmoothTrajectory(30);
};

TEST_F(OdometryPipelineTest, DeterministicHandOffGivesTheInlineTrajectory) {
  const OdometryRun inline_run = RunPipeline(scene_, poses_, /*threaded=*/false, 3);
  const OdometryRun threaded = RunPipeline(scene_, poses_, /*threaded=*/true, 3);
  ASSERT_EQ(inline_run.live.size(), threaded.live.size());
  EXPECT_EQ(inline_run.result.keyframes_inserted, threaded.result.keyframes_inserted);
  EXPECT_GE(threaded.result.keyframes_inserted, 2) << "the map must grow for the test to bite";
  for (size_t k = 0; k < inline_run.live.size(); ++k) {
    const Rigid3d difference = inline_run.live[k] * threaded.live[k].Inverse();
    EXPECT_LT(difference.translation.norm(), 1e-12) << "frame " << k;
    EXPECT_LT(difference.RotationAngle(), 1e-12) << "frame " << k;
  }
  // One hand-off per keyframe inserted at least handoff_frames frames before the end.
  EXPECT_GE(threaded.result.timings.handoff_wait_ms.size(), 1U);
  EXPECT_LE(threaded.result.timings.handoff_wait_ms.size(),
            static_cast<size_t>(threaded.result.keyframes_inserted));
  EXPECT_LT(TrajectoryRmse(threaded.result.trajectory, poses_), 0.01);
}

TEST_F(OdometryPipelineTest, ThreadedNewestSnapshotTracksAccurately) {
  const OdometryRun run = RunPipeline(scene_, poses_, /*threaded=*/true, 0);
  EXPECT_EQ(run.result.losses, 0);
  EXPECT_TRUE(run.result.timings.handoff_wait_ms.empty());
  EXPECT_LT(TrajectoryRmse(run.result.trajectory, poses_), 0.01) << "ATE over a 0.65 m path";
}

// A frame that could not be read takes the lost-frame path of a black frame: one loss, a pose
// carried on from the last motion, and tracking resumes at the next frame; the trajectory keeps
// every frame.
TEST_F(OdometryPipelineTest, AnUnreadableFrameIsALostFrameWithAPose) {
  auto pipeline =
      OdometryPipeline::Create(testing::SceneOdometryOptions(/*threaded=*/false),
                               scene_.Calibration(SensorType::kRgbd), SensorType::kRgbd);
  ASSERT_TRUE(pipeline.ok()) << pipeline.status().ToString();
  constexpr size_t kUnreadable = 15;
  std::vector<tracking::FrameState> states;
  for (size_t k = 0; k < poses_.size(); ++k) {
    const double timestamp_s = 0.1 * static_cast<double>(k);
    if (k == kUnreadable) {
      states.push_back((*pipeline)->ProcessUnreadable(k, timestamp_s).state);
      continue;
    }
    const Frame frame = scene_.MakeFrame(k, timestamp_s, poses_[k], SensorType::kRgbd);
    auto outcome = (*pipeline)->Process(frame);
    ASSERT_TRUE(outcome.ok()) << outcome.status().ToString();
    states.push_back(outcome->state);
  }
  const OdometryResult result = (*pipeline)->Finish();
  EXPECT_EQ(states[kUnreadable], tracking::FrameState::kLost);
  EXPECT_EQ(states[kUnreadable + 1], tracking::FrameState::kRecovered);
  EXPECT_EQ(result.losses, 1);
  ASSERT_EQ(result.trajectory.size(), poses_.size());
  EXPECT_EQ(result.timings.frame_ms.size(), poses_.size() - 1) << "no latency for the lost read";
  EXPECT_LT(TrajectoryRmse(result.trajectory, poses_), 0.01);
}

TEST(OdometryOptions, NegativeHandOffIsRejected) {
  OdometryOptions options = OdometryOptions::ForSensor(SensorType::kRgbd);
  options.handoff_frames = -1;
  EXPECT_FALSE(options.Validate().ok());
}

}  // namespace
}  // namespace vloc::pipeline
