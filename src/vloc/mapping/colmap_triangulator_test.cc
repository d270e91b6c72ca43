// The COLMAP back-end of map building: the database writer (read back with SQLite), the text
// model writer (read back with ReadColmapModelText), keyframe pair selection, the whole route
// through `colmap point_triangulator` on a small synthetic scene (skipped without `colmap`) and
// its failures (no `colmap`, a work folder that cannot be created).

#include <gtest/gtest.h>

#include <sqlite3.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "vloc/mapping/colmap_database.h"
#include "vloc/mapping/colmap_model.h"
#include "vloc/mapping/keyframe_pairs.h"
#include "vloc/mapping/map_builder.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

using testing::MakeTempDir;
using testing::WriteTextFile;

const Camera kCamera = Camera::Pinhole(640, 480, 400, 400, 319.5, 239.5);

long long QueryInt(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sql;
  long long value = -1;
  if (sqlite3_step(stmt) == SQLITE_ROW) value = sqlite3_column_int64(stmt, 0);
  sqlite3_finalize(stmt);
  return value;
}

TEST(ColmapDatabaseTest, PairIdFollowsColmap) {
  EXPECT_EQ(ColmapPairId(1, 2), 2147483647ULL + 2);
  EXPECT_EQ(ColmapPairId(2, 1), ColmapPairId(1, 2));
  EXPECT_EQ(ColmapPairId(3, 7), 3ULL * 2147483647ULL + 7);
}

TEST(ColmapDatabaseTest, RoundTripThroughSqlite) {
  const std::string path = MakeTempDir("colmap_db") + "/database.db";
  {
    Result<ColmapDatabase> db = ColmapDatabase::Create(path);
    ASSERT_TRUE(db.ok()) << db.status().ToString();
    ASSERT_TRUE(db->Begin().ok());
    ASSERT_TRUE(db->AddCamera(1, kCamera).ok());
    std::vector<Keypoint> keypoints(3);
    keypoints[1].x = 10;
    keypoints[1].y = 20;
    ASSERT_TRUE(db->AddImage(1, "a", 1).ok());
    ASSERT_TRUE(db->AddImage(2, "b", 1).ok());
    ASSERT_TRUE(db->AddKeypoints(1, keypoints).ok());
    ASSERT_TRUE(db->AddKeypoints(2, keypoints).ok());
    // Given as (image 2, image 1): stored swapped, in pair-id order.
    const std::vector<std::pair<uint32_t, uint32_t>> matches = {{0, 1}, {2, 0}};
    ASSERT_TRUE(db->AddMatches(2, 1, matches).ok());
    ASSERT_TRUE(db->AddTwoViewGeometry(2, 1, matches, kColmapCalibrated, Eigen::Quaterniond::Identity(),
                                       Eigen::Vector3d(1, 0, 0))
                    .ok());
    EXPECT_FALSE(db->AddImage(0, "zero", 1).ok());
    ASSERT_TRUE(db->Commit().ok());
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  EXPECT_EQ(QueryInt(db, "SELECT COUNT(*) FROM cameras"), 1);
  EXPECT_EQ(QueryInt(db, "SELECT model FROM cameras"), 1);  // PINHOLE
  EXPECT_EQ(QueryInt(db, "SELECT COUNT(*) FROM images"), 2);
  EXPECT_EQ(QueryInt(db, "SELECT SUM(rows) FROM keypoints"), 6);
  EXPECT_EQ(QueryInt(db, "SELECT cols FROM keypoints WHERE image_id = 1"), 4);
  const std::string pair = std::to_string(ColmapPairId(1, 2));
  EXPECT_EQ(QueryInt(db, "SELECT rows FROM matches WHERE pair_id = " + pair), 2);
  EXPECT_EQ(QueryInt(db, "SELECT config FROM two_view_geometries WHERE pair_id = " + pair), 2);
  // Keypoint 1 of image 1 at (10.5, 20.5): COLMAP's pixel corner convention.
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT data FROM keypoints WHERE image_id = 1", -1, &stmt, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  ASSERT_EQ(sqlite3_column_bytes(stmt, 0), 3 * 4 * 4);
  const float* xy = static_cast<const float*>(sqlite3_column_blob(stmt, 0));
  EXPECT_FLOAT_EQ(xy[4], 10.5F);
  EXPECT_FLOAT_EQ(xy[5], 20.5F);
  sqlite3_finalize(stmt);
  // The matches of (2, 1) stored as (image 1, image 2) columns.
  ASSERT_EQ(sqlite3_prepare_v2(db, ("SELECT data FROM matches WHERE pair_id = " + pair).c_str(), -1, &stmt, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  const uint32_t* m = static_cast<const uint32_t*>(sqlite3_column_blob(stmt, 0));
  EXPECT_EQ(m[0], 1u);
  EXPECT_EQ(m[1], 0u);
  EXPECT_EQ(m[2], 0u);
  EXPECT_EQ(m[3], 2u);
  sqlite3_finalize(stmt);
  sqlite3_close(db);
}

TEST(ColmapDatabaseTest, UnwritablePathFails) {
  const std::string dir = MakeTempDir("colmap_db_bad");
  WriteTextFile(dir, "file", "x");
  const Result<ColmapDatabase> db = ColmapDatabase::Create(dir + "/file/database.db");
  ASSERT_FALSE(db.ok());
  EXPECT_NE(db.status().message().find("file/database.db"), std::string::npos) << db.status().ToString();
}

TEST(ColmapModelTest, TextWriterRoundTrip) {
  const std::string dir = MakeTempDir("colmap_model_write");
  ColmapModel model;
  model.cameras.emplace(1, kCamera);
  ColmapImage image;
  image.image_id = 3;
  image.camera_id = 1;
  image.name = "kf000003";
  image.cam_from_world = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())),
                                 Eigen::Vector3d(1, 2, 3));
  model.images.push_back(image);
  ASSERT_TRUE(WriteColmapModelText(model, dir).ok());
  const Result<ColmapModel> read = ReadColmapModelText(dir);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->images.size(), 1u);
  EXPECT_EQ(read->images[0].name, "kf000003");
  EXPECT_TRUE(read->images[0].points2d.empty());
  EXPECT_LT((read->images[0].cam_from_world.translation - image.cam_from_world.translation).norm(), 1e-12);
  EXPECT_NEAR(read->images[0].cam_from_world.rotation.angularDistance(image.cam_from_world.rotation), 0.0, 1e-12);
  ASSERT_EQ(read->cameras.count(1), 1u);
  EXPECT_NEAR(read->cameras.at(1).cx(), 319.5, 1e-12);
  EXPECT_TRUE(read->points.empty());
}

