// Map building on synthetic features with exact geometry, the save/load/query round trip, the
// COLMAP readers on a tiny hand-written model and the failure paths.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "vloc/map/map_index.h"
#include "vloc/map/map_io.h"
#include "vloc/mapping/colmap_model.h"
#include "vloc/map/global_descriptor.h"
#include "vloc/mapping/internal/track_sets.h"
#include "vloc/mapping/keyframe_depth.h"
#include "vloc/mapping/map_builder.h"
#include "vloc/mapping/sequence_mapper.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

using testing::MakeTempDir;
using testing::WriteTextFile;

const Camera kCamera = Camera::Pinhole(640, 480, 400, 400, 319.5, 239.5);

// The built-in back-end with its window-only pairs: what these tests measure (the COLMAP
// back-end has its own tests, colmap_triangulator_test.cc).
MapBuildOptions Builtin() {
  MapBuildOptions options;
  options.triangulator = MapTriangulator::kBuiltin;
  options.overlap_distance_m = 0.0;
  return options;
}

// A world of points on two walls seen by cameras moving along x; each point has a descriptor,
// every observation a noisy copy of it; plus distractor keypoints with random descriptors.
struct SyntheticScene {
  std::vector<Eigen::Vector3d> points;
  std::vector<MappingKeyframe> keyframes;
  // Per keyframe, per keypoint: the index of the true point or -1.
  std::vector<std::vector<int>> truth;
};

// Keyframe k is taken by cameras[k % cameras.size()].
SyntheticScene MakeScene(int num_keyframes, bool with_depth, double pixel_noise, unsigned seed,
                         const std::vector<Camera>& cameras = {kCamera}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  SyntheticScene scene;
  const int dim = 32;
  std::vector<cv::Mat> descriptors;
  for (int i = 0; i < 600; ++i) {
    // A wall at z = 6 m in front of the path and one at x = -3 m.
    const double a = uniform(rng), b = uniform(rng);
    scene.points.push_back(i % 2 == 0 ? Eigen::Vector3d(3 + 4 * a, 1.5 * b, 6.0)
                                      : Eigen::Vector3d(-3.0, 1.5 * b, 4 + 2 * a));
    cv::Mat d(1, dim, CV_32F);
    for (int c = 0; c < dim; ++c) d.at<float>(c) = static_cast<float>(noise(rng));
    descriptors.push_back(d / cv::norm(d));
  }
  for (int k = 0; k < num_keyframes; ++k) {
    // World-from-cam: moving along +x, looking along +z and turning slightly towards -x.
    const Eigen::Vector3d center(0.4 * k, 0.0, 0.0);
    const Eigen::Quaterniond world_from_cam_rotation(Eigen::AngleAxisd(-0.3 - 0.02 * k, Eigen::Vector3d::UnitY()));
    const Rigid3d world_from_cam(world_from_cam_rotation, center);
    MappingKeyframe kf;
    kf.timestamp_s = k;
    kf.name = "frame" + std::to_string(k);
    kf.cam_from_map = world_from_cam.Inverse();
    kf.camera = static_cast<uint32_t>(k % cameras.size());
    const Camera& camera = cameras[kf.camera];
    kf.features.model = "synthetic";
    kf.features.descriptor_type = DescriptorType::kFloat;
    std::vector<cv::Mat> rows;
    std::vector<int> truth;
    for (size_t p = 0; p < scene.points.size(); ++p) {
      const Eigen::Vector3d in_cam = kf.cam_from_map * scene.points[p];
      Eigen::Vector2d pixel;
      if (camera.Project(in_cam, &pixel) != ProjectionStatus::kSuccessful) continue;
      Keypoint kp;
      kp.x = static_cast<float>(pixel.x() + pixel_noise * noise(rng));
      kp.y = static_cast<float>(pixel.y() + pixel_noise * noise(rng));
      kf.features.keypoints.push_back(kp);
      cv::Mat d = descriptors[p].clone();
      for (int c = 0; c < dim; ++c) d.at<float>(c) += static_cast<float>(0.05 * noise(rng));
      rows.push_back(d / cv::norm(d));
      truth.push_back(static_cast<int>(p));
      if (with_depth) kf.depth_m.push_back(static_cast<float>(in_cam.z() * (1.0 + 0.005 * noise(rng))));
    }
    for (int n = 0; n < 100; ++n) {  // distractors
      Keypoint kp;
      kp.x = static_cast<float>(320 + 300 * uniform(rng));
      kp.y = static_cast<float>(240 + 220 * uniform(rng));
      kf.features.keypoints.push_back(kp);
      cv::Mat d(1, dim, CV_32F);
      for (int c = 0; c < dim; ++c) d.at<float>(c) = static_cast<float>(noise(rng));
      rows.push_back(d / cv::norm(d));
      truth.push_back(-1);
      if (with_depth) kf.depth_m.push_back(static_cast<float>(2 + 10 * std::abs(uniform(rng))));
    }
    cv::vconcat(rows, kf.features.descriptors);
    scene.keyframes.push_back(std::move(kf));
    scene.truth.push_back(truth);
  }
  return scene;
}

