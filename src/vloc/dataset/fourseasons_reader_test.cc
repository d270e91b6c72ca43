#include "vloc/dataset/fourseasons_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "vloc/dataset/open_sequence.h"
#include "vloc/testing/test_data.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

using ::testing::HasSubstr;

constexpr const char* kRecording = "fourseasons_metadata/recording_2020-10-07_14-47-51";

TEST(FourSeasonsReader, MetadataOnlyRecording) {
  VLOC_DATA_OR_SKIP(dir, kRecording);
  EXPECT_EQ(DetectSequenceFormat(dir).value(), SequenceFormat::kFourSeasons);
  const auto sequence = OpenSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_EQ(sequence->sensor(), SensorType::kStereo);
  EXPECT_EQ(sequence->size(), 10030u);  // lines of times.txt
  EXPECT_NEAR(sequence->timestamp_s(0) - 1602074877.0, 0.357449216, 1e-6);
  EXPECT_NEAR(sequence->median_fps(), 30.3, 0.1);  // 33 ms frame interval
  ASSERT_EQ(sequence->info().warnings.size(), 1u);
  EXPECT_THAT(sequence->info().warnings[0], HasSubstr("metadata only"));
  EXPECT_EQ(sequence->LoadFrame(0).status().code(), StatusCode::kNotFound);

  const SequenceCalibration& calibration = sequence->calibration();
  EXPECT_DOUBLE_EQ(calibration.camera.fx(), 501.4757919305817);
  EXPECT_EQ(calibration.camera.width(), 800);
  EXPECT_EQ(calibration.camera.height(), 400);
  EXPECT_NEAR(calibration.baseline_m, 0.3004961618953472, 1e-12);

  // One reference pose per GNSSPoses.txt line, each at a frame's timestamp.
  EXPECT_EQ(sequence->reference_poses().size(), 2874u);
  EXPECT_EQ(sequence->NumFramesWithReferencePose(1e-6), 2874u);
}

TEST(FourSeasonsReader, ReferencePosesAreForwardLookingCameraPosesInEnu) {
  VLOC_DATA_OR_SKIP(dir, kRecording);
  const Sequence sequence = OpenSequence(dir).value();
  const Trajectory& poses = sequence.reference_poses();
  ASSERT_GT(poses.size(), 100u);
  size_t forward = 0;
  double max_speed = 0.0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Matrix3d rotation = poses[i].world_from_cam.rotation.toRotationMatrix();
    // Camera y (down) points down in East-North-Up; the optical axis is near horizontal.
    ASSERT_LT(rotation.col(1).z(), -0.9) << i;
    ASSERT_LT(std::abs(rotation.col(2).z()), 0.3) << i;
    if (i == 0) continue;
    const Rigid3d previous_from_current =
        poses[i - 1].world_from_cam.Inverse() * poses[i].world_from_cam;
    const Eigen::Vector3d step = previous_from_current.translation;
    const double dt = poses[i].timestamp_s - poses[i - 1].timestamp_s;
    max_speed = std::max(max_speed, step.norm() / dt);
    if (step.z() > 0.9 * step.norm()) ++forward;
  }
  // A car driving forward: nearly every keyframe step is along +z of the camera, at road speeds.
  EXPECT_GT(forward, 0.98 * static_cast<double>(poses.size() - 1));
  EXPECT_LT(max_speed, 30.0);
  EXPECT_GT(max_speed, 3.0);
}

// Latitude and longitude in degrees of an ECEF point (WGS84, Bowring-style iteration).
Eigen::Vector2d LatLonOfEcef(const Eigen::Vector3d& ecef) {
  const double a = 6378137.0;
  const double e2 = 6.69437999014e-3;
  const double p = std::hypot(ecef.x(), ecef.y());
  double lat = std::atan2(ecef.z(), p * (1.0 - e2));
  for (int i = 0; i < 10; ++i) {
    const double n = a / std::sqrt(1.0 - e2 * std::sin(lat) * std::sin(lat));
    const double h = p / std::cos(lat) - n;
    lat = std::atan2(ecef.z(), p * (1.0 - e2 * n / (n + h)));
  }
  const double deg = 180.0 / M_PI;
  return {lat * deg, std::atan2(ecef.y(), ecef.x()) * deg};
}

// GGA fixes of the recording's NMEA log: (UTC seconds of the day, lat, lon).
std::vector<Eigen::Vector3d> ReadGgaFixes(const std::string& path) {
  std::vector<Eigen::Vector3d> fixes;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = SplitFields(line, ",");
    if (f.size() < 6 || f[0] != "$GPGGA" || f[1].size() < 6) continue;
    const double time = std::stod(f[1].substr(0, 2)) * 3600 + std::stod(f[1].substr(2, 2)) * 60 +
                        std::stod(f[1].substr(4));
    const double lat = std::stod(f[2].substr(0, 2)) + std::stod(f[2].substr(2)) / 60.0;
    const double lon = std::stod(f[4].substr(0, 3)) + std::stod(f[4].substr(3)) / 60.0;
    fixes.emplace_back(time, (f[3] == "S" ? -lat : lat), (f[5] == "W" ? -lon : lon));
  }
  return fixes;
}

