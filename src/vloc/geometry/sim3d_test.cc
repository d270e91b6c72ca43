#include "vloc/geometry/sim3d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "vloc/testing/random.h"

namespace vloc {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Quaterniond RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return testing::DrawQuaternion(normal, rng).normalized();
}

Sim3d RandomSim(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> log_scale(std::log(0.1), std::log(10.0));
  return {std::exp(log_scale(rng)), RandomRotation(rng), testing::DrawVector<3>(normal, rng) * 3.0};
}

// Rotation angle between two quaternions, sign-agnostic.
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

// The 4x4 matrix of the Lie algebra element [rho; phi; sigma]: [[sigma I + phi^, rho], [0, 0]].
Eigen::Matrix4d Generator(const Vector7d& tangent) {
  Eigen::Matrix4d g = Eigen::Matrix4d::Zero();
  g.topLeftCorner<3, 3>() = tangent(6) * Eigen::Matrix3d::Identity() + Skew(tangent.segment<3>(3));
  g.topRightCorner<3, 1>() = tangent.head<3>();
  return g;
}

TEST(Sim3d, InverseComposesToIdentity) {
  std::mt19937 rng(17);
  for (int i = 0; i < 500; ++i) {
    const Sim3d b_from_a = RandomSim(rng);
    for (const Sim3d& identity : {b_from_a.Inverse() * b_from_a, b_from_a * Inverse(b_from_a)}) {
      EXPECT_NEAR(identity.scale, 1.0, 1e-13);
      EXPECT_LT(identity.translation.norm(), 1e-12);
      EXPECT_LT(AngleBetween(identity.rotation, Eigen::Quaterniond::Identity()), 1e-7);
    }
  }
}

TEST(Sim3d, PointAndCompositionMatchMatrices) {
  std::mt19937 rng(19);
  std::normal_distribution<double> normal(0.0, 2.0);
  for (int i = 0; i < 500; ++i) {
    const Sim3d c_from_b = RandomSim(rng);
    const Sim3d b_from_a = RandomSim(rng);
    const Eigen::Vector3d point_in_a = testing::DrawVector<3>(normal, rng);
    const Eigen::Vector4d expected_in_b = b_from_a.ToMatrix4() * point_in_a.homogeneous();
    EXPECT_LT((b_from_a * point_in_a - expected_in_b.head<3>()).norm(), 1e-11);
    const Eigen::Matrix4d expected = c_from_b.ToMatrix4() * b_from_a.ToMatrix4();
    EXPECT_LT(((c_from_b * b_from_a).ToMatrix4() - expected).norm(), 1e-10);
    EXPECT_LT(((c_from_b * b_from_a) * point_in_a - c_from_b * (b_from_a * point_in_a)).norm(),
              1e-10);
  }
}

TEST(Sim3d, FromMatrixRoundTrip) {
  std::mt19937 rng(23);
  for (int i = 0; i < 500; ++i) {
    const Sim3d b_from_a = RandomSim(rng);
    const Sim3d back = Sim3d::FromMatrix(b_from_a.ToMatrix());
    EXPECT_NEAR(back.scale, b_from_a.scale, 1e-12 * b_from_a.scale);
    EXPECT_LT(AngleBetween(back.rotation, b_from_a.rotation), 1e-7);
    EXPECT_LT((back.translation - b_from_a.translation).norm(), 1e-12);
  }
}

TEST(Sim3d, FromRigidActsLikeRigid) {
  std::mt19937 rng(29);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond rotation = RandomRotation(rng);
    const Eigen::Vector2d shift = testing::DrawVector<2>(normal, rng);
    const Rigid3d b_from_a(rotation, Eigen::Vector3d(shift.x(), shift.y(), 1.0));
    const Sim3d sim(b_from_a);
    const Eigen::Vector3d point = testing::DrawVector<3>(normal, rng);
    EXPECT_EQ(sim.scale, 1.0);
    EXPECT_LT((sim * point - b_from_a * point).norm(), 1e-12);
    EXPECT_LT((sim.ToRigid3d().ToMatrix4() - b_from_a.ToMatrix4()).norm(), 1e-12);
  }
}

TEST(Sim3d, ExpLogRoundTrip) {
  std::mt19937 rng(31);
  for (int i = 0; i < 1000; ++i) {
    const Sim3d b_from_a = RandomSim(rng);
    const Sim3d back = Sim3d::Exp(b_from_a.Log());
    EXPECT_NEAR(back.scale, b_from_a.scale, 1e-12 * b_from_a.scale);
    EXPECT_LT(AngleBetween(back.rotation, b_from_a.rotation), 1e-7);
    EXPECT_LT((back.translation - b_from_a.translation).norm(), 1e-9);
  }
}

TEST(Sim3d, LogExpRoundTripOnTangents) {
  std::mt19937 rng(37);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> angle(0.0, kPi - 1e-3);
  // Tangent magnitudes from 1e-12 to 1, to cross every small-angle and small-sigma branch.
  std::uniform_real_distribution<double> log10_magnitude(-12.0, 0.0);
  for (int i = 0; i < 1000; ++i) {
    Vector7d tangent;
    tangent.head<3>() = testing::DrawVector<3>(normal, rng);
    const Eigen::Vector3d axis = testing::DrawVector<3>(normal, rng).normalized();
    const double theta = (i % 2 == 0) ? angle(rng) : std::pow(10.0, log10_magnitude(rng));
    tangent.segment<3>(3) = theta * axis;
    tangent(6) = (i % 3 == 0) ? std::pow(10.0, log10_magnitude(rng)) : 2.0 * normal(rng);
    const Vector7d back = Sim3d::Exp(tangent).Log();
    EXPECT_LT((back - tangent).norm(), 1e-9 * (1.0 + tangent.norm())) << tangent.transpose();
  }
}