struct Accuracy {
  double rms_m = 0;
  double wrong_fraction = 0;  // observations not of the point's majority true point
  size_t points = 0;
};

Accuracy Evaluate(const PriorMap& map, const SyntheticScene& scene) {
  Accuracy a;
  double sum = 0;
  size_t wrong = 0, total = 0;
  for (const MapPoint& p : map.points()) {
    std::map<int, int> votes;
    for (const MapObservation& o : p.observations) ++votes[scene.truth[o.keyframe.value][o.keypoint]];
    int best = -1, best_votes = 0;
    for (const auto& [truth, count] : votes) {
      if (count > best_votes) {
        best = truth;
        best_votes = count;
      }
    }
    wrong += p.observations.size() - best_votes;
    total += p.observations.size();
    if (best < 0) continue;
    sum += (p.position_in_map - scene.points[best]).squaredNorm();
    ++a.points;
  }
  a.rms_m = a.points ? std::sqrt(sum / a.points) : 1e9;
  a.wrong_fraction = total ? static_cast<double>(wrong) / total : 1.0;
  return a;
}

TEST(BuildMapTest, MonocularPointsAreAccurate) {
  const SyntheticScene scene = MakeScene(10, /*with_depth=*/false, 0.5, 3);
  MapBuildStats stats;
  Result<PriorMap> map = BuildMap(kCamera, scene.keyframes, Builtin(), &stats);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  const Accuracy a = Evaluate(*map, scene);
  EXPECT_GT(a.points, 300u);
  EXPECT_LT(a.rms_m, 0.03);
  EXPECT_LT(a.wrong_fraction, 0.02);
  EXPECT_TRUE(map->Validate().ok());
  EXPECT_EQ(stats.points, static_cast<long long>(map->points().size()));
}

// Photo collections: keyframes of two cameras (another focal length, principal point and
// distortion), and the smallest case of two views.
TEST(BuildMapTest, SeveralCamerasAndTwoViews) {
  auto other = Camera::Create(CameraModelId::kRadTan, 800, 600,
                              {500, 500, 399.5, 299.5, -0.1, 0.01, 0.0, 0.0});
  ASSERT_TRUE(other.ok()) << other.status().ToString();
  const std::vector<Camera> cameras = {kCamera, *other};
  const SyntheticScene scene = MakeScene(8, /*with_depth=*/false, 0.5, 5, cameras);
  Result<PriorMap> map = BuildMap(cameras, scene.keyframes, Builtin());
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  const Accuracy a = Evaluate(*map, scene);
  EXPECT_GT(a.points, 300u);
  EXPECT_LT(a.rms_m, 0.03);
  EXPECT_LT(a.wrong_fraction, 0.02);
  ASSERT_EQ(map->metadata().cameras.size(), 2u);
  EXPECT_EQ(map->keyframes()[1].camera, 1u);
  // Two views 2 m apart (one per camera). With views 0.4 m apart every point's position sigma
  // exceeds max_position_sigma_m and none is kept.
  SyntheticScene pair_scene;
  pair_scene.points = scene.points;
  pair_scene.keyframes = {scene.keyframes[0], scene.keyframes[5]};
  pair_scene.truth = {scene.truth[0], scene.truth[5]};
  const std::vector<MappingKeyframe>& two = pair_scene.keyframes;
  Result<PriorMap> pair = BuildMap(cameras, two, Builtin());
  ASSERT_TRUE(pair.ok()) << pair.status().ToString();
  const Accuracy b = Evaluate(*pair, pair_scene);
  EXPECT_GT(b.points, 150u);
  EXPECT_LT(b.rms_m, 0.05);
  EXPECT_LT(b.wrong_fraction, 0.02);
  // A camera index beyond the cameras is an error, not a crash.
  std::vector<MappingKeyframe> broken = two;
  broken[1].camera = 2;
  EXPECT_EQ(BuildMap(cameras, broken, Builtin()).status().code(), StatusCode::kInvalidArgument);
}