TEST(FourSeasonsReader, EcefChainAgreesWithTheNmeaFixes) {
  VLOC_DATA_OR_SKIP(dir, kRecording);
  const Sequence sequence = OpenSequence(dir).value();
  const auto transformations = ReadFourSeasonsTransformations(dir + "/Transformations.txt");
  ASSERT_TRUE(transformations.ok()) << transformations.status().ToString();
  EXPECT_NEAR(transformations->gnss_scale, 0.962356, 1e-12);
  const std::vector<Eigen::Vector3d> fixes = ReadGgaFixes(dir + "/septentrio.nmea");
  ASSERT_GT(fixes.size(), 1000u);
  double sum_squared = 0.0;
  int count = 0;
  const Trajectory& poses = sequence.reference_poses();
  for (size_t i = 0; i < poses.size(); i += 25) {
    const double time_of_day = std::fmod(poses[i].timestamp_s, 86400.0);
    const auto after =
        std::lower_bound(fixes.begin(), fixes.end(), time_of_day,
                         [](const Eigen::Vector3d& fix, double t) { return fix.x() < t; });
    if (after == fixes.begin() || after == fixes.end()) continue;
    const Eigen::Vector3d& before = *(after - 1);
    const double w = (time_of_day - before.x()) / (after->x() - before.x());
    const Eigen::Vector3d fix = before + w * (*after - before);
    const Eigen::Vector3d ecef =
        transformations->ecef_from_gpsw * poses[i].world_from_cam.translation;
    const Eigen::Vector2d lat_lon = LatLonOfEcef(ecef);
    const double north = (lat_lon.x() - fix.y()) * M_PI / 180.0 * 6378137.0;
    const double east =
        (lat_lon.y() - fix.z()) * M_PI / 180.0 * 6378137.0 * std::cos(fix.y() * M_PI / 180.0);
    sum_squared += north * north + east * east;
    ++count;
  }
  ASSERT_GT(count, 50);
  // Measured 0.22 m RMS (the receiver's own accuracy plus the antenna-camera offset); a wrong
  // frame chain is off by metres (no S_AS: 4 m) to hundreds of metres (w_from_gpsw not inverted).
  EXPECT_LT(std::sqrt(sum_squared / count), 0.6);
}

TEST(FourSeasonsReader, MissingCalibrationFolder) {
  const std::string dir = testing::MakeTempDir("fourseasons_nocalib/recording_x");
  testing::WriteTextFile(dir, "times.txt", "1 0.000000001 0.2\n");
  testing::WriteTextFile(dir, "GNSSPoses.txt", "# header\n");
  const auto sequence = ReadFourSeasonsSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(sequence.status().message(), HasSubstr("calibration"));
}

std::string MinimalRecording(const std::string& name) {
  const std::string root = testing::MakeTempDir(name);
  testing::WriteTextFile(root, "calibration/undistorted_calib_0.txt",
                         "Pinhole 500 500 400 200 0 0 0 0\n800 400\ncrop\n800 400\n");
  testing::WriteTextFile(root, "calibration/undistorted_calib_1.txt",
                         "Pinhole 500 500 400 200 0 0 0 0\n800 400\ncrop\n800 400\n");
  testing::WriteTextFile(root, "calibration/undistorted_calib_stereo.txt",
                         "1 0 0 -0.3\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  testing::WriteTextFile(root, "recording_a/times.txt", "1000 0.000001 0.2\n2000 0.000002 0.2\n");
  return root + "/recording_a";
}

TEST(FourSeasonsReader, MinimalRecordingWithoutPoses) {
  const std::string dir = MinimalRecording("fourseasons_minimal");
  const auto sequence = ReadFourSeasonsSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_EQ(sequence->size(), 2u);
  EXPECT_DOUBLE_EQ(sequence->calibration().baseline_m, 0.3);
  EXPECT_TRUE(sequence->reference_poses().empty());
}

TEST(FourSeasonsReader, MalformedGnssPoseLine) {
  const std::string dir = MinimalRecording("fourseasons_bad_gnss");
  testing::WriteTextFile(dir, "GNSSPoses.txt", "# h\n1000,0,0,0,0,0,0,1,0.9,2\n2000,0,0,0,0,0\n");
  testing::WriteTextFile(
      dir, "Transformations.txt",
      "# transform_S_AS: t, q\n0,0,0,0,0,0,1\n# TS_cam_imu: t, q\n0,0,0,0,0,0,1\n"
      "# transform_w_gpsw: t, q\n0,0,0,0,0,0,1\n# transform_gps_imu: t, q\n0,0,0,0,0,0,1\n"
      "# transform_e_gpsw: t, q\n0,0,0,0,0,0,1\n# GNSS scale\n0.9\n");
  const auto sequence = ReadFourSeasonsSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kParseError);
  EXPECT_THAT(sequence.status().message(),
              HasSubstr(dir + "/GNSSPoses.txt:3: expected at least 9"));
}

TEST(FourSeasonsReader, UnrectifiedStereoCalibrationIsRejected) {
  const std::string dir = MinimalRecording("fourseasons_unrectified");
  testing::WriteTextFile(dir + "/..", "calibration/undistorted_calib_stereo.txt",
                         "0.99 0.1 0 -0.3\n-0.1 0.99 0 0\n0 0 1 0\n0 0 0 1\n");
  const auto sequence = ReadFourSeasonsSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(sequence.status().message(), HasSubstr("undistorted_calib_stereo.txt"));
}

// An output size beyond int was cast to int, so 4294968096 (2^32 + 800) read as 800 (found while
// writing vloc_fourseasons_fuzzer).
TEST(FourSeasonsReader, OutputSizeBeyondTheImageLimitIsAnError) {
  const std::string dir = MinimalRecording("fourseasons_huge_size");
  testing::WriteTextFile(dir + "/..", "calibration/undistorted_calib_0.txt",
                         "Pinhole 500 500 400 200 0 0 0 0\n800 400\ncrop\n4294968096 400\n");
  const auto sequence = ReadFourSeasonsSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kParseError);
  EXPECT_THAT(sequence.status().message(),
              HasSubstr("undistorted_calib_0.txt:4: output image size: image size 4294968096x400"));
}

}  // namespace
}  // namespace vloc
