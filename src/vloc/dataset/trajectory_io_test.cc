#include "vloc/dataset/trajectory_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vloc/testing/random.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

using ::testing::HasSubstr;

Trajectory RandomTrajectory(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-10.0, 10.0);
  Trajectory trajectory;
  double t = 1305031098.123456789;
  for (int i = 0; i < count; ++i) {
    t += 0.0333 + 0.001 * std::abs(uniform(rng));
    const Eigen::Quaterniond q = testing::DrawQuaternion(uniform, rng);
    trajectory.push_back({t, Rigid3d(q.normalized(), testing::DrawVector<3>(uniform, rng))});
  }
  return trajectory;
}

void ExpectSamePoses(const Trajectory& a, const Trajectory& b, double time_tolerance,
                     double pose_tolerance) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].timestamp_s, b[i].timestamp_s, time_tolerance) << i;
    EXPECT_LT((a[i].world_from_cam.translation - b[i].world_from_cam.translation).norm(),
              pose_tolerance)
        << i;
    EXPECT_LT(a[i].world_from_cam.rotation.angularDistance(b[i].world_from_cam.rotation),
              pose_tolerance)
        << i;
  }
}

TEST(TrajectoryIo, TumRoundTripIsExact) {
  const std::string dir = testing::MakeTempDir("traj_tum");
  const Trajectory trajectory = RandomTrajectory(50, 1);
  ASSERT_TRUE(WriteTrajectory(dir + "/t.txt", trajectory, TrajectoryFormat::kTum).ok());
  EXPECT_EQ(DetectTrajectoryFormat(dir + "/t.txt").value(), TrajectoryFormat::kTum);
  const auto read = ReadTrajectory(dir + "/t.txt");
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  // %.9f timestamps of ~1.3e9 s keep what a double holds (~2e-7 s).
  ExpectSamePoses(trajectory, *read, 1e-6, 1e-12);
}

TEST(TrajectoryIo, EurocRoundTripAndDetection) {
  const std::string dir = testing::MakeTempDir("traj_euroc");
  const Trajectory trajectory = RandomTrajectory(20, 2);
  ASSERT_TRUE(WriteTrajectory(dir + "/t.csv", trajectory, TrajectoryFormat::kEuroc).ok());
  EXPECT_EQ(DetectTrajectoryFormat(dir + "/t.csv").value(), TrajectoryFormat::kEuroc);
  const auto read = ReadTrajectory(dir + "/t.csv");
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ExpectSamePoses(trajectory, *read, 1e-6, 1e-12);
}

TEST(TrajectoryIo, KittiRoundTripWithAndWithoutTimes) {
  const std::string dir = testing::MakeTempDir("traj_kitti");
  const Trajectory trajectory = RandomTrajectory(20, 3);
  ASSERT_TRUE(WriteTrajectory(dir + "/p.txt", trajectory, TrajectoryFormat::kKitti).ok());
  ASSERT_TRUE(WriteKittiTimes(dir + "/times.txt", trajectory).ok());
  EXPECT_EQ(DetectTrajectoryFormat(dir + "/p.txt").value(), TrajectoryFormat::kKitti);
  const auto with_times =
      ReadTrajectory(dir + "/p.txt", TrajectoryFormat::kAuto, dir + "/times.txt");
  ASSERT_TRUE(with_times.ok()) << with_times.status().ToString();
  ExpectSamePoses(trajectory, *with_times, 1e-6, 1e-9);
  const auto indexed = ReadTrajectory(dir + "/p.txt");
  ASSERT_TRUE(indexed.ok());
  ASSERT_EQ(indexed->size(), 20u);
  for (size_t i = 0; i < indexed->size(); ++i) EXPECT_EQ((*indexed)[i].timestamp_s, double(i));
}

TEST(TrajectoryIo, EurocNanosecondsKeepFullPrecision) {
  const std::string dir = testing::MakeTempDir("traj_euroc_ns");
  const std::string path = testing::WriteTextFile(dir, "gt.csv",
                                                  "#timestamp [ns],p_x,p_y,p_z,q_w,q_x,q_y,q_z\n"
                                                  "1403715274312143104.0000000000,1,2,3,1,0,0,0\n"
                                                  "1403715274362142976,1,2,3,2,0,0,0,9,9,9\n");
  const auto read = ReadTrajectory(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->size(), 2u);
  // Subtracting the whole seconds leaves only the sub-second part to compare.
  EXPECT_NEAR((*read)[0].timestamp_s - 1403715274.0, 0.312143104, 1e-6);
  EXPECT_NEAR((*read)[1].timestamp_s - (*read)[0].timestamp_s, 0.049999872, 1e-6);
  // qw = 2 is normalised to the identity.
  EXPECT_NEAR((*read)[1].world_from_cam.rotation.w(), 1.0, 1e-15);
}

TEST(TrajectoryIo, TumCommentsAndNonUnitQuaternionsAreNormalised) {
  const std::string dir = testing::MakeTempDir("traj_tum_norm");
  const std::string path =
      testing::WriteTextFile(dir, "t.txt", "# header\n1.0 0 0 0 0 0 0 2\n\n2.0 1 1 1 0 0 3 0\n");
  const auto read = ReadTrajectory(path, TrajectoryFormat::kTum);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->size(), 2u);
  EXPECT_NEAR((*read)[1].world_from_cam.rotation.z(), 1.0, 1e-15);
}

struct BadCase {
  const char* name;
  const char* contents;
  TrajectoryFormat format;
  const char* expected;  // substring of the message after "file:line: "
  int line;
};

