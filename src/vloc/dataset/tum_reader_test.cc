#include "vloc/dataset/tum_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "vloc/dataset/open_sequence.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

using ::testing::HasSubstr;

TEST(AssociateTimestamps, GreedyByDifferenceEachUsedOnce) {
  // 1.00 is nearest to 1.005 and 1.012; the smallest difference (1.00-1.005) wins, so 1.012 goes
  // to 1.015. 3.0 has no partner within 0.02.
  const std::vector<double> rgb = {1.0, 1.015, 3.0};
  const std::vector<double> depth = {1.012, 1.005, 2.0};
  const auto matches = AssociateTimestamps(rgb, depth, 0.02);
  ASSERT_EQ(matches.size(), 2u);
  EXPECT_EQ(matches[0], std::make_pair(size_t{0}, size_t{1}));
  EXPECT_EQ(matches[1], std::make_pair(size_t{1}, size_t{0}));
  // Strictly below the tolerance, as associate.py.
  EXPECT_TRUE(AssociateTimestamps({1.0}, {1.5}, 0.5).empty());
}

TEST(TumReader, Fr1RpyAssociationCalibrationAndDepth) {
  VLOC_DATA_OR_SKIP(dir, "tum_rgbd_fr1_rpy");
  EXPECT_EQ(DetectSequenceFormat(dir).value(), SequenceFormat::kTum);
  const auto sequence = OpenSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_EQ(sequence->sensor(), SensorType::kRgbd);
  // 723 rgb and 722 depth images; TUM's associate.py (max difference 0.02 s) pairs 694 of them,
  // computed independently with the script's algorithm.
  EXPECT_EQ(sequence->size(), 694u);
  EXPECT_TRUE(sequence->info().warnings.empty());
  for (size_t i = 1; i < sequence->size(); ++i) {
    ASSERT_GT(sequence->timestamp_s(i), sequence->timestamp_s(i - 1));
  }
  EXPECT_NEAR(sequence->median_fps(), 30.0, 2.0);  // 30 Hz nominal, jittery stamps

  const SequenceCalibration& calibration = sequence->calibration();
  EXPECT_EQ(calibration.camera.model(), CameraModelId::kPinhole);
  EXPECT_DOUBLE_EQ(calibration.camera.fx(), 517.3);
  EXPECT_DOUBLE_EQ(calibration.camera.fy(), 516.5);
  EXPECT_DOUBLE_EQ(calibration.camera.cx(), 318.6);
  EXPECT_DOUBLE_EQ(calibration.camera.cy(), 255.3);
  ASSERT_EQ(calibration.raw_opencv_distortion.size(), 5u);
  EXPECT_DOUBLE_EQ(calibration.raw_opencv_distortion[4], 1.1633);
  EXPECT_DOUBLE_EQ(calibration.depth_scale, 5000.0);
  EXPECT_DOUBLE_EQ(calibration.rolling_shutter_readout_s, 0.020);  // fr1's Kinect, measured

  // Ground truth: every line of groundtruth.txt (~100 Hz); nearly every frame has a pose within
  // 20 ms (692 of 694 measured; the motion capture drops a few samples).
  EXPECT_GT(sequence->reference_poses().size(), 2000u);
  EXPECT_GT(sequence->NumFramesWithReferencePose(0.02), sequence->size() * 99 / 100);

  const auto frame = sequence->LoadFrame(0);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_EQ(frame->left.type(), CV_8UC3);
  EXPECT_EQ(frame->left.cols, 640);
  EXPECT_EQ(frame->left.rows, 480);
  ASSERT_EQ(frame->depth.type(), CV_32FC1);
  // An office desk: the valid depths are within the Kinect's range, most of the image is valid.
  int valid = 0;
  double sum = 0.0;
  for (int r = 0; r < frame->depth.rows; ++r) {
    for (int c = 0; c < frame->depth.cols; ++c) {
      const float d = frame->depth.at<float>(r, c);
      if (d > 0.0f) {
        ++valid;
        sum += d;
        ASSERT_LT(d, 13.2f);
      }
    }
  }
  EXPECT_GT(valid, 640 * 480 / 2);
  EXPECT_GT(sum / valid, 0.5);
  EXPECT_LT(sum / valid, 5.0);
  // Undistortion keeps the raw depth units: the depth of the centre pixel is a multiple of 1/5000.
  const float centre = frame->depth.at<float>(240, 320);
  EXPECT_NEAR(centre * 5000.0, std::round(centre * 5000.0), 1e-2);
}

TEST(TumReader, UnknownFolderNameUsesTheRosDefaultWithAWarning) {
  const std::string dir = testing::MakeTempDir("rgbd_custom");
  testing::WriteTextFile(dir, "rgb.txt", "# rgb\n1.000 rgb/1.png\n");
  testing::WriteTextFile(dir, "depth.txt", "1.010 depth/1.png\n");
  const auto sequence = ReadTumRgbdSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_EQ(sequence->size(), 1u);
  EXPECT_DOUBLE_EQ(sequence->calibration().camera.fx(), 525.0);
  EXPECT_DOUBLE_EQ(sequence->calibration().camera.cy(), 239.5);
  EXPECT_TRUE(sequence->calibration().raw_opencv_distortion.empty());
  ASSERT_EQ(sequence->info().warnings.size(), 1u);
  EXPECT_THAT(sequence->info().warnings[0], HasSubstr("ROS default"));
}

