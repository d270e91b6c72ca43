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
                     int clutter, unsigned seed, double descriptor_noise = 0.1,
                     std::vector<int>* source_point = nullptr) {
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
    if (source_point != nullptr) source_point->push_back(static_cast<int>(i));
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
  // The synthetic map's global descriptors are random: the query's is the normalised sum of
  // those of keyframes 10 and 11, between which it lies.
  std::vector<float> QueryGlobalDescriptor() const {
    std::vector<float> sum = map_.keyframes()[10].global_descriptor;
    const std::vector<float>& other = map_.keyframes()[11].global_descriptor;
    float norm = 0;
    for (size_t i = 0; i < sum.size(); ++i) {
      sum[i] += other[i];
      norm += sum[i] * sum[i];
    }
    for (float& v : sum) v /= std::sqrt(norm);
    return sum;
  }
  PriorMap map_;
  MapIndex index_;
};

TEST_F(ImageLocalizerTest, PredictionOneMetreAndFiveDegreesOffConverges) {
  const Rigid3d truth = TruePose();
  std::vector<int> source;
  const FeatureSet query = MakeQuery(map_, camera(), truth, 300, 1, 0.1, &source);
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
  int wrong = 0;
  for (const MapAssociation& a : result.inliers) {
    wrong += a.keypoint >= static_cast<int>(source.size()) || source[static_cast<size_t>(a.keypoint)] != a.point_index;
  }
  EXPECT_EQ(wrong, 0);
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
  const ImageLocalizationResult result = localizer.LocalizeGlobal(camera(), query, QueryGlobalDescriptor());
  ASSERT_TRUE(result.localized) << result.reason;
  EXPECT_LE(std::max(result.retrieval_rank, result.confirming_rank), 1);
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

// The map twice: the second copy of every keyframe and point 100 m above the first, with the
// same descriptors. Every image of it is explained equally well by two places.
PriorMap DuplicatePlaces(const PriorMap& map) {
  PriorMap twice(map.metadata());
  const Rigid3d up(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 100));
  const uint32_t keyframe_offset = 100000, point_offset = 1000000;
  for (int copy = 0; copy < 2; ++copy) {
    for (MapKeyframe keyframe : map.keyframes()) {
      keyframe.point_ids.clear();
      if (copy == 1) {
        keyframe.id = MapKeyframeId(keyframe.id.value + keyframe_offset);
        keyframe.cam_from_map = keyframe.cam_from_map * up.Inverse();
      }
      EXPECT_TRUE(twice.AddKeyframe(std::move(keyframe)).ok());
    }
  }
  for (int copy = 0; copy < 2; ++copy) {
    for (size_t i = 0; i < map.points().size(); ++i) {
      MapPoint point = map.points()[i];
      if (copy == 1) {
        point.id = MapPointId(point.id.value + point_offset);
        point.position_in_map = up * point.position_in_map;
        for (MapObservation& o : point.observations) o.keyframe = MapKeyframeId(o.keyframe.value + keyframe_offset);
      }
      EXPECT_TRUE(twice.AddPoint(point, map.descriptors().row(static_cast<int>(i))).ok());
    }
  }
  EXPECT_TRUE(twice.LinkObservations().ok());
  return twice;
}

TEST_F(ImageLocalizerTest, GlobalLocalizationRefusesAnImageTwoPlacesExplain) {
  const PriorMap twice = DuplicatePlaces(map_);
  const MapIndex index(twice);
  const Rigid3d truth = TruePose();
  const FeatureSet query = MakeQuery(map_, camera(), truth, 300, 8);
  ImageLocalizationOptions options;
  options.retrieval_k = 6;
  const ImageLocalizer localizer(twice, index, options);
  const ImageLocalizationResult result = localizer.LocalizeGlobal(camera(), query, QueryGlobalDescriptor());
  EXPECT_FALSE(result.localized) << "at " << result.cam_from_map.Inverse().translation.transpose();
  EXPECT_NE(result.reason.find("two places explain the image"), std::string::npos) << result.reason;
  // With the check off, either copy may be returned: the check is what refuses it.
  options.uniqueness_ratio = 1.0;
  const ImageLocalizationResult unchecked =
      ImageLocalizer(twice, index, options).LocalizeGlobal(camera(), query, QueryGlobalDescriptor());
  EXPECT_TRUE(unchecked.localized) << unchecked.reason;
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
