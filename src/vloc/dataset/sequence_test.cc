#include "vloc/dataset/sequence.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vloc {
namespace {

using ::testing::HasSubstr;

SequenceInfo Info(SensorType sensor) {
  SequenceInfo info;
  info.name = "test";
  info.directory = "/data/test";
  info.sensor = sensor;
  return info;
}

SequenceCalibration Calibration() {
  SequenceCalibration calibration;
  calibration.camera = Camera::Pinhole(64, 48, 50, 50, 31.5, 23.5);
  calibration.right_camera = calibration.camera;
  calibration.baseline_m = 0.1;
  calibration.depth_scale = 1000.0;
  return calibration;
}

TEST(Sequence, CreateChecksConsistency) {
  const std::vector<FrameRecord> mono = {{0.0, "a.png", "", ""}, {0.1, "b.png", "", ""}};
  EXPECT_TRUE(Sequence::Create(Info(SensorType::kMono), Calibration(), mono, {}).ok());

  // A stereo frame without a right image, an RGB-D frame without depth.
  auto stereo = Sequence::Create(Info(SensorType::kStereo), Calibration(), mono, {});
  EXPECT_THAT(stereo.status().message(), HasSubstr("stereo frame 0 has no right image"));
  auto rgbd = Sequence::Create(Info(SensorType::kRgbd), Calibration(), mono, {});
  EXPECT_THAT(rgbd.status().message(), HasSubstr("RGB-D frame 0 has no depth image"));

  // Decreasing timestamps, invalid camera, zero baseline, zero depth scale.
  const std::vector<FrameRecord> backwards = {{0.1, "a.png", "", ""}, {0.0, "b.png", "", ""}};
  EXPECT_THAT(
      Sequence::Create(Info(SensorType::kMono), Calibration(), backwards, {}).status().message(),
      HasSubstr("frame 1 is earlier than frame 0"));
  SequenceCalibration bad_camera = Calibration();
  bad_camera.camera = Camera::Pinhole(64, 48, -50, 50, 31.5, 23.5);
  EXPECT_THAT(Sequence::Create(Info(SensorType::kMono), bad_camera, mono, {}).status().message(),
              HasSubstr("/data/test: calibration"));
  SequenceCalibration no_baseline = Calibration();
  no_baseline.baseline_m = 0.0;
  const std::vector<FrameRecord> pairs = {{0.0, "a.png", "b.png", ""}};
  EXPECT_THAT(
      Sequence::Create(Info(SensorType::kStereo), no_baseline, pairs, {}).status().message(),
      HasSubstr("baseline must be > 0"));
  SequenceCalibration no_scale = Calibration();
  no_scale.depth_scale = 0.0;
  const std::vector<FrameRecord> rgbd_frames = {{0.0, "a.png", "", "d.png"}};
  EXPECT_THAT(
      Sequence::Create(Info(SensorType::kRgbd), no_scale, rgbd_frames, {}).status().message(),
      HasSubstr("depth scale must be > 0"));
}

TEST(Sequence, ReferencePoseAtPicksTheNearestWithinTolerance) {
  // Binary-exact times so that ties and the tolerance boundary are exact.
  const std::vector<FrameRecord> frames = {
      {1.0, "a.png", "", ""}, {1.5, "b.png", "", ""}, {4.0, "c.png", "", ""}};
  Trajectory poses;
  for (int i = 0; i < 5; ++i) {
    poses.push_back({0.75 + 0.5 * i, Rigid3d(Eigen::Quaterniond::Identity(),
                                             Eigen::Vector3d(static_cast<double>(i), 0, 0))});
  }
  const Sequence sequence =
      Sequence::Create(Info(SensorType::kMono), Calibration(), frames, poses).value();
  // Poses at 0.75, 1.25, 1.75, ...: each frame lies exactly between two; the earlier wins and the
  // tolerance is inclusive.
  const std::optional<Rigid3d> first = sequence.ReferencePoseAt(0, 0.25);
  ASSERT_TRUE(first.has_value());
  EXPECT_DOUBLE_EQ(first->translation.x(), 0.0);
  const std::optional<Rigid3d> second = sequence.ReferencePoseAt(1, 0.25);
  ASSERT_TRUE(second.has_value());
  EXPECT_DOUBLE_EQ(second->translation.x(), 1.0);
  EXPECT_FALSE(sequence.ReferencePoseAt(2, 0.25).has_value());
  EXPECT_EQ(sequence.NumFramesWithReferencePose(0.25), 2u);
  EXPECT_EQ(sequence.NumFramesWithReferencePose(0.2), 0u);
  EXPECT_DOUBLE_EQ(sequence.duration_s(), 3.0);
  EXPECT_DOUBLE_EQ(sequence.median_fps(), 1.0 / 2.5);  // intervals 0.5 and 2.5: upper median
}

TEST(Sequence, BackAndForthPlaysTheRecordingWithoutASeam) {
  const std::vector<FrameRecord> frames = {
      {10.0, "a.png", "", ""}, {10.5, "b.png", "", ""}, {12.0, "c.png", "", ""}};
  Trajectory poses;  // x = frame number, the third frame without a pose
  for (int i = 0; i < 2; ++i) {
    poses.push_back({frames[i].timestamp_s,
                     Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, 0, 0))});
  }
  const Sequence sequence =
      Sequence::Create(Info(SensorType::kMono), Calibration(), frames, poses).value();
  const Sequence played = sequence.BackAndForth(3).value();
  // a b c | b a | b c: the turning frames are not repeated, the intervals are the recording's.
  const std::vector<std::string> files = {"a.png", "b.png", "c.png", "b.png",
                                          "a.png", "b.png", "c.png"};
  const std::vector<double> times = {10.0, 10.5, 12.0, 13.5, 14.0, 14.5, 16.0};
  ASSERT_EQ(played.size(), files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    EXPECT_EQ(played.frame_record(i).left_path, files[i]) << i;
    EXPECT_DOUBLE_EQ(played.timestamp_s(i), times[i]) << i;
  }
  // The reference poses follow the frames: b at 13.5 and 14.5, a at 14.0; c has none.
  ASSERT_EQ(played.reference_poses().size(), 5u);
  EXPECT_DOUBLE_EQ(played.ReferencePoseAt(3)->translation.x(), 1.0);
  EXPECT_DOUBLE_EQ(played.ReferencePoseAt(4)->translation.x(), 0.0);
  EXPECT_FALSE(played.ReferencePoseAt(6).has_value());

  EXPECT_EQ(sequence.BackAndForth(1).value().size(), 3u);
  EXPECT_THAT(sequence.BackAndForth(0).status().message(), HasSubstr("passes must be >= 1"));
  const Sequence one = Sequence::Create(Info(SensorType::kMono), Calibration(),
                                        {{0.0, "a.png", "", ""}}, {}).value();
  EXPECT_THAT(one.BackAndForth(2).status().message(), HasSubstr("at least two frames"));
}

TEST(Sequence, NamesRoundTrip) {
  for (const SensorType s : {SensorType::kMono, SensorType::kStereo, SensorType::kRgbd}) {
    EXPECT_EQ(ParseSensorTypeName(SensorTypeName(s)).value(), s);
  }
  EXPECT_FALSE(ParseSensorTypeName("lidar").ok());
}

}  // namespace
}  // namespace vloc
