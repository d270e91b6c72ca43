#include "vloc/geometry/umeyama.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "vloc/testing/random.h"

namespace vloc {
namespace {

Eigen::Quaterniond RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return testing::DrawQuaternion(normal, rng).normalized();
}

Sim3d RandomSim(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> log_scale(std::log(0.05), std::log(20.0));
  return {std::exp(log_scale(rng)), RandomRotation(rng),
          testing::DrawVector<3>(normal, rng) * 10.0};
}

std::vector<Eigen::Vector3d> RandomPoints(std::mt19937& rng, int count, double spread) {
  std::normal_distribution<double> normal(0.0, spread);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) points.push_back(testing::DrawVector<3>(normal, rng));
  return points;
}

std::vector<Eigen::Vector3d> Transform(const Sim3d& dst_from_src,
                                       const std::vector<Eigen::Vector3d>& src) {
  std::vector<Eigen::Vector3d> dst;
  for (const Eigen::Vector3d& point : src) dst.push_back(dst_from_src * point);
  return dst;
}

double Cost(const Sim3d& dst_from_src, const std::vector<Eigen::Vector3d>& src,
            const std::vector<Eigen::Vector3d>& dst) {
  double cost = 0.0;
  for (size_t i = 0; i < src.size(); ++i) cost += (dst[i] - dst_from_src * src[i]).squaredNorm();
  return cost;
}

void ExpectSimNear(const Sim3d& actual, const Sim3d& expected, double tolerance) {
  EXPECT_NEAR(actual.scale, expected.scale, tolerance * expected.scale);
  EXPECT_LT(actual.rotation.angularDistance(expected.rotation), tolerance);
  EXPECT_LT((actual.translation - expected.translation).norm(),
            tolerance * (1.0 + expected.translation.norm()));
}

// Horn's closed form (JOSA A 4(4), 1987): the rotation is the eigenvector of the largest eigenvalue
// of a symmetric 4x4 matrix built from M = sum src_c dst_c^T. An independent route to the same
// optimum, used as the reference on noisy data.
Sim3d HornReference(const std::vector<Eigen::Vector3d>& src,
                    const std::vector<Eigen::Vector3d>& dst, bool estimate_scale) {
  Eigen::Vector3d mean_src = Eigen::Vector3d::Zero(), mean_dst = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < src.size(); ++i) {
    mean_src += src[i] / src.size();
    mean_dst += dst[i] / dst.size();
  }
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  double src_norm2 = 0.0;
  for (size_t i = 0; i < src.size(); ++i) {
    m += (src[i] - mean_src) * (dst[i] - mean_dst).transpose();
    src_norm2 += (src[i] - mean_src).squaredNorm();
  }
  Eigen::Matrix4d n;
  n << m(0, 0) + m(1, 1) + m(2, 2), m(1, 2) - m(2, 1), m(2, 0) - m(0, 2), m(0, 1) - m(1, 0),
      m(1, 2) - m(2, 1), m(0, 0) - m(1, 1) - m(2, 2), m(0, 1) + m(1, 0), m(2, 0) + m(0, 2),
      m(2, 0) - m(0, 2), m(0, 1) + m(1, 0), -m(0, 0) + m(1, 1) - m(2, 2), m(1, 2) + m(2, 1),
      m(0, 1) - m(1, 0), m(2, 0) + m(0, 2), m(1, 2) + m(2, 1), -m(0, 0) - m(1, 1) + m(2, 2);
  // Shifted by its Frobenius norm, n is positive semi-definite and its largest eigenpair is the
  // largest singular pair (a fixed-size SVD, as an eigen-solver would be).
  const double shift = n.norm();
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(n + shift * Eigen::Matrix4d::Identity(),
                                              Eigen::ComputeFullU);
  const Eigen::Vector4d q = svd.matrixU().col(0);
  const Eigen::Quaterniond rotation(q(0), q(1), q(2), q(3));
  // Asymmetric scale (Horn sec. 2.D): sum dst_c . R src_c / sum |src_c|^2, where the numerator is
  // the largest eigenvalue q^T n q.
  const double scale = estimate_scale ? (svd.singularValues()(0) - shift) / src_norm2 : 1.0;
  return {scale, rotation, mean_dst - scale * (rotation * mean_src)};
}

