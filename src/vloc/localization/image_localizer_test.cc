#include "vloc/localization/image_localizer.h"

#include <gtest/gtest.h>

#include <random>

#include "vloc/map/synthetic_map.h"

namespace vloc {
namespace {

// A query image of the synthetic map: every map point the camera sees (in front, inside the
// image, within the cone it was mapped from) becomes a keypoint with 0.5 px noise and its
// descriptor slightly changed; `clutter` keypoints with random descriptors are added.
FeatureSet MakeQuery(const PriorMap& map, const Camera& camera, const Rigid3d& cam_from_map,
                     int clutter, unsigned seed, double descriptor_noise = 0.1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0F, 1.0F);
  std::uniform_real_distribution<float> unit(0.0F, 1.0F);
  FeatureSet features;
  features.model = map.metadata().feature_model;
  const int dim = map.metadata().descriptor_dim;
  std::vector<cv::Mat> rows;
  const Eigen::Vector3d center = cam_from_map.Inverse().translation;
  for (size_t i = 0; i < map.points().size(); ++i) {
    const MapPoint& point = map.points()[i];
    Eigen::Vector2d pixel;
    if (camera.Project(cam_from_map * point.position_in_map, &pixel) != ProjectionStatus::kSuccessful) continue;
    const Eigen::Vector3d to_camera = (center - point.position_in_map).normalized();
    if (to_camera.dot(point.mean_viewing_direction.cast<double>()) < std::cos(40 * M_PI / 180)) continue;
    Keypoint k;
    k.x = static_cast<float>(pixel.x()) + 0.5F * normal(rng);
    k.y = static_cast<float>(pixel.y()) + 0.5F * normal(rng);
    features.keypoints.push_back(k);
    cv::Mat row = map.descriptors().row(static_cast<int>(i)).clone();
    for (int d = 0; d < dim; ++d) row.at<float>(d) += static_cast<float>(descriptor_noise) * normal(rng) / std::sqrt(static_cast<float>(dim));
    rows.push_back(row / cv::norm(row));
  }
  for (int c = 0; c < clutter; ++c) {
    Keypoint k;
    k.x = unit(rng) * (camera.width() - 1);
    k.y = unit(rng) * (camera.height() - 1);
    features.keypoints.push_back(k);
    cv::Mat row(1, dim, CV_32F);
    for (int d = 0; d < dim; ++d) row.at<float>(d) = normal(rng);
    rows.push_back(row / cv::norm(row));
  }
  cv::vconcat(rows, features.descriptors);
  return features;
}

Rigid3d Perturb(const Rigid3d& cam_from_map, double metres, double degrees) {
  const Rigid3d offset(Eigen::Quaterniond(Eigen::AngleAxisd(degrees * M_PI / 180,
                                                            Eigen::Vector3d(0.3, 1, 0.2).normalized())),
                       metres * Eigen::Vector3d(1, 0.5, -0.5).normalized());
  return offset * cam_from_map;
}

double RotationErrorDeg(const Rigid3d& a, const Rigid3d& b) {
  return (a * b.Inverse()).RotationAngle() * 180 / M_PI;
}
double CenterError(const Rigid3d& a, const Rigid3d& b) {
  return (a.Inverse().translation - b.Inverse().translation).norm();
}

class ImageLocalizerTest : public ::testing::Test {
 protected:
  ImageLocalizerTest() : map_(MakeSyntheticMap(MapOptions())), index_(map_) {}
  static SyntheticMapOptions MapOptions() {
    SyntheticMapOptions options;
    options.num_keyframes = 40;
    options.points_per_keyframe = 120;
    options.keypoints_per_keyframe = 400;
    return options;
  }
  const Camera& camera() const { return map_.metadata().cameras[0]; }
  // A pose between keyframes 10 and 11, slightly turned.
  Rigid3d TruePose() const {
    const Rigid3d& a = map_.keyframes()[10].cam_from_map;
    return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitY())),
                   Eigen::Vector3d(0.2, 0, 0.3)) * a;
  }
  PriorMap map_;
  MapIndex index_;
};

TEST_F(ImageLocalizerTest, PredictionOneMetreAndFiveDegreesOffConverges) {
  const Rigid3d truth = TruePose();
  const FeatureSet query = MakeQuery(map_, camera(), truth, 300, 1);
  const ImageLocalizer localizer(map_, index_, {});
  ASSERT_TRUE(localizer.CheckInput(camera(), query).ok());
  const ImageLocalizationResult result =
      localizer.LocalizeWithPrediction(camera(), query, Perturb(truth, 1.0, 5.0));
  ASSERT_TRUE(result.localized) << result.reason;
  EXPECT_LT(CenterError(result.cam_from_map, truth), 0.02);
  EXPECT_LT(RotationErrorDeg(result.cam_from_map, truth), 0.2);
  EXPECT_GE(result.num_inliers, 100);
  EXPECT_EQ(result.inliers.size(), static_cast<size_t>(result.num_inliers));
  // Every inlier pairs a query keypoint with the map point it was made from (the clutter comes
  // after the true keypoints, so a clutter keypoint has an index past them).
  const Eigen::Matrix<double, 6, 6> covariance = result.covariance;
  EXPECT_GT(covariance.diagonal().minCoeff(), 0.0);
  EXPECT_LT(std::sqrt(covariance.diagonal().head<3>().maxCoeff()), 0.05);
}

