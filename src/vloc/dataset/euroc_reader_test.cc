#include "vloc/dataset/euroc_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "vloc/dataset/open_sequence.h"
#include "vloc/dataset/trajectory_io.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

using ::testing::HasSubstr;

TEST(EurocReader, MicroSequenceIsRectifiedStereoWithGroundTruth) {
  VLOC_DATA_OR_SKIP(dir, "euroc_v1_01_micro");
  EXPECT_EQ(DetectSequenceFormat(dir).value(), SequenceFormat::kEuroc);
  const auto sequence = OpenSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_EQ(sequence->sensor(), SensorType::kStereo);
  ASSERT_EQ(sequence->size(), 40u);
  // data.csv: first 1403715273262142976 ns, 20 Hz.
  EXPECT_NEAR(sequence->timestamp_s(0) - 1403715273.0, 0.262142976, 1e-6);
  EXPECT_NEAR(sequence->median_fps(), 20.0, 0.01);
  EXPECT_NEAR(sequence->duration_s(), 39 * 0.05, 1e-3);

  const SequenceCalibration& calibration = sequence->calibration();
  EXPECT_EQ(calibration.camera.model(), CameraModelId::kPinhole);
  EXPECT_EQ(calibration.camera.width(), 752);
  EXPECT_EQ(calibration.camera.height(), 480);
  // EuRoC's cam0-cam1 baseline is about 11 cm.
  EXPECT_NEAR(calibration.baseline_m, 0.110, 0.002);
  ASSERT_TRUE(calibration.raw_rig.has_value());
  EXPECT_EQ(calibration.raw_rig->left.model(), CameraModelId::kRadTan);
  EXPECT_DOUBLE_EQ(calibration.raw_rig->left.fx(), 458.654);

  // Ground truth: 2871 left-camera poses at 200 Hz, covering frames 21..39.
  EXPECT_EQ(sequence->reference_poses().size(), 2871u);
  EXPECT_EQ(sequence->NumFramesWithReferencePose(0.01), 19u);
  EXPECT_FALSE(sequence->ReferencePoseAt(20).has_value());
  ASSERT_TRUE(sequence->ReferencePoseAt(21).has_value());

  // The reference poses are of the rectified camera: world_from_rect = world_from_raw *
  // raw_from_rect.
  const Trajectory raw = ReadTrajectory(dir + "/groundtruth_left_cam_V101.csv").value();
  const Rigid3d expected = raw.front().world_from_cam * calibration.cam_from_raw_left.Inverse();
  const Rigid3d& got = sequence->reference_poses().front().world_from_cam;
  EXPECT_LT((got.translation - expected.translation).norm(), 1e-12);
  EXPECT_LT(got.rotation.angularDistance(expected.rotation), 1e-12);
  EXPECT_GT(calibration.cam_from_raw_left.RotationAngle(), 1e-4);  // rectification rotates

  const auto frame = sequence->LoadFrame(21);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_EQ(frame->left.type(), CV_8UC1);
  EXPECT_EQ(frame->left.cols, 752);
  EXPECT_EQ(frame->left.rows, 480);
  EXPECT_EQ(frame->right.size(), frame->left.size());
  EXPECT_TRUE(frame->depth.empty());
  EXPECT_GT(cv::mean(frame->left)[0], 10.0);
}

// Copies the micro sequence's cam0 metadata into a temporary folder for corruption tests.
std::string CopyCam0(const std::string& source, const std::string& name) {
  const std::string dir = testing::MakeTempDir(name);
  std::filesystem::create_directories(dir + "/mav0/cam0");
  std::filesystem::copy_file(source + "/mav0/cam0/sensor.yaml", dir + "/mav0/cam0/sensor.yaml");
  std::filesystem::copy_file(source + "/mav0/cam0/data.csv", dir + "/mav0/cam0/data.csv");
  std::filesystem::create_directory_symlink(source + "/mav0/cam0/data", dir + "/mav0/cam0/data");
  return dir;
}

TEST(EurocReader, MonoWithoutCam1KeepsTheRawModel) {
  VLOC_DATA_OR_SKIP(source, "euroc_v1_01_micro");
  const std::string dir = CopyCam0(source, "euroc_mono");
  const auto sequence = ReadEurocSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_EQ(sequence->sensor(), SensorType::kMono);
  EXPECT_EQ(sequence->calibration().camera.model(), CameraModelId::kRadTan);
  EXPECT_EQ(sequence->size(), 40u);
  EXPECT_TRUE(sequence->reference_poses().empty());
  EXPECT_TRUE(sequence->LoadFrame(0).ok());
}