TEST(BuildMapTest, DepthPointsAreAccurate) {
  const SyntheticScene scene = MakeScene(8, /*with_depth=*/true, 0.5, 4);
  Result<PriorMap> map = BuildMap(kCamera, scene.keyframes, Builtin());
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  const Accuracy a = Evaluate(*map, scene);
  EXPECT_GT(a.points, 300u);
  // Depths with 0.5 % noise (2.5 cm at 5 m) over about six views each.
  EXPECT_LT(a.rms_m, 0.04);
  EXPECT_LT(a.wrong_fraction, 0.02);
  for (const MapPoint& p : map->points()) {
    EXPECT_GE(p.observations.size(), 2u);
    EXPECT_NEAR(p.mean_viewing_direction.norm(), 1.0F, 1e-4F);
    EXPECT_LE(p.min_distance_m, p.max_distance_m);
  }
  // Every keyframe gets a unit global descriptor from the map's model (VLAD, PCA to keyframes - 1).
  ASSERT_FALSE(map->global_descriptor_model().empty());
  for (const MapKeyframe& kf : map->keyframes()) {
    ASSERT_EQ(kf.global_descriptor.size(), 7u);
    double n = 0;
    for (float v : kf.global_descriptor) n += v * v;
    EXPECT_NEAR(n, 1.0, 1e-4);
  }
}

TEST(TrackSetsTest, MergesChainsAndRefusesTwoKeypointsOfOneKeyframe) {
  // Three keyframes with 3 keypoints each: global indices 0-2, 3-5, 6-8.
  internal::TrackSets sets({0, 3, 6, 9});
  EXPECT_TRUE(sets.TryUnion(0, 3));  // kf0.0 - kf1.0
  EXPECT_TRUE(sets.TryUnion(3, 6));  // kf1.0 - kf2.0: chain of three keyframes
  EXPECT_EQ(sets.Find(0), sets.Find(6));
  EXPECT_TRUE(sets.TryUnion(6, 0));   // already one set
  EXPECT_FALSE(sets.TryUnion(0, 7));  // kf2.1 would be a second keypoint of keyframe 2
  EXPECT_NE(sets.Find(7), sets.Find(0));
  EXPECT_FALSE(sets.TryUnion(4, 0));  // nor a second of keyframe 1
  EXPECT_TRUE(sets.TryUnion(4, 7));   // a separate track
  EXPECT_FALSE(sets.TryUnion(4, 0));  // two tracks sharing keyframes 1 and 2 stay apart
  EXPECT_EQ(sets.Find(4), sets.Find(7));
}