TEST(KeyframePairsTest, WindowWithinRecordingOverlapAcross) {
  // Recording 0 drives along +x, recording 1 drives back along the same line, looking the same way.
  std::vector<Rigid3d> cam_from_map;
  std::vector<int> recording;
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < 5; ++k) {
      const double x = r == 0 ? k : 4 - k;
      cam_from_map.push_back(Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(x, 0, 0)).Inverse());
      recording.push_back(r);
    }
  }
  KeyframePairOptions options;
  options.window = 1;
  const auto window_only = SelectKeyframePairs(cam_from_map, recording, options);
  EXPECT_EQ(window_only.size(), 8u);  // 4 per recording, none across
  for (const auto& [i, j] : window_only) EXPECT_EQ(recording[i], recording[j]);
  options.overlap_distance_m = 0.5;
  const auto with_overlap = SelectKeyframePairs(cam_from_map, recording, options);
  // Plus the 5 keyframes of recording 0 with the one of recording 1 at the same place.
  EXPECT_EQ(with_overlap.size(), 13u);
  EXPECT_TRUE(std::is_sorted(with_overlap.begin(), with_overlap.end()));
  EXPECT_NE(std::find(with_overlap.begin(), with_overlap.end(), std::make_pair(0, 9)), with_overlap.end());
  // At most one overlap partner per keyframe: the 5 keyframes of recording 1 each get theirs
  // (the same ones), so no more pairs than before, and none are lost below the bound.
  options.max_overlap_pairs = 1;
  EXPECT_EQ(SelectKeyframePairs(cam_from_map, recording, options).size(), 13u);
  options.overlap_angle_deg = -1;
  EXPECT_FALSE(options.Validate().ok());
}