TEST(EurocReader, StateGroundTruthIsConvertedFromBodyToTheRectifiedCamera) {
  VLOC_DATA_OR_SKIP(source, "euroc_v1_01_micro");
  const std::string dir = testing::MakeTempDir("euroc_state_gt");
  for (const char* cam : {"cam0", "cam1"}) {
    const std::string from = source + "/mav0/" + cam;
    const std::string to = dir + "/mav0/" + cam;
    std::filesystem::create_directories(to);
    std::filesystem::copy_file(from + "/sensor.yaml", to + "/sensor.yaml");
    std::filesystem::copy_file(from + "/data.csv", to + "/data.csv");
  }
  // Body pose: 90 degrees about z, at (1, 2, 3); 17 columns as in state_groundtruth_estimate0.
  testing::WriteTextFile(dir, "mav0/state_groundtruth_estimate0/data.csv",
                         "#timestamp,p_x,p_y,p_z,q_w,q_x,q_y,q_z,v...\n"
                         "1403715273262142976,1,2,3,0.7071067811865476,0,0,0.7071067811865476,"
                         "0,0,0,0,0,0,0,0,0\n");
  const auto sequence = ReadEurocSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  ASSERT_EQ(sequence->reference_poses().size(), 1u);
  const Rigid3d world_from_body(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(1, 2, 3));
  // body_from_cam0 = T_BS of cam0's sensor.yaml (first row 0.0148655429818, -0.999880929698, ...).
  const Eigen::Vector3d body_from_cam0_t(-0.0216401454975, -0.064676986768, 0.00981073058949);
  const SequenceCalibration& calibration = sequence->calibration();
  const Rigid3d& got = sequence->reference_poses()[0].world_from_cam;
  // The rectified camera centre is the raw cam0 centre: world_from_body * t_BS.
  EXPECT_LT((got.translation - world_from_body * body_from_cam0_t).norm(), 1e-9);
  // Rotation: world_from_body * body_from_cam0 * raw_from_rectified.
  Eigen::Matrix3d body_from_cam0_r;
  body_from_cam0_r << 0.0148655429818, -0.999880929698, 0.00414029679422, 0.999557249008,
      0.0149672133247, 0.025715529948, -0.0257744366974, 0.00375618835797, 0.999660727178;
  const Eigen::Quaterniond expected = world_from_body.rotation *
                                      Eigen::Quaterniond(body_from_cam0_r) *
                                      calibration.cam_from_raw_left.rotation.conjugate();
  EXPECT_LT(got.rotation.angularDistance(expected), 1e-6);
}

TEST(EurocReader, MissingCam0IsNotFound) {
  const std::string dir = testing::MakeTempDir("euroc_missing");
  std::filesystem::create_directories(dir + "/mav0");
  const auto sequence = ReadEurocSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(sequence.status().message(), HasSubstr("cam0"));
}

TEST(EurocReader, MalformedDataCsvLine) {
  VLOC_DATA_OR_SKIP(source, "euroc_v1_01_micro");
  const std::string dir = CopyCam0(source, "euroc_bad_csv");
  std::filesystem::remove(dir + "/mav0/cam0/data.csv");
  testing::WriteTextFile(dir, "mav0/cam0/data.csv",
                         "#timestamp [ns],filename\n1403715273262142976,a.png\nabc,b.png\n");
  const auto sequence = ReadEurocSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kParseError);
  EXPECT_THAT(sequence.status().message(), HasSubstr("cam0/data.csv:3: 'abc'"));
}

TEST(EurocReader, NonMonotonicDataCsv) {
  VLOC_DATA_OR_SKIP(source, "euroc_v1_01_micro");
  const std::string dir = CopyCam0(source, "euroc_order");
  std::filesystem::remove(dir + "/mav0/cam0/data.csv");
  testing::WriteTextFile(dir, "mav0/cam0/data.csv", "20,a.png\n10,b.png\n");
  EXPECT_THAT(ReadEurocSequence(dir).status().message(),
              HasSubstr("cam0/data.csv:2: timestamp is not after the previous one"));
}

TEST(EurocReader, InvalidCalibration) {
  VLOC_DATA_OR_SKIP(source, "euroc_v1_01_micro");
  const std::string dir = CopyCam0(source, "euroc_bad_yaml");
  std::filesystem::remove(dir + "/mav0/cam0/sensor.yaml");
  testing::WriteTextFile(dir, "mav0/cam0/sensor.yaml",
                         "%YAML:1.0\nT_BS:\n  cols: 4\n  rows: 4\n"
                         "  data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
                         "resolution: [752, 480]\nintrinsics: [-458.6, 457.3, 367.2, 248.4]\n"
                         "distortion_model: radial-tangential\n"
                         "distortion_coefficients: [-0.28, 0.07, 0.0002, 0.00002]\n");
  const auto sequence = ReadEurocSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(sequence.status().message(), HasSubstr("cam0/sensor.yaml"));
  EXPECT_THAT(sequence.status().message(), HasSubstr("fx"));
}

// Found by vloc_euroc_fuzzer: a resolution beyond int was cast to int (undefined behaviour), and
// one within int but huge built stereo rectification maps of that size.
TEST(EurocReader, ResolutionMustBeWholePixelsWithinTheImageLimit) {
  for (const std::string resolution :
       {"[752, 999999999999999999999999999999999999480]", "[1e10, 480]", "[752, .nan]",
        "[752.5, 480]", "[0, 480]", "[16384, 16384]"}) {
    const std::string dir = testing::MakeTempDir("euroc_resolution");
    testing::WriteTextFile(dir, "mav0/cam0/sensor.yaml",
                           "T_BS: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
                           "resolution: " +
                               resolution + "\nintrinsics: [458.6, 457.3, 367.2, 248.4]\n");
    testing::WriteTextFile(dir, "mav0/cam0/data.csv", "1403715273262142976,a.png\n");
    const auto sequence = ReadEurocSequence(dir);
    EXPECT_EQ(sequence.status().code(), StatusCode::kInvalidArgument) << resolution;
    EXPECT_THAT(sequence.status().message(), HasSubstr("cam0/sensor.yaml: resolution"))
        << resolution;
  }
}

}  // namespace
}  // namespace vloc