TEST(Umeyama, RecoversRandomSimilarityFromNoiselessPoints) {
  std::mt19937 rng(101);
  std::uniform_int_distribution<int> count(3, 40);
  for (int i = 0; i < 500; ++i) {
    const Sim3d dst_from_src = RandomSim(rng);
    const std::vector<Eigen::Vector3d> src = RandomPoints(rng, count(rng), 5.0);
    const std::optional<Sim3d> estimate =
        EstimateSim3dUmeyama(src, Transform(dst_from_src, src), /*estimate_scale=*/true);
    ASSERT_TRUE(estimate.has_value());
    ExpectSimNear(*estimate, dst_from_src, 1e-9);
  }
}

TEST(Umeyama, RecoversRigidTransformWithoutScale) {
  std::mt19937 rng(103);
  for (int i = 0; i < 500; ++i) {
    Sim3d dst_from_src = RandomSim(rng);
    dst_from_src.scale = 1.0;
    const std::vector<Eigen::Vector3d> src = RandomPoints(rng, 3 + i % 20, 5.0);
    const std::optional<Sim3d> estimate =
        EstimateSim3dUmeyama(src, Transform(dst_from_src, src), /*estimate_scale=*/false);
    ASSERT_TRUE(estimate.has_value());
    EXPECT_EQ(estimate->scale, 1.0);
    ExpectSimNear(*estimate, dst_from_src, 1e-9);
  }
}

TEST(Umeyama, FixedScaleOnScaledDataKeepsRotationAndCentroids) {
  std::mt19937 rng(107);
  for (int i = 0; i < 300; ++i) {
    const Sim3d dst_from_src = RandomSim(rng);
    const std::vector<Eigen::Vector3d> src = RandomPoints(rng, 10, 5.0);
    const std::vector<Eigen::Vector3d> dst = Transform(dst_from_src, src);
    const std::optional<Sim3d> estimate = EstimateSim3dUmeyama(src, dst, false);
    ASSERT_TRUE(estimate.has_value());
    EXPECT_EQ(estimate->scale, 1.0);
    // The rotation of a noiseless similarity does not depend on its scale, and eq. 41 maps the
    // src centroid onto the dst centroid.
    EXPECT_LT(estimate->rotation.angularDistance(dst_from_src.rotation), 1e-9);
    Eigen::Vector3d mean_src = Eigen::Vector3d::Zero(), mean_dst = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < src.size(); ++k) {
      mean_src += src[k] / 10.0;
      mean_dst += dst[k] / 10.0;
    }
    EXPECT_LT((*estimate * mean_src - mean_dst).norm(), 1e-9 * (1.0 + mean_dst.norm()));
  }
}

TEST(Umeyama, CoplanarPointsNeedTheSignFix) {
  // Coplanar points give a rank-2 covariance whose third singular vectors have arbitrary signs:
  // without S = diag(1, 1, -1) half of these would come out as reflections.
  std::mt19937 rng(109);
  std::normal_distribution<double> normal(0.0, 3.0);
  for (int i = 0; i < 500; ++i) {
    const Sim3d dst_from_src = RandomSim(rng);
    const Sim3d plane_from_local{1.0, RandomRotation(rng), Eigen::Vector3d(normal(rng), 0, 0)};
    std::vector<Eigen::Vector3d> src;
    for (int k = 0; k < 3 + i % 8; ++k) {
      const Eigen::Vector2d in_plane = testing::DrawVector<2>(normal, rng);
      src.push_back(plane_from_local * Eigen::Vector3d(in_plane.x(), in_plane.y(), 0.0));
    }
    const std::optional<Sim3d> estimate =
        EstimateSim3dUmeyama(src, Transform(dst_from_src, src), true);
    ASSERT_TRUE(estimate.has_value());
    ExpectSimNear(*estimate, dst_from_src, 1e-8);
  }
}

TEST(Umeyama, ReflectedDataGivesTheBestProperRotation) {
  std::mt19937 rng(113);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Matrix3d mirror = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
  for (int i = 0; i < 200; ++i) {
    const std::vector<Eigen::Vector3d> src = RandomPoints(rng, 12, 4.0);
    const Sim3d dst_from_mirrored = RandomSim(rng);
    std::vector<Eigen::Vector3d> dst;
    for (const Eigen::Vector3d& point : src) dst.push_back(dst_from_mirrored * (mirror * point));
    for (bool estimate_scale : {true, false}) {
      const std::optional<Sim3d> estimate = EstimateSim3dUmeyama(src, dst, estimate_scale);
      ASSERT_TRUE(estimate.has_value());
      const Sim3d horn = HornReference(src, dst, estimate_scale);
      EXPECT_NEAR(Cost(*estimate, src, dst), Cost(horn, src, dst), 1e-9 * Cost(horn, src, dst));
      ExpectSimNear(*estimate, horn, 1e-7);
    }
  }
}