TEST(TumReader, Fr3FolderIsPinholeWithoutUndistortion) {
  const std::string dir = testing::MakeTempDir("rgbd_dataset_freiburg3_office");
  testing::WriteTextFile(dir, "rgb.txt", "1.000 rgb/1.png\n");
  testing::WriteTextFile(dir, "depth.txt", "1.010 depth/1.png\n");
  const Sequence sequence = ReadTumRgbdSequence(dir).value();
  EXPECT_DOUBLE_EQ(sequence.calibration().camera.fx(), 535.4);
  EXPECT_EQ(sequence.calibration().rolling_shutter_readout_s, 0.0);  // not measured
  EXPECT_TRUE(sequence.info().warnings.empty());
}

TEST(TumReader, Fr1FolderHasTheKinectsRollingShutter) {
  const std::string dir = testing::MakeTempDir("rgbd_dataset_freiburg1_desk");
  testing::WriteTextFile(dir, "rgb.txt", "1.000 rgb/1.png\n");
  testing::WriteTextFile(dir, "depth.txt", "1.010 depth/1.png\n");
  const Sequence sequence = ReadTumRgbdSequence(dir).value();
  EXPECT_DOUBLE_EQ(sequence.calibration().rolling_shutter_readout_s, 0.020);
}

TEST(TumReader, MalformedListLine) {
  const std::string dir = testing::MakeTempDir("tum_fr1_bad");
  testing::WriteTextFile(dir, "rgb.txt", "1.000 rgb/1.png\n1.033 rgb/2.png extra\n");
  testing::WriteTextFile(dir, "depth.txt", "1.010 depth/1.png\n");
  const auto sequence = ReadTumRgbdSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kParseError);
  EXPECT_THAT(sequence.status().message(), HasSubstr(dir + "/rgb.txt:2: expected 2 fields"));
}

TEST(TumReader, MissingDepthList) {
  const std::string dir = testing::MakeTempDir("tum_fr1_nodepth");
  testing::WriteTextFile(dir, "rgb.txt", "1.000 rgb/1.png\n");
  const auto sequence = ReadTumRgbdSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(sequence.status().message(), HasSubstr("depth.txt"));
}

TEST(TumReader, DepthImageThatIsNot16Bit) {
  const std::string dir = testing::MakeTempDir("tum_fr1_depth8");
  testing::WriteTextFile(dir, "rgb.txt", "1.000 rgb/1.png\n");
  testing::WriteTextFile(dir, "depth.txt", "1.010 depth/1.png\n");
  std::filesystem::create_directories(dir + "/rgb");
  std::filesystem::create_directories(dir + "/depth");
  cv::imwrite(dir + "/rgb/1.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::imwrite(dir + "/depth/1.png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(9)));
  const auto frame = ReadTumRgbdSequence(dir).value().LoadFrame(0);
  EXPECT_EQ(frame.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(frame.status().message(),
              HasSubstr(dir + "/depth/1.png: depth image must be 16-bit"));
}

// 6000 lines of one repeated timestamp in each list (96 KB) made the association weigh 36
// million pairs: 14 s and 0.7 GB, a timeout of vloc_tum_fuzzer. 100 lines of each show it.
TEST(TumReader, TimestampsTooDenseToAssociateAreAnError) {
  const std::string dir = testing::MakeTempDir("rgbd_dataset_freiburg3_dense");
  std::string rgb, depth;
  for (int i = 0; i < 100; ++i) {
    rgb += "1 rgb/1.png\n";
    depth += "1 depth/1.png\n";
  }
  testing::WriteTextFile(dir, "rgb.txt", rgb);
  testing::WriteTextFile(dir, "depth.txt", depth);
  const auto sequence = ReadTumRgbdSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kParseError);
  EXPECT_THAT(sequence.status().message(),
              HasSubstr(dir + "/rgb.txt, depth.txt: 10000 colour-depth pairs lie within 20 ms"));
  // A 30 Hz recording is far from the limit.
  rgb.clear();
  depth.clear();
  for (int i = 0; i < 100; ++i) {
    rgb += std::to_string(1.0 + i / 30.0) + " rgb/1.png\n";
    depth += std::to_string(1.005 + i / 30.0) + " depth/1.png\n";
  }
  testing::WriteTextFile(dir, "rgb.txt", rgb);
  testing::WriteTextFile(dir, "depth.txt", depth);
  EXPECT_EQ(ReadTumRgbdSequence(dir).value().size(), 100u);
}

}  // namespace
}  // namespace vloc
