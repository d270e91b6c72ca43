#include "vloc/localization/pnp_ransac.h"

#include <gtest/gtest.h>

#include <random>

#include "vloc/testing/random.h"

namespace vloc {
namespace {

const optim::PinholeIntrinsics kIntrinsics{450, 450, 319.5, 239.5, 0};

struct Planted {
  Rigid3d cam_from_world;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<char> outlier;
};

// Points in front of a camera, seen with 0.5 px noise; a fraction replaced by random pixels.
Planted Plant(int count, double outlier_fraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::normal_distribution<double> noise(0, 0.5);
  Planted p;
  p.cam_from_world = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
                             Eigen::Vector3d(0.5, -0.3, 2.0));
  const Rigid3d world_from_cam = p.cam_from_world.Inverse();
  for (int i = 0; i < count; ++i) {
    const double depth = 4 + 3 * (unit(rng) + 1);
    const double y = unit(rng) * 0.45 * depth;  // y first, as gcc drew them
    const Eigen::Vector3d in_cam(unit(rng) * 0.6 * depth, y, depth);
    p.points.push_back(world_from_cam * in_cam);
    Eigen::Vector2d pixel(kIntrinsics.fx * in_cam.x() / in_cam.z() + kIntrinsics.cx,
                          kIntrinsics.fy * in_cam.y() / in_cam.z() + kIntrinsics.cy);
    const bool outlier = i < static_cast<int>(outlier_fraction * count);
    if (outlier) {
      const double v = 240 + 240 * unit(rng);  // v first, as gcc drew them
      pixel = Eigen::Vector2d(320 + 320 * unit(rng), v);
    } else {
      pixel += testing::DrawVector<2>(noise, rng);
    }
    p.pixels.push_back(pixel);
    p.outlier.push_back(outlier ? 1 : 0);
  }
  return p;
}

TEST(PnpRansac, RecoversPlantedPoseWithHalfOutliers) {
  const Planted p = Plant(300, 0.5, 3);
  const std::optional<PnpRansacResult> result = EstimatePoseRansac(p.points, p.pixels, kIntrinsics, {});
  ASSERT_TRUE(result.has_value());
  const Rigid3d error = result->cam_from_world * p.cam_from_world.Inverse();
  EXPECT_LT(error.translation.norm(), 0.02);
  EXPECT_LT(error.RotationAngle(), 0.002);
  int outliers_taken = 0;
  for (int i : result->inliers) outliers_taken += p.outlier[static_cast<size_t>(i)];
  EXPECT_GE(result->inliers.size(), 140U);
  EXPECT_LE(outliers_taken, 3);  // a random pixel may fall within 6 px of its true projection
}

TEST(PnpRansac, SameInputsGiveTheSamePose) {
  const Planted p = Plant(200, 0.4, 5);
  const auto a = EstimatePoseRansac(p.points, p.pixels, kIntrinsics, {});
  const auto b = EstimatePoseRansac(p.points, p.pixels, kIntrinsics, {});
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->inliers, b->inliers);
  EXPECT_EQ(a->cam_from_world.translation, b->cam_from_world.translation);
}

TEST(PnpRansac, NoPoseFromOutliersAloneOrTooFewPoints) {
  const Planted outliers = Plant(200, 1.0, 7);
  EXPECT_FALSE(EstimatePoseRansac(outliers.points, outliers.pixels, kIntrinsics, {}).has_value());
  const Planted few = Plant(8, 0.0, 9);
  EXPECT_FALSE(EstimatePoseRansac(few.points, few.pixels, kIntrinsics, {}).has_value());
}

TEST(PnpRansac, OptionsAreValidated) {
  PnpRansacOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.confidence = 1.0;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.min_inliers = 3;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.max_error_px = 0;
  EXPECT_FALSE(options.Validate().ok());
}

}  // namespace
}  // namespace vloc