// Points whose depths all carry the same bias (a consistent wrong stereo match) survive the
// robust refinement as inliers; max_depth_disagreement (its default) drops them and keeps the
// others.
TEST(BuildMapTest, DepthDisagreementFilterDropsBiasedDepths) {
  SyntheticScene scene = MakeScene(8, /*with_depth=*/true, 0.3, 7);
  for (size_t k = 0; k < scene.keyframes.size(); ++k) {
    for (size_t i = 0; i < scene.truth[k].size(); ++i) {
      if (scene.truth[k][i] >= 0 && scene.truth[k][i] % 5 == 0) scene.keyframes[k].depth_m[i] *= 1.08F;
    }
  }
  auto count_biased = [&](const PriorMap& map) {
    size_t biased = 0;
    for (const MapPoint& p : map.points()) {
      const int t = scene.truth[p.observations[0].keyframe.value][p.observations[0].keypoint];
      biased += (t >= 0 && t % 5 == 0) ? 1 : 0;
    }
    return biased;
  };
  MapBuildOptions options = Builtin();
  options.max_depth_disagreement = 0.0;  // off
  Result<PriorMap> loose = BuildMap(kCamera, scene.keyframes, options);
  ASSERT_TRUE(loose.ok()) << loose.status().ToString();
  options.max_depth_disagreement = MapBuildOptions().max_depth_disagreement;  // the default
  MapBuildStats stats;
  Result<PriorMap> strict = BuildMap(kCamera, scene.keyframes, options, &stats);
  ASSERT_TRUE(strict.ok()) << strict.status().ToString();
  EXPECT_GT(count_biased(*loose), 50u);
  EXPECT_LT(count_biased(*strict), count_biased(*loose) / 5);
  EXPECT_GT(stats.dropped_depth_disagreement, 0);
  EXPECT_GT(strict->points().size() - count_biased(*strict), 0.8 * (loose->points().size() - count_biased(*loose)));
}

// With refine_poses the poses move towards the truth from noisy reference poses (the priors hold
// them near the references); without it the map keeps the given poses exactly.
TEST(BuildMapTest, RefinePosesWithPriorsImprovesNoisyPoses) {
  SyntheticScene scene = MakeScene(8, /*with_depth=*/true, 0.3, 8);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Rigid3d> truth;
  for (MappingKeyframe& kf : scene.keyframes) {
    truth.push_back(kf.cam_from_map);
    Vector6d delta;
    delta << 0.02 * noise(rng), 0.02 * noise(rng), 0.02 * noise(rng), 0.003 * noise(rng),
        0.003 * noise(rng), 0.003 * noise(rng);
    kf.cam_from_map = Rigid3d::Exp(delta) * kf.cam_from_map;
  }
  auto rms_center_error = [&](const PriorMap& map) {
    double sum = 0;
    for (size_t k = 0; k < truth.size(); ++k) {
      sum += (map.keyframes()[k].center_in_map() - truth[k].Inverse().translation).squaredNorm();
    }
    return std::sqrt(sum / truth.size());
  };
  MapBuildOptions options = Builtin();
  Result<PriorMap> fixed = BuildMap(kCamera, scene.keyframes, options);
  ASSERT_TRUE(fixed.ok()) << fixed.status().ToString();
  for (size_t k = 0; k < truth.size(); ++k) {
    EXPECT_EQ(fixed->keyframes()[k].cam_from_map.translation, scene.keyframes[k].cam_from_map.translation);
  }
  options.refine_poses = true;
  options.pose_prior_sigma_translation_m = 0.05;
  options.pose_prior_sigma_rotation_rad = 0.01;
  Result<PriorMap> refined = BuildMap(kCamera, scene.keyframes, options);
  ASSERT_TRUE(refined.ok()) << refined.status().ToString();
  const double before = rms_center_error(*fixed), after = rms_center_error(*refined);
  EXPECT_LT(after, 0.6 * before) << before << " -> " << after;
  EXPECT_GE(Evaluate(*refined, scene).points, Evaluate(*fixed, scene).points);
  options.pose_prior_sigma_translation_m = 0;
  EXPECT_FALSE(BuildMap(kCamera, scene.keyframes, options).ok());
}

