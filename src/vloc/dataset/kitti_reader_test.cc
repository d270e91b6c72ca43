#include "vloc/dataset/kitti_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "vloc/dataset/open_sequence.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

using ::testing::HasSubstr;

// A 3-frame KITTI-style sequence dataset/sequences/07 with dataset/poses/07.txt.
std::string MakeKittiSequence(const std::string& name) {
  const std::string root = testing::MakeTempDir(name);
  const std::string dir = root + "/sequences/07";
  // KITTI 00-02 values: fx 718.856, baseline 0.537 m (P1(0,3) = -386.1448).
  testing::WriteTextFile(
      dir, "calib.txt",
      "P0: 7.188560e+02 0 6.071928e+02 0 0 7.188560e+02 1.852157e+02 0 0 0 1 0\n"
      "P1: 7.188560e+02 0 6.071928e+02 -3.861448e+02 0 7.188560e+02 1.852157e+02 0 0 0 1 0\n"
      "Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  testing::WriteTextFile(dir, "times.txt", "0.0\n1.036e-01\n2.072e-01\n");
  std::filesystem::create_directories(dir + "/image_0");
  std::filesystem::create_directories(dir + "/image_1");
  for (int i = 0; i < 3; ++i) {
    char file[32];
    std::snprintf(file, sizeof(file), "/%06d.png", i);
    cv::imwrite(dir + "/image_0" + file, cv::Mat(376, 1241, CV_8UC1, cv::Scalar(10 * i)));
    cv::imwrite(dir + "/image_1" + file, cv::Mat(376, 1241, CV_8UC1, cv::Scalar(10 * i + 1)));
  }
  testing::WriteTextFile(
      root, "poses/07.txt",
      "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0.8\n1 0 0 0 0 1 0 0 0 0 1 1.6\n");
  return dir;
}

TEST(KittiReader, StereoWithPosesBesideTheSequences) {
  const std::string dir = MakeKittiSequence("kitti_ok");
  EXPECT_EQ(DetectSequenceFormat(dir).value(), SequenceFormat::kKitti);
  const auto sequence = OpenSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_EQ(sequence->info().name, "07");
  EXPECT_EQ(sequence->sensor(), SensorType::kStereo);
  EXPECT_EQ(sequence->size(), 3u);
  const Camera& camera = sequence->calibration().camera;
  EXPECT_EQ(camera.width(), 1241);
  EXPECT_EQ(camera.height(), 376);
  EXPECT_DOUBLE_EQ(camera.fx(), 718.856);
  EXPECT_DOUBLE_EQ(camera.cy(), 185.2157);
  EXPECT_NEAR(sequence->calibration().baseline_m, 386.1448 / 718.856, 1e-12);
  ASSERT_EQ(sequence->reference_poses().size(), 3u);
  EXPECT_DOUBLE_EQ(sequence->reference_poses()[2].timestamp_s, 0.2072);
  EXPECT_DOUBLE_EQ(sequence->ReferencePoseAt(2)->translation.z(), 1.6);
  const auto frame = sequence->LoadFrame(2);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_EQ(frame->right.at<uint8_t>(0, 0), 21);
}

TEST(KittiReader, PoseCountMismatch) {
  const std::string dir = MakeKittiSequence("kitti_poses");
  testing::WriteTextFile(dir, "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  const auto sequence = ReadKittiSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kParseError);
  EXPECT_THAT(sequence.status().message(), HasSubstr("poses.txt: 1 poses for 3 frames"));
}

TEST(KittiReader, MalformedCalibLine) {
  const std::string dir = MakeKittiSequence("kitti_calib");
  testing::WriteTextFile(dir, "calib.txt", "P0: 1 2 3\n");
  const auto sequence = ReadKittiSequence(dir);
  EXPECT_THAT(sequence.status().message(), HasSubstr(dir + "/calib.txt:1: expected 12 numbers"));
}

TEST(KittiReader, NonPositiveBaselineIsInvalidCalibration) {
  const std::string dir = MakeKittiSequence("kitti_baseline");
  testing::WriteTextFile(
      dir, "calib.txt",
      "P0: 718 0 607 0 0 718 185 0 0 0 1 0\nP1: 718 0 607 386 0 718 185 0 0 0 1 0\n");
  const auto sequence = ReadKittiSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(sequence.status().message(),
              HasSubstr("calib.txt: P1 gives a non-positive baseline"));
}

}  // namespace
}  // namespace vloc