TEST(Umeyama, MatchesIndependentClosedFormOnNoisyData) {
  std::mt19937 rng(127);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int i = 0; i < 300; ++i) {
    const Sim3d dst_from_src = RandomSim(rng);
    const std::vector<Eigen::Vector3d> src = RandomPoints(rng, 5 + i % 30, 5.0);
    std::vector<Eigen::Vector3d> dst = Transform(dst_from_src, src);
    for (Eigen::Vector3d& point : dst) point += testing::DrawVector<3>(noise, rng);
    for (bool estimate_scale : {true, false}) {
      const std::optional<Sim3d> estimate = EstimateSim3dUmeyama(src, dst, estimate_scale);
      ASSERT_TRUE(estimate.has_value());
      ExpectSimNear(*estimate, HornReference(src, dst, estimate_scale), 1e-8);
    }
  }
}

TEST(Umeyama, NoisyEstimateIsALocalMinimumOfTheCost) {
  std::mt19937 rng(131);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Sim3d dst_from_src = RandomSim(rng);
    const std::vector<Eigen::Vector3d> src = RandomPoints(rng, 20, 5.0);
    std::vector<Eigen::Vector3d> dst = Transform(dst_from_src, src);
    for (Eigen::Vector3d& point : dst) point += 0.5 * testing::DrawVector<3>(normal, rng);
    for (bool estimate_scale : {true, false}) {
      const std::optional<Sim3d> estimate = EstimateSim3dUmeyama(src, dst, estimate_scale);
      ASSERT_TRUE(estimate.has_value());
      const double cost = Cost(*estimate, src, dst);
      for (int k = 0; k < 10; ++k) {
        Vector7d delta;
        for (int j = 0; j < 7; ++j) delta(j) = 1e-4 * normal(rng);
        if (!estimate_scale) delta(6) = 0.0;
        EXPECT_GE(Cost(Sim3d::Exp(delta) * *estimate, src, dst), cost * (1.0 - 1e-12));
      }
    }
  }
}

TEST(Umeyama, DegenerateInputGivesNullopt) {
  std::mt19937 rng(137);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Sim3d dst_from_src = RandomSim(rng);
  const std::vector<Eigen::Vector3d> good = RandomPoints(rng, 10, 2.0);
  const std::vector<Eigen::Vector3d> good_dst = Transform(dst_from_src, good);
  for (bool estimate_scale : {true, false}) {
    EXPECT_TRUE(EstimateSim3dUmeyama(good, good_dst, estimate_scale).has_value());
    EXPECT_FALSE(EstimateSim3dUmeyama({}, {}, estimate_scale).has_value());
    const std::vector<Eigen::Vector3d> two(good.begin(), good.begin() + 2);
    EXPECT_FALSE(EstimateSim3dUmeyama(two, Transform(dst_from_src, two), estimate_scale));
    const std::vector<Eigen::Vector3d> shorter(good_dst.begin(), good_dst.end() - 1);
    EXPECT_FALSE(EstimateSim3dUmeyama(good, shorter, estimate_scale).has_value());

    const Eigen::Vector3d origin(1.0, 2.0, 3.0), direction(0.3, -0.5, 0.8);
    std::vector<Eigen::Vector3d> collinear, coincident;
    for (int k = 0; k < 10; ++k) {
      collinear.push_back(origin + normal(rng) * direction);
      coincident.push_back(origin);
    }
    EXPECT_FALSE(EstimateSim3dUmeyama(collinear, Transform(dst_from_src, collinear), estimate_scale)
                     .has_value());
    EXPECT_FALSE(
        EstimateSim3dUmeyama(coincident, Transform(dst_from_src, coincident), estimate_scale)
            .has_value());
    // Nearly collinear (1e-3 off the line) is still well-posed and accepted.
    std::vector<Eigen::Vector3d> nearly_collinear = collinear;
    for (Eigen::Vector3d& point : nearly_collinear) {
      point += 1e-3 * testing::DrawVector<3>(normal, rng);
    }
    const std::optional<Sim3d> nearly = EstimateSim3dUmeyama(
        nearly_collinear, Transform(dst_from_src, nearly_collinear), estimate_scale);
    ASSERT_TRUE(nearly.has_value());
    EXPECT_LT(nearly->rotation.angularDistance(dst_from_src.rotation), 1e-6);
    // Degenerate destination: well-spread src mapped onto a line or a single point.
    EXPECT_FALSE(EstimateSim3dUmeyama(good, collinear, estimate_scale).has_value());
    EXPECT_FALSE(EstimateSim3dUmeyama(good, coincident, estimate_scale).has_value());
  }
}

}  // namespace
}  // namespace vloc