TEST(BuildMapTest, RoundTripBuildSaveLoadQuery) {
  const SyntheticScene scene = MakeScene(8, true, 0.5, 5);
  Result<PriorMap> built = BuildMap(kCamera, scene.keyframes, Builtin());
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  const std::string path = MakeTempDir("mapping_round_trip") + "/map.vmap";
  ASSERT_TRUE(SaveMap(*built, path).ok());
  Result<PriorMap> loaded = LoadMap(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  ASSERT_EQ(loaded->points().size(), built->points().size());
  ASSERT_EQ(loaded->keyframes().size(), built->keyframes().size());
  for (size_t i = 0; i < built->points().size(); ++i) {
    EXPECT_LT((loaded->points()[i].position_in_map - built->points()[i].position_in_map).norm(), 1e-9);
  }
  const MapIndex index(*loaded);
  const MapKeyframe& kf = loaded->keyframes()[3];
  const auto near = index.KeyframesNear(kf.center_in_map(), 0.1, 3);
  ASSERT_FALSE(near.empty());
  EXPECT_EQ(near.front(), kf.id);
  const auto retrieved = index.Retrieve(kf.global_descriptor, 1);
  ASSERT_EQ(retrieved.size(), 1u);
  EXPECT_EQ(retrieved.front().id, kf.id);
  const std::vector<int> visible = index.PointsVisibleFrom(kf.cam_from_map, loaded->metadata().cameras[0]);
  EXPECT_GT(visible.size(), 100u);
  EXPECT_FALSE(index.CovisibleKeyframes(kf.id, 3).empty());
}

TEST(BuildMapTest, RejectsBadInput) {
  EXPECT_EQ(BuildMap(kCamera, {}, Builtin()).status().code(), StatusCode::kInvalidArgument);
  SyntheticScene scene = MakeScene(3, true, 0.5, 6);
  scene.keyframes[1].depth_m.pop_back();
  const Status wrong_depth = BuildMap(kCamera, scene.keyframes, Builtin()).status();
  EXPECT_NE(wrong_depth.message().find("keyframe 1"), std::string::npos) << wrong_depth.ToString();
  scene = MakeScene(3, false, 0.5, 6);
  scene.keyframes[2].features.model = "other";
  EXPECT_EQ(BuildMap(kCamera, scene.keyframes, Builtin()).status().code(), StatusCode::kInvalidArgument);
  MapBuildOptions options = Builtin();
  options.min_views = 1;
  EXPECT_FALSE(options.Validate().ok());
  options = MapBuildOptions();
  options.subpixel.half_window = 0;
  EXPECT_FALSE(options.Validate().ok());
  scene = MakeScene(3, false, 0.5, 6);
  scene.keyframes[2].image = cv::Mat(480, 640, CV_16UC1, cv::Scalar(0));
  const Status wrong_image = BuildMap(kCamera, scene.keyframes, Builtin()).status();
  EXPECT_NE(wrong_image.message().find("keyframe 2"), std::string::npos) << wrong_image.ToString();
  EXPECT_NE(wrong_image.message().find("image"), std::string::npos) << wrong_image.ToString();
}

TEST(KeyframeSelectionTest, DistanceAndAngle) {
  std::vector<std::optional<Rigid3d>> poses;
  for (int i = 0; i < 20; ++i) poses.push_back(Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1 * i, 0, 0)));
  poses[5] = std::nullopt;
  poses[12] = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1.2, 0, 0));
  const std::vector<size_t> selected = SelectKeyframes(poses, 0.35, 10.0);
  // 11 is 0.3 m from 8; 12 turned 29 degrees; 13 turned back.
  const std::vector<size_t> expected = {0, 4, 8, 12, 13, 17};
  EXPECT_EQ(selected, expected);
  EXPECT_EQ(SelectKeyframes(poses, 0.35, 10.0, 3).size(), 3u);
}

TEST(StereoDepthTest, RowConstrainedMatching) {
  FeatureSet left, right;
  left.descriptor_type = right.descriptor_type = DescriptorType::kFloat;
  left.descriptors = cv::Mat::eye(3, 8, CV_32F);
  right.descriptors = cv::Mat::eye(3, 8, CV_32F);
  left.keypoints = {{100, 50}, {200, 80}, {300, 120}};
  right.keypoints = {{90, 50.5F}, {200, 80}, {250, 140}};  // 10 px; zero disparity; off the row
  Result<std::vector<float>> depth = StereoDepth(left, right, 400.0, 0.1);
  ASSERT_TRUE(depth.ok());
  EXPECT_NEAR((*depth)[0], 4.0F, 1e-5F);
  EXPECT_EQ((*depth)[1], 0.0F);
  EXPECT_EQ((*depth)[2], 0.0F);
  cv::Mat depth_image(10, 10, CV_32F, cv::Scalar(2.5F));
  const std::vector<float> sampled = DepthFromImage(depth_image, {{3.4F, 4.6F}, {20, 2}});
  EXPECT_EQ(sampled[0], 2.5F);
  EXPECT_EQ(sampled[1], 0.0F);
}

