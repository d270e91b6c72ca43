// Property tests of the templated camera models, typed over every model in float and double:
// Unproject(Project(x)) is the direction of x, Project(Unproject(p)) is p, and the analytic
// Jacobians match central differences. Fixed seeds.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include "vloc/camera/kannala_brandt.h"
#include "vloc/camera/pinhole.h"
#include "vloc/camera/radtan.h"

namespace vloc {
namespace {

// A realistic calibration per model: EuRoC cam0 for pinhole/radtan, TUM-VI-like fisheye for KB.
struct TestCalibration {
  int width;
  int height;
  std::vector<double> params;
};

template <typename Model>
TestCalibration CalibrationFor();
template <>
TestCalibration CalibrationFor<PinholeModel>() {
  return {752, 480, {458.654, 457.296, 367.215, 248.375}};
}
template <>
TestCalibration CalibrationFor<RadTanModel>() {
  return {
      752,
      480,
      {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05}};
}
template <>
TestCalibration CalibrationFor<KannalaBrandtModel>() {
  return {
      512, 512, {190.978, 190.973, 254.932, 256.897, 0.0034823, 0.000715, -0.0020532, 0.00020293}};
}

template <typename ModelT, typename ScalarT>
struct ModelAndScalar {
  using Model = ModelT;
  using Scalar = ScalarT;
};

template <typename Pair>
class CameraModelTest : public ::testing::Test {
 protected:
  using Model = typename Pair::Model;
  using T = typename Pair::Scalar;
  using Vec2 = Eigen::Matrix<T, 2, 1>;
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  static constexpr int kN = Model::kNumParams;

  void SetUp() override {
    calibration_ = CalibrationFor<Model>();
    for (const double p : calibration_.params) params_.push_back(static_cast<T>(p));
  }

  // Random points whose projection (in double) lies inside the image, at depths 0.3-20 m.
  std::vector<Vec3> RandomPointsInImage(int count, unsigned seed) const {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::uniform_real_distribution<double> depth(0.3, 20.0);
    std::vector<Vec3> points;
    while (static_cast<int>(points.size()) < count) {
      // Directions up to ~70 degrees (pinhole/radtan) or ~85 degrees (fisheye) off the axis.
      const double spread = std::is_same_v<Model, KannalaBrandtModel> ? 11.0 : 2.8;
      const double y = spread * unit(rng);  // y first, as gcc drew them (testing/random.h)
      Eigen::Vector3d point(spread * unit(rng), y, 1.0);
      point *= depth(rng) / point.norm();
      Eigen::Vector2d pixel;
      if (!Model::Project(calibration_.params.data(), point, &pixel)) continue;
      if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() > calibration_.width - 1 ||
          pixel.y() > calibration_.height - 1) {
        continue;
      }
      points.push_back(point.cast<T>());
    }
    return points;
  }

  static double Tolerance() { return std::is_same_v<T, float> ? 1e-4 : 1e-6; }
  TestCalibration calibration_;
  std::vector<T> params_;
};

using ModelTypes =
    ::testing::Types<ModelAndScalar<PinholeModel, double>, ModelAndScalar<PinholeModel, float>,
                     ModelAndScalar<RadTanModel, double>, ModelAndScalar<RadTanModel, float>,
                     ModelAndScalar<KannalaBrandtModel, double>,
                     ModelAndScalar<KannalaBrandtModel, float>>;
TYPED_TEST_SUITE(CameraModelTest, ModelTypes);

TYPED_TEST(CameraModelTest, UnprojectOfProjectIsTheDirection) {
  using Model = typename TestFixture::Model;
  using T = typename TestFixture::T;
  const auto points = this->RandomPointsInImage(2000, 7);
  int converged = 0;
  double max_error = 0;
  for (const auto& point : points) {
    typename TestFixture::Vec2 pixel;
    ASSERT_TRUE(Model::Project(this->params_.data(), point, &pixel));
    typename TestFixture::Vec3 ray;
    converged += Model::Unproject(this->params_.data(), pixel, &ray) ? 1 : 0;
    if (!std::is_same_v<Model, KannalaBrandtModel>) {
      EXPECT_EQ(ray.z(), T(1));
    } else {
      EXPECT_NEAR(ray.norm(), 1.0, 1e-5);
    }
    const double angle_error =
        (ray.normalized() - point.normalized()).template cast<double>().norm();
    max_error = std::max(max_error, angle_error);
  }
  EXPECT_EQ(converged, static_cast<int>(points.size()));
  // Direction error in radians: ~1e-12 in double, ~1e-6 in float.
  EXPECT_LT(max_error, (std::is_same_v<T, float> ? 2e-5 : 1e-10));
}

TYPED_TEST(CameraModelTest, ProjectOfUnprojectIsThePixel) {
  using Model = typename TestFixture::Model;
  using T = typename TestFixture::T;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, this->calibration_.width - 1.0);
  std::uniform_real_distribution<double> v(0.0, this->calibration_.height - 1.0);
  double max_error_px = 0;
  for (int i = 0; i < 2000; ++i) {
    const T v_drawn = static_cast<T>(v(rng));  // v first, as gcc drew them
    const typename TestFixture::Vec2 pixel(static_cast<T>(u(rng)), v_drawn);
    typename TestFixture::Vec3 ray;
    Model::Unproject(this->params_.data(), pixel, &ray);
    // The fisheye image corners see rays beyond 90 degrees, which Project does not support.
    if (std::is_same_v<Model, KannalaBrandtModel> && ray.z() < T(0.05)) continue;
    typename TestFixture::Vec2 reprojected;
    ASSERT_TRUE(Model::Project(this->params_.data(), ray, &reprojected));
    max_error_px = std::max(max_error_px, (reprojected - pixel).template cast<double>().norm());
  }
  EXPECT_LT(max_error_px, (std::is_same_v<T, float> ? 2e-3 : 1e-8));
}