// Printed by name (the default prints the struct's bytes, padding included).
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class TrajectoryIoBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(TrajectoryIoBadInput, OneLineErrorNamingFileAndLine) {
  const BadCase& c = GetParam();
  const std::string dir = testing::MakeTempDir(std::string("traj_bad_") + c.name);
  const std::string path = testing::WriteTextFile(dir, "t.txt", c.contents);
  const auto read = ReadTrajectory(path, c.format);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kParseError);
  const std::string& message = read.status().message();
  EXPECT_THAT(message, HasSubstr(path + ":" + std::to_string(c.line) + ": "));
  EXPECT_THAT(message, HasSubstr(c.expected));
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    All, TrajectoryIoBadInput,
    ::testing::Values(
        BadCase{"tum_fields", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n", TrajectoryFormat::kTum,
                "expected 8", 2},
        BadCase{"tum_number", "1 0 0 0 0 0 0 1\n2 0 0 x 0 0 0 1\n", TrajectoryFormat::kTum,
                "'x' is not a finite number", 2},
        BadCase{"tum_nan", "1 0 0 nan 0 0 0 1\n", TrajectoryFormat::kTum, "'nan'", 1},
        BadCase{"tum_order", "# c\n2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum,
                "before the previous", 3},
        BadCase{"tum_zero_q", "1 0 0 0 0 0 0 0\n", TrajectoryFormat::kTum, "zero norm", 1},
        BadCase{"euroc_fields", "#h\n1,2,3\n", TrajectoryFormat::kEuroc, "at least 8", 2},
        BadCase{"euroc_ns", "#h\n1.5e9,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc,
                "integer nanoseconds", 2},
        BadCase{"euroc_order", "10,0,0,0,1,0,0,0\n5,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc,
                "before the previous", 2},
        BadCase{"euroc_zero_q", "10,0,0,0,0,0,0,0\n", TrajectoryFormat::kEuroc, "zero norm", 1},
        BadCase{"kitti_fields", "1 0 0 0 0 1 0 0 0 0 1\n", TrajectoryFormat::kKitti, "expected 12",
                1},
        BadCase{"kitti_singular", "0 0 0 1 0 0 0 2 0 0 0 3\n", TrajectoryFormat::kKitti, "singular",
                1},
        BadCase{"auto_shape", "1 2 3\n", TrajectoryFormat::kAuto, "not a TUM", 1}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(TrajectoryIo, RepeatedTimestampsAreKept) {
  const std::string dir = testing::MakeTempDir("traj_repeat");
  const std::string path =
      testing::WriteTextFile(dir, "t.txt", "2 0 0 0 0 0 0 1\n2 1 0 0 0 0 0 1\n3 0 0 0 0 0 0 1\n");
  const auto read = ReadTrajectory(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->size(), 3u);
}

TEST(TrajectoryIo, MissingFileIsNotFound) {
  const auto read = ReadTrajectory("/nonexistent/vloc/traj.txt");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(read.status().message(), HasSubstr("/nonexistent/vloc/traj.txt"));
}

TEST(TrajectoryIo, KittiTimesCountMismatch) {
  const std::string dir = testing::MakeTempDir("traj_kitti_times");
  const std::string poses = testing::WriteTextFile(dir, "p.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  const std::string times = testing::WriteTextFile(dir, "times.txt", "0.0\n0.1\n");
  const auto read = ReadTrajectory(poses, TrajectoryFormat::kKitti, times);
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(read.status().message(), HasSubstr("2 timestamps for 1 poses"));
}

TEST(TrajectoryIo, WriteNeedsAFormat) {
  const std::string dir = testing::MakeTempDir("traj_write_auto");
  EXPECT_EQ(WriteTrajectory(dir + "/t.txt", {}, TrajectoryFormat::kAuto).code(),
            StatusCode::kInvalidArgument);
}

TEST(TrajectoryIo, SharedTrajectoriesHaveTheExpectedPoseCounts) {
  VLOC_DATA_OR_SKIP(dir, "trajectories");
  const std::pair<const char*, size_t> files[] = {
      {"freiburg1_xyz-groundtruth.txt", 3000},
      {"freiburg1_xyz-rgbdslam.txt", 788},
      {"fr2_desk_groundtruth.txt", 20957},
      {"fr2_desk_ORB.txt", 2893},
  };
  for (const auto& [name, count] : files) {
    const auto read = ReadTrajectory(dir + "/" + name);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    EXPECT_EQ(read->size(), count) << name;
    EXPECT_EQ(DetectTrajectoryFormat(dir + "/" + name).value(), TrajectoryFormat::kTum);
  }
  // First pose of fr1_xyz ground truth: 1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 ...
  const Trajectory gt = ReadTrajectory(dir + "/freiburg1_xyz-groundtruth.txt").value();
  EXPECT_NEAR(gt.front().timestamp_s, 1305031098.6659, 1e-6);
  EXPECT_NEAR(gt.front().world_from_cam.translation.x(), 1.3563, 1e-12);
  EXPECT_NEAR(std::abs(gt.front().world_from_cam.rotation.x()), 0.6132, 1e-3);
}

TEST(TrajectoryIo, SharedEurocLeftCameraGroundTruth) {
  VLOC_DATA_OR_SKIP(path, "euroc_v1_01_micro/groundtruth_left_cam_V101.csv");
  const auto read = ReadTrajectory(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->size(), 2871u);
  EXPECT_NEAR(read->front().timestamp_s - 1403715274.0, 0.312143104, 1e-6);
}

}  // namespace
}  // namespace vloc