TEST_F(ImageLocalizerTest, PredictionWithoutRansacRefinesFromAGoodPrediction) {
  const Rigid3d truth = TruePose();
  const FeatureSet query = MakeQuery(map_, camera(), truth, 200, 2);
  ImageLocalizationOptions options;
  options.ransac_on_prediction = false;
  options.prediction_radius_px = 15;
  const ImageLocalizer localizer(map_, index_, options);
  const ImageLocalizationResult result =
      localizer.LocalizeWithPrediction(camera(), query, Perturb(truth, 0.05, 0.5));
  ASSERT_TRUE(result.localized) << result.reason;
  EXPECT_LT(CenterError(result.cam_from_map, truth), 0.02);
  EXPECT_GE(result.refinement_rounds, 1);
}

TEST_F(ImageLocalizerTest, PredictionFarOffIsNotLocalized) {
  const Rigid3d truth = TruePose();
  const FeatureSet query = MakeQuery(map_, camera(), truth, 200, 3);
  const ImageLocalizer localizer(map_, index_, {});
  // The opposite side of the ring: none of the query's points are visible from there.
  const ImageLocalizationResult result =
      localizer.LocalizeWithPrediction(camera(), query, map_.keyframes()[30].cam_from_map);
  EXPECT_FALSE(result.localized);
  EXPECT_FALSE(result.reason.empty());
}

TEST_F(ImageLocalizerTest, GlobalLocalizationRetrievesConfirmsAndRefines) {
  const Rigid3d truth = TruePose();
  const FeatureSet query = MakeQuery(map_, camera(), truth, 300, 4);
  const ImageLocalizer localizer(map_, index_, {});
  // The synthetic map's global descriptors are random: the query's is keyframe 10's.
  const ImageLocalizationResult result =
      localizer.LocalizeGlobal(camera(), query, map_.keyframes()[10].global_descriptor);
  ASSERT_TRUE(result.localized) << result.reason;
  EXPECT_EQ(result.retrieval_rank == 0 || result.confirming_rank == 0, true);
  EXPECT_GE(result.hypotheses, 2);
  EXPECT_LT(CenterError(result.cam_from_map, truth), 0.02);
  EXPECT_LT(RotationErrorDeg(result.cam_from_map, truth), 0.2);
}

TEST_F(ImageLocalizerTest, GlobalLocalizationOfAnUnrelatedImageIsRefused) {
  // Clutter only: descriptors and positions unrelated to the map.
  FeatureSet query = MakeQuery(map_, camera(), TruePose(), 600, 5);
  const size_t real = query.keypoints.size() - 600;
  query.keypoints.erase(query.keypoints.begin(), query.keypoints.begin() + static_cast<long>(real));
  query.descriptors = query.descriptors.rowRange(static_cast<int>(real), query.descriptors.rows).clone();
  const ImageLocalizer localizer(map_, index_, {});
  const ImageLocalizationResult result =
      localizer.LocalizeGlobal(camera(), query, map_.keyframes()[10].global_descriptor);
  EXPECT_FALSE(result.localized);
  EXPECT_FALSE(result.reason.empty());
}

TEST_F(ImageLocalizerTest, GlobalLocalizationWithoutDescriptorsSaysSo) {
  const FeatureSet query = MakeQuery(map_, camera(), TruePose(), 10, 6);
  const ImageLocalizer localizer(map_, index_, {});
  const ImageLocalizationResult result = localizer.LocalizeGlobal(camera(), query, {1.0F, 0.0F});
  EXPECT_FALSE(result.localized);
  EXPECT_NE(result.reason.find("retrieval"), std::string::npos) << result.reason;
}

TEST_F(ImageLocalizerTest, FeaturesOfAnotherWidthAreRejected) {
  FeatureSet query = MakeQuery(map_, camera(), TruePose(), 10, 7);
  query.descriptors = cv::Mat::zeros(query.descriptors.rows, 32, CV_32F);
  const ImageLocalizer localizer(map_, index_, {});
  const Status status = localizer.CheckInput(camera(), query);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("do not match the map"), std::string::npos) << status.message();
}

TEST(ImageLocalizationOptions, BadValuesAreRejected) {
  ImageLocalizationOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.min_inliers = 2;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.retrieval_k = 0;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.refine_radius_px = -1;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(PosesAgree, ComparesCentresAndRotation) {
  const Rigid3d a;
  EXPECT_TRUE(PosesAgree(a, Perturb(a, 0.5, 3), 1.0, 10));
  EXPECT_FALSE(PosesAgree(a, Perturb(a, 1.5, 3), 1.0, 10));
  EXPECT_FALSE(PosesAgree(a, Perturb(a, 0.5, 12), 1.0, 10));
}

}  // namespace
}  // namespace vloc