TEST(Sim3d, ExpMatchesMatrixExponential) {
  std::mt19937 rng(41);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    Vector7d tangent;
    for (int k = 0; k < 7; ++k) tangent(k) = normal(rng);
    if (i % 4 == 1) tangent(6) = 1e-7 * normal(rng);  // near-zero log scale
    if (i % 4 == 2) tangent.segment<3>(3) *= 1e-6;    // near-zero rotation
    if (i % 4 == 3) tangent.tail<4>() *= 1e-9;        // both near zero
    const Eigen::Matrix4d expected = Generator(tangent).exp();
    EXPECT_LT((Sim3d::Exp(tangent).ToMatrix4() - expected).norm(), 1e-14 * expected.norm())
        << tangent.transpose();
  }
}

TEST(Sim3d, ExpIsContinuousAcrossSmallAngleBranch) {
  std::mt19937 rng(43);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d axis = testing::DrawVector<3>(normal, rng).normalized();
    const double sigma = (i % 2 == 0) ? normal(rng) : 1e-3 * normal(rng);
    for (double theta : {1e-4 * (1.0 - 1e-9), 1e-4 * (1.0 + 1e-9), 1e-10, 0.0}) {
      const Eigen::Matrix3d w = Sim3dTranslationJacobian(theta * axis, sigma);
      Vector7d tangent = Vector7d::Zero();
      tangent.segment<3>(3) = theta * axis;
      tangent(6) = sigma;
      tangent.head<3>() = Eigen::Vector3d::UnitX();
      const Eigen::Matrix4d expected = Generator(tangent).exp();
      EXPECT_LT((w.col(0) - expected.block<3, 1>(0, 3)).norm(), 1e-14 * w.norm())
          << theta << " " << sigma;
    }
  }
}

TEST(Sim3d, ReducesToRigidExpWithUnitScale) {
  std::mt19937 rng(47);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    Vector6d rigid_tangent;
    for (int k = 0; k < 6; ++k) rigid_tangent(k) = normal(rng);
    Vector7d tangent;
    tangent << rigid_tangent, 0.0;
    const Sim3d sim = Sim3d::Exp(tangent);
    const Rigid3d rigid = Rigid3d::Exp(rigid_tangent);
    EXPECT_EQ(sim.scale, 1.0);
    EXPECT_LT((sim.ToRigid3d().ToMatrix4() - rigid.ToMatrix4()).norm(), 1e-12);
  }
}

TEST(Sim3d, LogNearPi) {
  std::mt19937 rng(53);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d axis = testing::DrawVector<3>(normal, rng).normalized();
    const double theta = kPi - std::pow(10.0, -1.0 - 8.0 * (i % 10) / 10.0);
    const Sim3d b_from_a(std::exp(normal(rng)), Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis)),
                         testing::DrawVector<3>(normal, rng));
    const Vector7d tangent = b_from_a.Log();
    EXPECT_NEAR(tangent.segment<3>(3).norm(), theta, 1e-9);
    const Sim3d back = Sim3d::Exp(tangent);
    EXPECT_LT((back.ToMatrix4() - b_from_a.ToMatrix4()).norm(), 1e-8);
  }
}

TEST(Sim3d, InterpolateEndsAndMiddle) {
  std::mt19937 rng(59);
  for (int i = 0; i < 200; ++i) {
    const Sim3d a = RandomSim(rng);
    const Sim3d b = RandomSim(rng);
    EXPECT_LT((Interpolate(a, b, 0.0).ToMatrix4() - a.ToMatrix4()).norm(), 1e-9);
    EXPECT_LT((Interpolate(a, b, 1.0).ToMatrix4() - b.ToMatrix4()).norm(), 1e-9);
    const Sim3d middle = Interpolate(a, b, 0.5);
    EXPECT_NEAR(middle.scale, std::sqrt(a.scale * b.scale), 1e-12 * middle.scale);
    EXPECT_NEAR(AngleBetween(a.rotation, middle.rotation),
                AngleBetween(middle.rotation, b.rotation), 1e-9);
    EXPECT_LT((middle.translation - 0.5 * (a.translation + b.translation)).norm(), 1e-12);
  }
}

TEST(Sim3d, TransformPoseMovesCameraCentreAndKeepsRotationScaleFree) {
  std::mt19937 rng(61);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    const Sim3d new_from_old = RandomSim(rng);
    const Rigid3d old_from_cam{RandomRotation(rng), testing::DrawVector<3>(normal, rng)};
    const Rigid3d new_from_cam = TransformPose(new_from_old, old_from_cam);
    EXPECT_LT((new_from_cam.translation - new_from_old * old_from_cam.translation).norm(), 1e-12);
    // A point one unit ahead of the camera, mapped through either path, lies in the same
    // direction from the camera centre (the similarity scales distances, not directions).
    const Eigen::Vector3d ahead_in_cam(0.0, 0.0, 1.0);
    const Eigen::Vector3d via_sim = new_from_old * (old_from_cam * ahead_in_cam);
    const Eigen::Vector3d via_pose = new_from_cam * ahead_in_cam;
    const Eigen::Vector3d centre = new_from_cam.translation;
    EXPECT_LT(((via_sim - centre).normalized() - (via_pose - centre)).norm(), 1e-10);
    EXPECT_NEAR((via_sim - centre).norm(), new_from_old.scale, 1e-10 * new_from_old.scale);
  }
}

}  // namespace
}  // namespace vloc