// A two-image model by hand; the binary files written with the layout COLMAP documents.
void WriteTinyTextModel(const std::string& dir) {
  WriteTextFile(dir, "cameras.txt", "# Camera list\n1 PINHOLE 640 480 400 410 320 240\n2 SIMPLE_RADIAL 320 240 200 160 120 0.01\n");
  WriteTextFile(dir, "images.txt",
                "# Image list\n1 1 0 0 0 0.5 0 0 1 img one.png\n100.5 200.5 7 10.5 20.5 -1\n"
                "2 0.7071067811865476 0 0.7071067811865476 0 0 0 1 2 b.png\n\n");
  WriteTextFile(dir, "points3D.txt", "7 1 2 3 255 0 0 0.25 1 0 2 5\n");
}

template <typename T>
void Put(std::string* s, T v) {
  s->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

void WriteTinyBinaryModel(const std::string& dir) {
  std::string cameras;
  Put<uint64_t>(&cameras, 2);
  Put<int32_t>(&cameras, 1); Put<int32_t>(&cameras, 1); Put<uint64_t>(&cameras, 640); Put<uint64_t>(&cameras, 480);
  for (double p : {400.0, 410.0, 320.0, 240.0}) Put(&cameras, p);
  Put<int32_t>(&cameras, 2); Put<int32_t>(&cameras, 2); Put<uint64_t>(&cameras, 320); Put<uint64_t>(&cameras, 240);
  for (double p : {200.0, 160.0, 120.0, 0.01}) Put(&cameras, p);
  std::string images;
  Put<uint64_t>(&images, 2);
  Put<int32_t>(&images, 1);
  for (double v : {1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0}) Put(&images, v);
  Put<int32_t>(&images, 1);
  images.append("img one.png", 12);  // with the terminating NUL
  Put<uint64_t>(&images, 2);
  Put(&images, 100.5); Put(&images, 200.5); Put<int64_t>(&images, 7);
  Put(&images, 10.5); Put(&images, 20.5); Put<int64_t>(&images, -1);
  Put<int32_t>(&images, 2);
  for (double v : {0.7071067811865476, 0.0, 0.7071067811865476, 0.0, 0.0, 0.0, 1.0}) Put(&images, v);
  Put<int32_t>(&images, 2);
  images.append("b.png", 6);
  Put<uint64_t>(&images, 0);
  std::string points;
  Put<uint64_t>(&points, 1);
  Put<uint64_t>(&points, 7);
  for (double v : {1.0, 2.0, 3.0}) Put(&points, v);
  Put<uint8_t>(&points, 255); Put<uint8_t>(&points, 0); Put<uint8_t>(&points, 0);
  Put(&points, 0.25);
  Put<uint64_t>(&points, 2);
  Put<int32_t>(&points, 1); Put<int32_t>(&points, 0); Put<int32_t>(&points, 2); Put<int32_t>(&points, 5);
  for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"cameras.bin", cameras},
                                    {"images.bin", images}, {"points3D.bin", points}}) {
    std::ofstream(dir + "/" + name, std::ios::binary) << bytes;
  }
}

void ExpectTinyModel(const ColmapModel& model) {
  ASSERT_EQ(model.cameras.size(), 2u);
  const Camera& c1 = model.cameras.at(1);
  EXPECT_EQ(c1.model(), CameraModelId::kPinhole);
  EXPECT_DOUBLE_EQ(c1.fy(), 410.0);
  EXPECT_DOUBLE_EQ(c1.cx(), 319.5);  // COLMAP corner convention -> vloc centre convention
  EXPECT_EQ(model.cameras.at(2).model(), CameraModelId::kRadTan);
  ASSERT_EQ(model.images.size(), 2u);
  EXPECT_EQ(model.images[0].name, "img one.png");
  EXPECT_NEAR(model.images[0].cam_from_world.translation.x(), 0.5, 1e-12);
  ASSERT_EQ(model.images[0].points2d.size(), 2u);
  EXPECT_DOUBLE_EQ(model.images[0].points2d[0].x(), 100.0);
  EXPECT_EQ(model.images[0].point3d_ids[1], -1);
  EXPECT_TRUE(model.images[1].points2d.empty());
  EXPECT_EQ(model.images[1].camera_id, 2u);
  const Eigen::Vector3d x = model.images[1].cam_from_world.rotation * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR(x.z(), -1.0, 1e-9);  // 90 degrees about y
  EXPECT_NEAR(model.images[1].cam_from_world.translation.z(), 1.0, 1e-12);
  ASSERT_EQ(model.points.size(), 1u);
  EXPECT_EQ(model.points[0].track.size(), 2u);
  EXPECT_DOUBLE_EQ(model.points[0].position.z(), 3.0);
}

