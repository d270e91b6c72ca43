// Regression bounds on real data through the vloc binary, a little above what vloc measures
// today, so that the numbers the README reports cannot regress without a failing test. They
// skip with a message without ../shared/data. (The test world's map density is held in
// localize_cli_test.cc, which builds that map anyway.)

#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "vloc/testing/test_data.h"
#include "vloc_cli.h"

namespace vloc {
namespace {

using testing::RunResult;
using testing::RunVloc;
using testing::Slurp;

// `vloc eval ate` of `est` against `gt` (SE(3) alignment, as the README reports odometry).
double AteSe3(const std::string& gt, const std::string& est, const std::string& dir) {
  const RunResult run = RunVloc("eval ate --gt " + gt + " --est " + est + " --json " + dir +
                                "/ate.json");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json json = nlohmann::json::parse(Slurp(dir + "/ate.json"), nullptr, false);
  if (!json.is_object() || !json.contains("translation")) return 1e9;
  return json["translation"].value("rmse", 1e9);
}

nlohmann::json OdometrySingleThread(const std::string& sequence, const std::string& dir) {
  const RunResult run = RunVloc("-q odometry --single-thread --sequence " + sequence + " --out " +
                                dir + "/trajectory.txt --stats " + dir + "/stats.json");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  return nlohmann::json::parse(Slurp(dir + "/stats.json"), nullptr, false);
}

// TUM fr1_rpy, 694 RGB-D frames: the README's ATE (0.0077 m single-thread today).
TEST(DataRegression, Fr1RpyOdometrySingleThread) {
  VLOC_DATA_OR_SKIP(sequence, "tum_rgbd_fr1_rpy");
  const std::string dir = testing::MakeTempDir("regression_fr1_rpy");
  const nlohmann::json stats = OdometrySingleThread(sequence, dir);
  ASSERT_TRUE(stats.is_object());
  EXPECT_EQ(stats.value("frames", 0), 694);  // the RGB frames with a depth frame
  EXPECT_LT(AteSe3(sequence + "/groundtruth.txt", dir + "/trajectory.txt", dir), 0.0095);
}

// EuRoC V1_01 micro, 40 stereo pairs (undistorted and rectified by the reader): every frame
// tracked; ground truth covers the frames from the 22nd on, where the MAV stands still
// (0.0009 m today).
TEST(DataRegression, EurocMicroStereoOdometry) {
  VLOC_DATA_OR_SKIP(sequence, "euroc_v1_01_micro");
  const std::string dir = testing::MakeTempDir("regression_euroc");
  const nlohmann::json stats = OdometrySingleThread(sequence, dir);
  ASSERT_TRUE(stats.is_object());
  EXPECT_EQ(stats.value("frames", 0), 40);
  EXPECT_EQ(stats.value("losses", -1), 0);
  EXPECT_EQ(stats.value("new_maps", -1), 1);
  EXPECT_LT(AteSe3(sequence + "/groundtruth_left_cam_V101.csv", dir + "/trajectory.txt", dir),
            0.003);
}

}  // namespace
}  // namespace vloc