// Points on three walls seen by cameras moving along x; each point has a random descriptor,
// every observation a noisy copy of it (exact pixels plus noise).
std::vector<MappingKeyframe> MakeKeyframes(int count, std::vector<Eigen::Vector3d>* points) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<cv::Mat> descriptors;
  for (int i = 0; i < 500; ++i) {
    const double a = uniform(rng), b = uniform(rng);
    points->push_back(i % 2 == 0 ? Eigen::Vector3d(2 + 4 * a, 1.5 * b, 6.0) : Eigen::Vector3d(-3.0, 1.5 * b, 4 + 2 * a));
    cv::Mat d(1, 32, CV_32F);
    for (int c = 0; c < 32; ++c) d.at<float>(c) = static_cast<float>(noise(rng));
    descriptors.push_back(d / cv::norm(d));
  }
  std::vector<MappingKeyframe> keyframes;
  for (int k = 0; k < count; ++k) {
    const Rigid3d world_from_cam(Eigen::Quaterniond(Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY())),
                                 Eigen::Vector3d(0.4 * k, 0, 0));
    MappingKeyframe kf;
    kf.timestamp_s = k;
    kf.name = "frame" + std::to_string(k);
    kf.cam_from_map = world_from_cam.Inverse();
    kf.features.model = "synthetic";
    kf.features.descriptor_type = DescriptorType::kFloat;
    std::vector<cv::Mat> rows;
    for (size_t p = 0; p < points->size(); ++p) {
      Eigen::Vector2d pixel;
      if (kCamera.Project(kf.cam_from_map * (*points)[p], &pixel) != ProjectionStatus::kSuccessful) continue;
      Keypoint kp;
      kp.x = static_cast<float>(pixel.x() + 0.3 * noise(rng));
      kp.y = static_cast<float>(pixel.y() + 0.3 * noise(rng));
      kf.features.keypoints.push_back(kp);
      cv::Mat d = descriptors[p].clone();
      for (int c = 0; c < 32; ++c) d.at<float>(c) += static_cast<float>(0.05 * noise(rng));
      rows.push_back(d / cv::norm(d));
    }
    cv::vconcat(rows, kf.features.descriptors);
    keyframes.push_back(std::move(kf));
  }
  return keyframes;
}

bool ColmapOnPath() { return std::system("colmap help > /dev/null 2>&1") == 0; }

TEST(ColmapTriangulatorTest, EndToEndOnSyntheticKeyframes) {
  if (!ColmapOnPath()) GTEST_SKIP() << "colmap is not on PATH (Debian package colmap); COLMAP route not tested";
  std::vector<Eigen::Vector3d> truth;
  const std::vector<MappingKeyframe> keyframes = MakeKeyframes(8, &truth);
  MapBuildOptions options;
  options.triangulator = MapTriangulator::kColmap;
  options.colmap.work_dir = MakeTempDir("colmap_route") + "/work";
  options.colmap.num_threads = 1;
  MapBuildStats stats;
  const Result<PriorMap> map = BuildMap(kCamera, keyframes, options, &stats);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_GT(map->points().size(), 300u);
  EXPECT_GT(stats.epipolar_matches, 1000);
  // Every point lies near its nearest true point (the walls' points are 5+ cm apart).
  size_t accurate = 0;
  for (const MapPoint& p : map->points()) {
    double best = 1e9;
    for (const Eigen::Vector3d& t : truth) best = std::min(best, (p.position_in_map - t).norm());
    accurate += best < 0.05 ? 1 : 0;
    EXPECT_GE(p.observations.size(), 2u);
  }
  EXPECT_GT(accurate, map->points().size() * 95 / 100);
  // The work folder was kept, with COLMAP's log.
  EXPECT_TRUE(std::filesystem::exists(options.colmap.work_dir + "/colmap.log"));
  EXPECT_TRUE(std::filesystem::exists(options.colmap.work_dir + "/database.db"));
}

TEST(ColmapTriangulatorTest, MissingColmapIsOneLineNotFound) {
  std::vector<Eigen::Vector3d> truth;
  const std::vector<MappingKeyframe> keyframes = MakeKeyframes(3, &truth);
  MapBuildOptions options;
  options.triangulator = MapTriangulator::kColmap;
  options.colmap.executable = "vloc-test-no-such-colmap";
  const Result<PriorMap> map = BuildMap(kCamera, keyframes, options);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ExitCodeFor(map.status().code()), 3);
  const std::string message = map.status().message();
  EXPECT_NE(message.find("vloc-test-no-such-colmap point_triangulator"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(ColmapTriangulatorTest, UnwritableWorkFolderFails) {
  std::vector<Eigen::Vector3d> truth;
  const std::vector<MappingKeyframe> keyframes = MakeKeyframes(3, &truth);
  const std::string dir = MakeTempDir("colmap_work_bad");
  WriteTextFile(dir, "file", "x");
  MapBuildOptions options;
  options.triangulator = MapTriangulator::kColmap;
  options.colmap.work_dir = dir + "/file/work";
  const Result<PriorMap> map = BuildMap(kCamera, keyframes, options);
  ASSERT_FALSE(map.ok());
  EXPECT_NE(map.status().message().find("file/work"), std::string::npos) << map.status().ToString();
  EXPECT_EQ(map.status().message().find('\n'), std::string::npos);
}

}  // namespace
}  // namespace vloc