TEST(ColmapModelTest, TextAndBinaryAgree) {
  const std::string text_dir = MakeTempDir("colmap_text");
  WriteTinyTextModel(text_dir);
  Result<ColmapModel> text = ReadColmapModel(text_dir);
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  ExpectTinyModel(*text);
  const std::string binary_dir = MakeTempDir("colmap_binary");
  WriteTinyBinaryModel(binary_dir);
  Result<ColmapModel> binary = ReadColmapModel(binary_dir);
  ASSERT_TRUE(binary.ok()) << binary.status().ToString();
  ExpectTinyModel(*binary);
}

TEST(ColmapModelTest, BadModelsGiveOneLineErrors) {
  EXPECT_EQ(ReadColmapModel("/nonexistent/colmap").status().code(), StatusCode::kNotFound);
  const std::string dir = MakeTempDir("colmap_bad");
  WriteTinyTextModel(dir);
  WriteTextFile(dir, "cameras.txt", "1 PINHOLE 640 480 400 410 320\n");
  const Status s = ReadColmapModel(dir).status();
  EXPECT_NE(s.message().find("cameras.txt:1:"), std::string::npos) << s.ToString();
  EXPECT_EQ(s.message().find('\n'), std::string::npos);
  WriteTextFile(dir, "cameras.txt", "1 FOV 640 480 400 410 320 240 0.1\n");
  EXPECT_NE(ReadColmapModel(dir).status().message().find("FOV"), std::string::npos);
  // Truncated binary images file.
  const std::string bdir = MakeTempDir("colmap_bad_binary");
  WriteTinyBinaryModel(bdir);
  std::ifstream in(bdir + "/images.bin", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (size_t cut : {size_t{4}, size_t{40}, bytes.size() - 3}) {
    std::ofstream(bdir + "/images.bin", std::ios::binary) << bytes.substr(0, cut);
    const Status t = ReadColmapModel(bdir).status();
    EXPECT_EQ(t.code(), StatusCode::kDataLoss) << cut;
    EXPECT_NE(t.message().find("images.bin"), std::string::npos);
  }
}

TEST(SequenceMapperTest, NoPosesIsAnError) {
  SequenceInfo info;
  info.directory = "seq_without_poses";
  SequenceCalibration calibration;
  calibration.camera = kCamera;
  std::vector<FrameRecord> frames = {{0.0, "a.png", "", ""}, {0.1, "b.png", "", ""}};
  Result<Sequence> sequence = Sequence::Create(info, calibration, frames, {});
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  const FeatureFunction never = [](const cv::Mat&) -> Result<FeatureSet> { return FeatureSet(); };
  const Status s = BuildMapFromSequence(*sequence, nullptr, never, {}).status();
  EXPECT_NE(s.message().find("no reference poses"), std::string::npos) << s.ToString();
  const Trajectory far_poses = {{100.0, Rigid3d()}};
  EXPECT_FALSE(BuildMapFromSequence(*sequence, &far_poses, never, {}).ok());
  // Several recordings: none, or a poses list of another length, are one-line errors; each
  // recording's own failure names it.
  EXPECT_EQ(BuildMapFromSequences({}, {}, never, {}).status().code(), StatusCode::kInvalidArgument);
  const Sequence* both[] = {&*sequence, &*sequence};
  const Status mismatch = BuildMapFromSequences({both[0], both[1]}, {&far_poses}, never, {}).status();
  EXPECT_NE(mismatch.message().find("1 poses files for 2 sequences"), std::string::npos) << mismatch.ToString();
  const Status none = BuildMapFromSequences({both[0], both[1]}, {}, never, {}).status();
  EXPECT_NE(none.message().find("no reference poses"), std::string::npos) << none.ToString();
}

}  // namespace
}  // namespace vloc
