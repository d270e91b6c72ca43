// The tracking algorithms end to end on one thread (FrameBuilder -> OdometryTracker ->
// LocalMapper), on a rendered world of textured planes with known poses.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>
#include <vector>

#include "vloc/tracking/local_mapper.h"
#include "vloc/tracking/odometry_tracker.h"
#include "vloc/tracking/synthetic_scene.h"
#include "vloc/tracking/tracking_frame.h"

namespace vloc::tracking {
namespace {

struct RunResult {
  std::vector<FrameOutcome> outcomes;
  int losses = 0;
  int new_maps = 0;
  int keyframes = 0;
};

constexpr double kFrameTimeS = 0.1;

// Called after the mapper processed keyframe `id`, which tracking had put at `tracked`.
using AfterMapping =
    std::function<void(KeyframeId id, const Rigid3d& tracked, const LocalMapper& mapper)>;

// Frames to render: index k is the pose poses[k]; `black` frames are all zero.
RunResult Track(const testing::SyntheticScene& scene, SensorType sensor,
          const std::vector<Rigid3d>& poses, const std::vector<size_t>& frame_indices,
          const std::vector<size_t>& black, bool recover_in_local_map = true,
          bool run_mapper = true, int max_extrapolated_frames = 15,
          const AfterMapping& after_mapping = {}, double readout_ms = -1.0) {
  FrameBuilderOptions frame_options;
  frame_options.orb.num_features = 800;
  frame_options.rolling_shutter_readout_ms = readout_ms;
  auto builder = FrameBuilder::Create(frame_options, scene.Calibration(sensor), sensor);
  EXPECT_TRUE(builder.ok()) << builder.status().ToString();
  OdometryTrackerOptions tracker_options;
  tracker_options.recover_in_local_map = recover_in_local_map;
  tracker_options.max_extrapolated_frames = max_extrapolated_frames;
  if (sensor == SensorType::kStereo) tracker_options.tracker.last_frame_radius_px = 7.0F;
  OdometryTracker tracker(tracker_options, builder->camera());
  std::vector<float> scales;
  for (int l = 0; l < frame_options.orb.num_levels; ++l) {
    scales.push_back(builder->extractor().LevelScale(l));
  }
  LocalMapper mapper(LocalMapperOptions{}, builder->camera(), scales);
  std::shared_ptr<const LocalMapSnapshot> snapshot;
  RunResult run;
  for (const size_t k : frame_indices) {
    // The camera's rate towards the next pose (what a rolling shutter sees within a frame).
    Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
    if (k + 1 < poses.size()) {
      angular_velocity = LogSO3((poses[k + 1].Inverse() * poses[k]).rotation) / kFrameTimeS;
    }
    Frame frame = scene.MakeFrame(k, kFrameTimeS * static_cast<double>(k), poses[k], sensor,
                                  angular_velocity);
    if (std::find(black.begin(), black.end(), k) != black.end()) {
      frame.left.setTo(0);
      if (!frame.right.empty()) frame.right.setTo(0);
      if (!frame.depth.empty()) frame.depth.setTo(0);
    }
    auto tf = builder->Build(frame);
    EXPECT_TRUE(tf.ok()) << tf.status().ToString();
    std::optional<KeyframeRequest> request;
    run.outcomes.push_back(tracker.Track(std::move(*tf), snapshot.get(), 0, &request));
    if (request.has_value()) {
      ++run.keyframes;
      if (!run_mapper) continue;
      const KeyframeId id = request->id;
      const Rigid3d tracked = request->frame.cam_from_odom;
      mapper.Process(std::move(*request));
      snapshot = mapper.Snapshot();
      if (after_mapping) after_mapping(id, tracked, mapper);
    }
  }
  run.losses = tracker.losses();
  run.new_maps = tracker.new_maps();
  return run;
}

double TranslationError(const FrameOutcome& outcome, const Rigid3d& world_from_cam) {
  return (outcome.cam_from_odom.Inverse().translation - world_from_cam.translation).norm();
}

double RotationErrorDeg(const FrameOutcome& outcome, const Rigid3d& world_from_cam) {
  return (outcome.cam_from_odom * world_from_cam).RotationAngle() * 180.0 / M_PI;
}

std::vector<size_t> Range(size_t begin, size_t end) {
  std::vector<size_t> out;
  for (size_t k = begin; k < end; ++k) out.push_back(k);
  return out;
}

class OdometryTest : public ::testing::Test {
 protected:
  OdometryTest() : scene_(testing::SyntheticCamera{}) {}
  testing::SyntheticScene scene_;
};

TEST_F(OdometryTest, TracksSyntheticRgbdSequenceAccurately) {
  const std::vector<Rigid3d> poses = testing::SmoothTrajectory(30);
  const RunResult run = Track(scene_, SensorType::kRgbd, poses, Range(0, poses.size()), {});
  ASSERT_EQ(run.outcomes.size(), poses.size());
  EXPECT_EQ(run.outcomes[0].state, FrameState::kNewMap);
  EXPECT_EQ(run.losses, 0);
  EXPECT_GE(run.keyframes, 2) << "the camera turns 10 degrees: the map must grow";
  double sum_sq = 0;
  for (size_t k = 0; k < poses.size(); ++k) {
    EXPECT_NE(run.outcomes[k].state, FrameState::kLost) << "frame " << k;
    const double e = TranslationError(run.outcomes[k], poses[k]);
    sum_sq += e * e;
    EXPECT_LT(RotationErrorDeg(run.outcomes[k], poses[k]), 0.3) << "frame " << k;
  }
  const double ate = std::sqrt(sum_sq / poses.size());
  EXPECT_LT(ate, 0.01) << "ATE RMSE over a 0.65 m path";
}

// A rolling-shutter camera turning at 0.2 rad/s, rows read in 100 ms (at the test's 10 Hz; like
// 0.6 rad/s and a 33 ms readout at 30 Hz): up to 5 px between the image's top and bottom. With
// the readout known, tracking places the keypoints at the principal row's time and estimates
// the rate with the pose; without it the poses take the distortion (measured: ATE 0.005 against
// 0.09 m, worst rotation 0.2 against 2.2 degrees).
TEST(OdometryRollingShutterTest, CompensationKeepsTheTurningCameraAccurate) {
  testing::SyntheticCamera camera;
  camera.rolling_shutter_readout_s = 0.1;
  const testing::SyntheticScene scene(camera);
  // The camera stands still for 4 frames (the first map sees an undistorted image), then turns.
  std::vector<Rigid3d> poses(4, Rigid3d::Identity());
  for (const Rigid3d& pose : testing::SmoothTrajectory(24, 0.01, 0.02)) poses.push_back(pose);
  auto ate = [&](const RunResult& run) {
    double sum_sq = 0;
    for (size_t k = 0; k < poses.size(); ++k) {
      const double e = TranslationError(run.outcomes[k], poses[k]);
      sum_sq += e * e;
    }
    return std::sqrt(sum_sq / poses.size());
  };
  auto max_rotation_error = [&](const RunResult& run) {
    double worst = 0;
    for (size_t k = 0; k < poses.size(); ++k) {
      worst = std::max(worst, RotationErrorDeg(run.outcomes[k], poses[k]));
    }
    return worst;
  };
  const RunResult compensated =
      Track(scene, SensorType::kRgbd, poses, Range(0, poses.size()), {});
  const RunResult ignored = Track(scene, SensorType::kRgbd, poses, Range(0, poses.size()), {},
                                  true, true, 15, {}, /*readout_ms=*/0.0);
  ASSERT_EQ(compensated.outcomes.size(), poses.size());
  ASSERT_EQ(ignored.outcomes.size(), poses.size());
  EXPECT_EQ(compensated.losses, 0);
  EXPECT_LT(ate(compensated), 0.01) << "ATE RMSE over a 0.26 m path";
  EXPECT_LT(max_rotation_error(compensated), 0.5);
  // The distortion is real: ignoring it costs more than three times the error.
  EXPECT_GT(ate(ignored), 3 * ate(compensated));
  EXPECT_GT(max_rotation_error(ignored), 2 * max_rotation_error(compensated));
}

// The local BA leaves out points seen by one keyframe of its window (they constrain no pose) and
// moves them with that keyframe afterwards: a new keyframe's depth points that no other keyframe
// saw stay where its depth puts them, although the BA moved the keyframe.
TEST_F(OdometryTest, LocalBundleMovesSingleViewPointsWithTheirKeyframe) {
  const std::vector<Rigid3d> poses = testing::SmoothTrajectory(30);
  int checked = 0;
  int moved_keyframes = 0;
  const AfterMapping check = [&](KeyframeId id, const Rigid3d& tracked, const LocalMapper& mapper) {
    const MapKeyframe* kf = mapper.map().keyframe(id);
    ASSERT_NE(kf, nullptr);
    if ((kf->CentreInOdom() - tracked.Inverse().translation).norm() > 1e-5) ++moved_keyframes;
    const auto& k = mapper.camera().intrinsics;
    for (const auto& [pid, p] : mapper.map().points()) {
      if (p.first_keyframe != id || p.NumObservations() != 1) continue;
      const int i = p.observations[0].second;
      const Keypoint& key = kf->features.keypoints[i];
      const double z = kf->depth_m[i];
      const Eigen::Vector3d expected((key.x - k.cx) * z / k.fx, (key.y - k.cy) * z / k.fy, z);
      EXPECT_LT((kf->cam_from_odom * p.point_in_odom - expected).norm(), 1e-6 * z)
          << "point " << pid.value << " of keyframe " << id.value;
      ++checked;
    }
  };
  const RunResult run = Track(scene_, SensorType::kRgbd, poses, Range(0, poses.size()), {}, true,
                              true, 15, check);
  EXPECT_EQ(run.losses, 0);
  EXPECT_GT(checked, 100);
  EXPECT_GT(moved_keyframes, 0) << "no keyframe moved in the BA: the test shows nothing";
}

// A mapper that has not processed any keyframe yet (another thread, busy): the frames after a
// keyframe still find its new points in the local-map step (pending points), and track.
TEST_F(OdometryTest, TracksTheNewPointsOfKeyframesTheMapperHasNotProcessed) {
  const std::vector<Rigid3d> poses = testing::SmoothTrajectory(12);
  const RunResult run = Track(scene_, SensorType::kRgbd, poses, Range(0, poses.size()), {},
                              true, /*run_mapper=*/false);
  EXPECT_EQ(run.losses, 0);
  for (size_t k = 1; k < poses.size(); ++k) {
    EXPECT_GT(run.outcomes[k].track.local_map_matches, 0) << "frame " << k;
    EXPECT_GT(run.outcomes[k].track.map_inliers, 50) << "frame " << k;
    EXPECT_LT(TranslationError(run.outcomes[k], poses[k]), 0.01) << "frame " << k;
  }
}

TEST_F(OdometryTest, TracksSyntheticStereoSequence) {
  const std::vector<Rigid3d> poses = testing::SmoothTrajectory(16);
  const RunResult run = Track(scene_, SensorType::kStereo, poses, Range(0, poses.size()), {});
  EXPECT_EQ(run.outcomes[0].state, FrameState::kNewMap) << "initialises on the first frame";
  EXPECT_EQ(run.losses, 0);
  double sum_sq = 0;
  for (size_t k = 0; k < poses.size(); ++k) {
    const double e = TranslationError(run.outcomes[k], poses[k]);
    sum_sq += e * e;
  }
  EXPECT_LT(std::sqrt(sum_sq / poses.size()), 0.015);
}

TEST_F(OdometryTest, StandsStillWhenTheCameraDoes) {
  std::vector<Rigid3d> poses(12, Rigid3d());
  const RunResult run = Track(scene_, SensorType::kStereo, poses, Range(0, poses.size()), {});
  for (const FrameOutcome& outcome : run.outcomes) {
    EXPECT_LT(outcome.cam_from_odom.translation.norm(), 1e-3);
    EXPECT_LT(outcome.cam_from_odom.RotationAngle(), 1e-3);
  }
  EXPECT_EQ(run.keyframes, 1) << "no keyframes while nothing changes";
}

// Black frames: each is a loss (reported), their poses carry the last velocity on, and the next
// frame is tracked again in the same local map, so the trajectory continues without a jump.
TEST_F(OdometryTest, RecoversAfterBlackFrames) {
  const std::vector<Rigid3d> poses = testing::SmoothTrajectory(24);
  const RunResult run = Track(scene_, SensorType::kRgbd, poses, Range(0, poses.size()), {10, 11, 12});
  EXPECT_EQ(run.losses, 1) << "one loss for one run of black frames";
  const Rigid3d velocity = run.outcomes[9].cam_from_odom * run.outcomes[8].cam_from_odom.Inverse();
  Rigid3d extrapolated = run.outcomes[9].cam_from_odom;
  for (size_t k = 10; k <= 12; ++k) {
    EXPECT_EQ(run.outcomes[k].state, FrameState::kLost) << "frame " << k;
    extrapolated = velocity * extrapolated;
    EXPECT_LT((run.outcomes[k].cam_from_odom.Inverse().translation -
               extrapolated.Inverse().translation).norm(), 1e-9)
        << "frame " << k << ": the constant-velocity model carried on";
    // Closer to the truth than the last good pose would be.
    const double held = (run.outcomes[9].cam_from_odom.Inverse().translation -
                         poses[k].translation).norm();
    EXPECT_LT(TranslationError(run.outcomes[k], poses[k]), 0.5 * held) << "frame " << k;
  }
  EXPECT_EQ(run.outcomes[13].state, FrameState::kRecovered);
  for (size_t k = 13; k < poses.size(); ++k) {
    EXPECT_NE(run.outcomes[k].state, FrameState::kLost) << "frame " << k;
    EXPECT_LT(TranslationError(run.outcomes[k], poses[k]), 0.02) << "frame " << k;
  }
}

// Without local-map recovery a new map starts at the extrapolated pose: the trajectory stays
// continuous in odom, later motion is tracked correctly relative to it.
TEST_F(OdometryTest, StartsNewMapAfterLossWhenRecoveryIsOff) {
  const std::vector<Rigid3d> poses = testing::SmoothTrajectory(24);
  const RunResult run = Track(scene_, SensorType::kRgbd, poses, Range(0, poses.size()), {10, 11},
                        /*recover_in_local_map=*/false);
  EXPECT_EQ(run.losses, 1);
  EXPECT_EQ(run.new_maps, 2);
  EXPECT_EQ(run.outcomes[12].state, FrameState::kNewMap);
  const Rigid3d velocity = run.outcomes[9].cam_from_odom * run.outcomes[8].cam_from_odom.Inverse();
  const Rigid3d extrapolated = velocity * velocity * velocity * run.outcomes[9].cam_from_odom;
  EXPECT_LT((run.outcomes[12].cam_from_odom.Inverse().translation -
             extrapolated.Inverse().translation).norm(), 1e-9);
  // Relative motion after the new map is right: compare 12 -> 23 with the truth.
  const Rigid3d est = run.outcomes[23].cam_from_odom * run.outcomes[12].cam_from_odom.Inverse();
  const Rigid3d truth = poses[23].Inverse() * poses[12];
  EXPECT_LT((est.translation - truth.translation).norm(), 0.01);
  for (size_t k = 12; k < poses.size(); ++k) {
    EXPECT_NE(run.outcomes[k].state, FrameState::kLost) << "frame " << k;
  }
}

// With extrapolation off, lost frames hold the last good pose.
TEST_F(OdometryTest, HoldsTheLastGoodPoseWhenExtrapolationIsOff) {
  const std::vector<Rigid3d> poses = testing::SmoothTrajectory(16);
  const RunResult run = Track(scene_, SensorType::kRgbd, poses, Range(0, poses.size()), {10, 11},
                              true, true, /*max_extrapolated_frames=*/0);
  for (size_t k = 10; k <= 11; ++k) {
    EXPECT_EQ(run.outcomes[k].state, FrameState::kLost) << "frame " << k;
    EXPECT_LT((run.outcomes[k].cam_from_odom.Inverse().translation -
               run.outcomes[9].cam_from_odom.Inverse().translation).norm(), 1e-9);
  }
  EXPECT_EQ(run.outcomes[12].state, FrameState::kRecovered);
}

// A fast turn from the first frame on (as TUM fr1_rpy): frame 1 is 3 degrees (about 26 px) away
// from the identity prediction, since there is no velocity yet. It must be tracked, not lost.
TEST_F(OdometryTest, TracksFastTurnRightAfterInitialisation) {
  const double step_rad = 3.0 * M_PI / 180.0;
  const std::vector<Rigid3d> poses = testing::SmoothTrajectory(6, 0.005, step_rad);
  const RunResult run = Track(scene_, SensorType::kRgbd, poses, Range(0, poses.size()), {});
  ASSERT_EQ(run.outcomes.size(), poses.size());
  EXPECT_EQ(run.outcomes[1].state, FrameState::kTracking);
  EXPECT_EQ(run.losses, 0);
  for (size_t k = 1; k < poses.size(); ++k) {
    EXPECT_LT(RotationErrorDeg(run.outcomes[k], poses[k]), 0.5) << "frame " << k;
    EXPECT_LT(TranslationError(run.outcomes[k], poses[k]), 0.02) << "frame " << k;
  }
}

// A dropped run of frames (a gap of 6 frames' motion): tracked through or recovered, never left
// lost, and back on the true trajectory. Without the tracker's wide ratio-tested fallback search
// the frame after the gap was tracked to a wrong pose, 15 cm off.
TEST_F(OdometryTest, SurvivesDroppedRunOfFrames) {
  const std::vector<Rigid3d> poses = testing::SmoothTrajectory(30);
  std::vector<size_t> indices = Range(0, 12);
  for (size_t k = 18; k < 30; ++k) indices.push_back(k);
  const RunResult run = Track(scene_, SensorType::kRgbd, poses, indices, {});
  ASSERT_EQ(run.outcomes.size(), indices.size());
  for (size_t i = 0; i < indices.size(); ++i) {
    if (i == 12) continue;  // the frame after the gap may be a reported loss
    EXPECT_NE(run.outcomes[i].state, FrameState::kLost) << "frame " << indices[i];
  }
  EXPECT_LE(run.losses, 1);
  EXPECT_LT(TranslationError(run.outcomes.back(), poses.back()), 0.03);
}

TEST(OdometryOptionsTest, RejectsBadOptionsAndMono) {
  OdometryTrackerOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.tracker.min_inliers = 1;
  EXPECT_FALSE(options.Validate().ok());
  options = OdometryTrackerOptions();
  options.max_extrapolated_frames = -1;
  EXPECT_NE(options.Validate().message().find("max_extrapolated_frames must be >= 0"),
            std::string::npos)
      << options.Validate().ToString();
  FrameBuilderOptions frame_options;
  frame_options.min_depth_m = -1;
  EXPECT_FALSE(frame_options.Validate().ok());
  testing::SyntheticScene scene(testing::SyntheticCamera{});
  EXPECT_FALSE(
      FrameBuilder::Create(FrameBuilderOptions{}, scene.Calibration(SensorType::kRgbd),
                           SensorType::kMono).ok());
  auto builder = FrameBuilder::Create(FrameBuilderOptions{}, scene.Calibration(SensorType::kRgbd),
                                      SensorType::kRgbd);
  ASSERT_TRUE(builder.ok());
  Frame frame = scene.MakeFrame(0, 0.0, Rigid3d(), SensorType::kRgbd);
  frame.depth.release();
  EXPECT_FALSE(builder->Build(frame).ok()) << "RGB-D frame without depth";
}

}  // namespace
}  // namespace vloc::tracking