// Analytic Jacobians in T against central differences of the model evaluated in double (a
// float difference quotient would be noisier than the float Jacobian it checks).
TYPED_TEST(CameraModelTest, PointJacobianMatchesCentralDifferences) {
  using Model = typename TestFixture::Model;
  using T = typename TestFixture::T;
  auto points = this->RandomPointsInImage(200, 3);
  points.push_back(typename TestFixture::Vec3(0, 0, 2));  // on the optical axis
  const double* params = this->calibration_.params.data();
  for (const auto& point_t : points) {
    typename TestFixture::Vec2 pixel;
    Eigen::Matrix<T, 2, 3> analytic;
    ASSERT_TRUE(Model::Project(this->params_.data(), point_t, &pixel, &analytic));
    const Eigen::Vector3d point = point_t.template cast<double>();
    for (int j = 0; j < 3; ++j) {
      const double h = 1e-5 * std::max(1.0, std::abs(point(j)));
      Eigen::Vector3d plus = point;
      Eigen::Vector3d minus = point;
      plus(j) += h;
      minus(j) -= h;
      Eigen::Vector2d pixel_plus, pixel_minus;
      ASSERT_TRUE(Model::Project(params, plus, &pixel_plus));
      ASSERT_TRUE(Model::Project(params, minus, &pixel_minus));
      const Eigen::Vector2d numeric = (pixel_plus - pixel_minus) / (2 * h);
      const Eigen::Vector2d column = analytic.col(j).template cast<double>();
      EXPECT_LT((numeric - column).norm(), this->Tolerance() * std::max(1.0, numeric.norm()))
          << "column " << j << " at " << point.transpose() << ": analytic " << column.transpose()
          << " numeric " << numeric.transpose();
    }
  }
}

TYPED_TEST(CameraModelTest, ParamJacobianMatchesCentralDifferences) {
  using Model = typename TestFixture::Model;
  using T = typename TestFixture::T;
  constexpr int kN = TestFixture::kN;
  for (const auto& point_t : this->RandomPointsInImage(100, 5)) {
    typename TestFixture::Vec2 pixel;
    Eigen::Matrix<T, 2, kN> analytic;
    ASSERT_TRUE(Model::Project(this->params_.data(), point_t, &pixel, nullptr, &analytic));
    const Eigen::Vector3d point = point_t.template cast<double>();
    for (int j = 0; j < kN; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(this->calibration_.params[j]));
      std::vector<double> plus = this->calibration_.params;
      std::vector<double> minus = this->calibration_.params;
      plus[j] += h;
      minus[j] -= h;
      Eigen::Vector2d pixel_plus, pixel_minus;
      ASSERT_TRUE(Model::Project(plus.data(), point, &pixel_plus));
      ASSERT_TRUE(Model::Project(minus.data(), point, &pixel_minus));
      const Eigen::Vector2d numeric = (pixel_plus - pixel_minus) / (2 * h);
      const Eigen::Vector2d column = analytic.col(j).template cast<double>();
      EXPECT_LT((numeric - column).norm(), this->Tolerance() * std::max(1.0, numeric.norm()))
          << "param " << j << ": analytic " << column.transpose() << " numeric "
          << numeric.transpose();
    }
  }
}

TYPED_TEST(CameraModelTest, PointsBehindAreNotProjected) {
  using Model = typename TestFixture::Model;
  typename TestFixture::Vec2 pixel(-7, -7);
  EXPECT_FALSE(
      Model::Project(this->params_.data(), typename TestFixture::Vec3(0.1, 0.2, -1), &pixel));
  EXPECT_FALSE(
      Model::Project(this->params_.data(), typename TestFixture::Vec3(0.1, 0.2, 0), &pixel));
  EXPECT_EQ(pixel.x(), -7);  // untouched
}

}  // namespace
}  // namespace vloc
