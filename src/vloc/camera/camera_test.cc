// Tests of the runtime-selectable Camera: names, Create/Validate failures with their messages,
// projection outcomes and dispatch to the templated models.

#include "vloc/camera/camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "vloc/testing/random.h"

namespace vloc {
namespace {

using ::testing::HasSubstr;

std::vector<double> EurocRadTan() {
  return {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
}
std::vector<double> Fisheye() {
  return {190.978, 190.973, 254.932, 256.897, 0.0034823, 0.000715, -0.0020532, 0.00020293};
}

TEST(CameraModelNameTest, RoundTripsAndAcceptsSynonyms) {
  for (const auto model :
       {CameraModelId::kPinhole, CameraModelId::kRadTan, CameraModelId::kKannalaBrandt}) {
    const auto parsed = ParseCameraModelName(CameraModelName(model));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, model);
  }
  EXPECT_EQ(*ParseCameraModelName("radial-tangential"), CameraModelId::kRadTan);
  EXPECT_EQ(*ParseCameraModelName("equidistant"), CameraModelId::kKannalaBrandt);
  const auto bad = ParseCameraModelName("omni");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("'omni'"));
}

TEST(CameraCreateTest, AcceptsRealCalibrations) {
  const auto radtan = Camera::Create(CameraModelId::kRadTan, 752, 480, EurocRadTan());
  ASSERT_TRUE(radtan.ok()) << radtan.status().ToString();
  EXPECT_EQ(radtan->model(), CameraModelId::kRadTan);
  EXPECT_EQ(radtan->width(), 752);
  EXPECT_DOUBLE_EQ(radtan->cy(), 248.375);
  const auto fisheye = Camera::Create(CameraModelId::kKannalaBrandt, 512, 512, Fisheye());
  ASSERT_TRUE(fisheye.ok()) << fisheye.status().ToString();
  EXPECT_TRUE(Camera::Pinhole(640, 480, 525, 525, 319.5, 239.5).Validate().ok());
  EXPECT_EQ(Camera::Pinhole(640, 480, 525, 526, 319.5, 239.5).CalibrationMatrix()(1, 1), 526);
}

// Each impossible calibration is rejected with a message naming the problem.
TEST(CameraCreateTest, RejectsImpossibleCalibrations) {
  struct Case {
    CameraModelId model;
    int width, height;
    std::vector<double> params;
    const char* expected;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Case> cases = {
      {CameraModelId::kRadTan, 752, 480, {458, 457, 367, 248}, "expected 8 parameters, got 4"},
      {CameraModelId::kPinhole, 0, 480, {458, 457, 367, 248}, "image size must be > 0"},
      {CameraModelId::kPinhole, 752, -1, {458, 457, 367, 248}, "image size must be > 0"},
      {CameraModelId::kPinhole, 752, 480, {nan, 457, 367, 248}, "parameter 0 is not finite"},
      {CameraModelId::kRadTan, 752, 480, {458, 457, 367, 248, inf, 0, 0, 0}, "parameter 4"},
      {CameraModelId::kPinhole, 752, 480, {0, 457, 367, 248}, "focal lengths must be > 0"},
      {CameraModelId::kPinhole, 752, 480, {458, -457, 367, 248}, "focal lengths must be > 0"},
      {CameraModelId::kPinhole, 752, 480, {458, 457, 2000, 248}, "principal point"},
      {CameraModelId::kPinhole, 752, 480, {458, 457, 367, -300}, "principal point"},
      // Strong barrel distortion: r (1 - 0.6 r^2) peaks at r = 0.745 before the corners.
      {CameraModelId::kRadTan, 752, 480, {458, 457, 367, 248, -0.6, 0, 0, 0}, "folds the image"},
      {CameraModelId::kKannalaBrandt,
       512,
       512,
       {190, 190, 256, 256, -0.5, 0, 0, 0},
       "folds the image"},
  };
  for (const Case& c : cases) {
    const auto camera = Camera::Create(c.model, c.width, c.height, c.params);
    ASSERT_FALSE(camera.ok()) << c.expected;
    EXPECT_EQ(camera.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(camera.status().message(), HasSubstr(c.expected));
    EXPECT_THAT(camera.status().message(), HasSubstr(CameraModelName(c.model)));
  }
  EXPECT_FALSE(Camera().Validate().ok());
  EXPECT_FALSE(Camera::Pinhole(640, 480, -1, 525, 320, 240).Validate().ok());
}

TEST(CameraProjectTest, ReportsBehindOutsideAndSuccessful) {
  const Camera camera = *Camera::Create(CameraModelId::kRadTan, 752, 480, EurocRadTan());
  Eigen::Vector2d pixel(-1, -1);
  EXPECT_EQ(camera.Project({0.1, 0.1, -2}, &pixel), ProjectionStatus::kBehind);
  EXPECT_EQ(camera.Project({0.1, 0.1, 0}, &pixel), ProjectionStatus::kBehind);
  EXPECT_EQ(pixel, Eigen::Vector2d(-1, -1));
  EXPECT_EQ(camera.Project({0, 0, 2}, &pixel), ProjectionStatus::kSuccessful);
  EXPECT_NEAR(pixel.x(), camera.cx(), 1e-12);
  EXPECT_NEAR(pixel.y(), camera.cy(), 1e-12);
  // 56 degrees to the right: beyond the 752 px wide image, but projectable.
  EXPECT_EQ(camera.Project({3, 0, 2}, &pixel), ProjectionStatus::kOutsideImage);
  EXPECT_GT(pixel.x(), camera.width());
}

// A fold-back would map a far off-axis point back into the image; Camera reports it as outside.
TEST(CameraProjectTest, PointsBeyondTheMonotonicRadiusAreOutside) {
  // r (1 - 0.1 r^2) increases up to r = 1.83 (distorted radius 1.22), enough for this image.
  const auto camera =
      Camera::Create(CameraModelId::kRadTan, 640, 480, {500, 500, 320, 240, -0.1, 0, 0, 0});
  ASSERT_TRUE(camera.ok()) << camera.status().ToString();
  Eigen::Vector2d pixel;
  // r = 3.3: r_d = 3.3 (1 - 0.1 * 10.9) = -0.29, folded back into the image.
  EXPECT_EQ(camera->Project({3.3, 0, 1}, &pixel), ProjectionStatus::kOutsideImage);
  EXPECT_TRUE(camera->IsInside(pixel));
  EXPECT_EQ(camera->Project({0.3, 0, 1}, &pixel), ProjectionStatus::kSuccessful);
}

TEST(CameraProjectTest, DispatchesToTheModelsWithJacobians) {
  const std::vector<Camera> cameras = {
      Camera::Pinhole(752, 480, 458.654, 457.296, 367.215, 248.375),
      *Camera::Create(CameraModelId::kRadTan, 752, 480, EurocRadTan()),
      *Camera::Create(CameraModelId::kKannalaBrandt, 512, 512, Fisheye())};
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-0.3, 0.3);
  for (const Camera& camera : cameras) {
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d draw = testing::DrawVector<3>(unit, rng);
      const Eigen::Vector3d point(draw.x(), draw.y(), 1.3 + draw.z());
      Eigen::Vector2d pixel;
      Eigen::Vector2d expected_pixel = Eigen::Vector2d::Zero();
      Eigen::Matrix<double, 2, 3> jacobian;
      Eigen::Matrix<double, 2, 3> expected_jacobian = Eigen::Matrix<double, 2, 3>::Zero();
      ASSERT_EQ(camera.Project(point, &pixel, &jacobian), ProjectionStatus::kSuccessful);
      switch (camera.model()) {
        case CameraModelId::kPinhole:
          PinholeModel::Project(camera.params().data(), point, &expected_pixel, &expected_jacobian);
          break;
        case CameraModelId::kRadTan:
          RadTanModel::Project(camera.params().data(), point, &expected_pixel, &expected_jacobian);
          break;
        case CameraModelId::kKannalaBrandt:
          KannalaBrandtModel::Project(camera.params().data(), point, &expected_pixel,
                                      &expected_jacobian);
          break;
      }
      EXPECT_EQ(pixel, expected_pixel);
      EXPECT_EQ(jacobian, expected_jacobian);
      const Eigen::Vector3d ray = camera.Unproject(pixel);
      EXPECT_LT((ray.normalized() - point.normalized()).norm(), 1e-9) << camera.ToString();
      if (camera.model() == CameraModelId::kKannalaBrandt) {
        EXPECT_NEAR(ray.norm(), 1, 1e-12);
      } else {
        EXPECT_EQ(ray.z(), 1);
      }
    }
  }
}

// Beyond the fold no undistorted point maps to the pixel: Newton stops at its cap and says so.
TEST(CameraUnprojectTest, ReportsNonConvergenceBeyondTheFold) {
  // r (1 - 0.6 r^2) reaches at most 0.497; a pixel at distorted radius 0.8 has no preimage.
  const std::vector<double> params = {500, 500, 320, 240, -0.6, 0, 0, 0};
  Eigen::Vector3d ray;
  EXPECT_FALSE(RadTanModel::Unproject(params.data(), Eigen::Vector2d(320 + 400, 240), &ray));
  EXPECT_TRUE(ray.allFinite());
  EXPECT_TRUE(RadTanModel::Unproject(params.data(), Eigen::Vector2d(320 + 100, 240), &ray));
  const std::vector<double> kb = {190, 190, 256, 256, -0.5, 0, 0, 0};
  EXPECT_FALSE(KannalaBrandtModel::Unproject(kb.data(), Eigen::Vector2d(256 + 150, 256), &ray));
  EXPECT_TRUE(KannalaBrandtModel::Unproject(kb.data(), Eigen::Vector2d(256 + 50, 256), &ray));
}

TEST(CameraUnprojectTest, PrincipalPointIsTheOpticalAxis) {
  for (const Camera& camera :
       {*Camera::Create(CameraModelId::kRadTan, 752, 480, EurocRadTan()),
        *Camera::Create(CameraModelId::kKannalaBrandt, 512, 512, Fisheye())}) {
    const Eigen::Vector3d ray = camera.Unproject({camera.cx(), camera.cy()});
    EXPECT_LT((ray - Eigen::Vector3d::UnitZ()).norm(), 1e-15) << camera.ToString();
  }
}

TEST(CameraTest, IsInsideUsesPixelCentresAndMargin) {
  const Camera camera = Camera::Pinhole(640, 480, 500, 500, 320, 240);
  EXPECT_TRUE(camera.IsInside({-0.5, -0.5}));
  EXPECT_TRUE(camera.IsInside({639.5, 479.5}));
  EXPECT_FALSE(camera.IsInside({639.6, 100}));
  EXPECT_FALSE(camera.IsInside({100, -0.6}));
  EXPECT_FALSE(camera.IsInside({5, 100}, 10));
  EXPECT_TRUE(camera.IsInside({10, 100}, 10));
  EXPECT_EQ(camera.ToString(), "pinhole 640x480 [500, 500, 320, 240]");
}

}  // namespace
}  // namespace vloc
