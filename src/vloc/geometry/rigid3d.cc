#include "vloc/geometry/rigid3d.h"

#include <algorithm>
#include <cmath>

namespace vloc {
namespace {
constexpr double kSmallAngle = 1e-8;
}  // namespace

Rigid3d Rigid3d::FromMatrix(const Matrix3x4d& matrix) {
  const Eigen::Matrix3d rotation_matrix = matrix.leftCols<3>();
  return {Eigen::Quaterniond(rotation_matrix), matrix.col(3)};
}

Matrix3x4d Rigid3d::ToMatrix() const {
  Matrix3x4d matrix;
  matrix.leftCols<3>() = rotation.toRotationMatrix();
  matrix.col(3) = translation;
  return matrix;
}

Eigen::Matrix4d Rigid3d::ToMatrix4() const {
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
  matrix.topRows<3>() = ToMatrix();
  return matrix;
}

double Rigid3d::RotationAngle() const {
  const double w = std::min(1.0, std::abs(rotation.w()));
  return 2.0 * std::atan2(rotation.vec().norm(), w);
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& rotation_vector) {
  const double angle = rotation_vector.norm();
  if (angle < kSmallAngle) {
    // First-order expansion: q = [1, phi/2], normalised.
    return Eigen::Quaterniond(1.0, 0.5 * rotation_vector.x(), 0.5 * rotation_vector.y(),
                              0.5 * rotation_vector.z())
        .normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation_vector / angle));
}

Eigen::Vector3d LogSO3(const Eigen::Quaterniond& rotation) {
  Eigen::Quaterniond q = rotation.normalized();
  if (q.w() < 0) q.coeffs() *= -1.0;  // the shorter way round, angle in [0, pi]
  const double sin_half = q.vec().norm();
  if (sin_half < kSmallAngle) return 2.0 * q.vec() / q.w();
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return angle * q.vec() / sin_half;
}

Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d phi_hat = Skew(phi);
  if (angle < 1e-5) return Eigen::Matrix3d::Identity() + 0.5 * phi_hat + phi_hat * phi_hat / 6.0;
  const double a2 = angle * angle;
  // 1 - cos(angle) = 2 sin^2(angle / 2) without cancellation: at angle 1e-5 the former loses
  // 6 digits (2e-12 error in Exp's translation, found by the matrix-exponential test).
  const double sin_half = std::sin(0.5 * angle);
  return Eigen::Matrix3d::Identity() + 2.0 * sin_half * sin_half / a2 * phi_hat +
         (angle - std::sin(angle)) / (a2 * angle) * phi_hat * phi_hat;
}

Eigen::Matrix3d InverseLeftJacobianSO3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d phi_hat = Skew(phi);
  if (angle < 1e-5) return Eigen::Matrix3d::Identity() - 0.5 * phi_hat + phi_hat * phi_hat / 12.0;
  const double half = 0.5 * angle;
  const double cot_term = (1.0 - half * std::cos(half) / std::sin(half)) / (angle * angle);
  return Eigen::Matrix3d::Identity() - 0.5 * phi_hat + cot_term * phi_hat * phi_hat;
}

Rigid3d Rigid3d::Exp(const Vector6d& tangent) {
  const Eigen::Vector3d rho = tangent.head<3>();
  const Eigen::Vector3d phi = tangent.tail<3>();
  return {ExpSO3(phi), LeftJacobianSO3(phi) * rho};
}

Vector6d Rigid3d::Log() const {
  const Eigen::Vector3d phi = LogSO3(rotation);
  Vector6d tangent;
  tangent.head<3>() = InverseLeftJacobianSO3(phi) * translation;
  tangent.tail<3>() = phi;
  return tangent;
}

Rigid3d Interpolate(const Rigid3d& a, const Rigid3d& b, double t) {
  Eigen::Quaterniond qb = b.rotation;
  if (a.rotation.dot(qb) < 0) qb.coeffs() *= -1.0;
  const Eigen::Quaterniond delta = a.rotation.conjugate() * qb;
  const Eigen::Quaterniond rotation = a.rotation * ExpSO3(t * LogSO3(delta));
  return {rotation, (1.0 - t) * a.translation + t * b.translation};
}

}  // namespace vloc
