#include "vloc/geometry/sim3d.h"

#include <cmath>

#include "vloc/util/check.h"

namespace vloc {
namespace {

// Below this rotation angle W's B and C use their Taylor series in theta (to theta^2).
constexpr double kSmallAngle = 1e-4;

// I_n(sigma) = integral_0^1 u^n exp(sigma u) du, accurate for every sigma.
double PowerExpIntegral(int n, double sigma) {
  if (std::abs(sigma) <= 1.0) {
    // sum_k sigma^k / (k! (n + k + 1)); 25 terms leave < 1 / 25! of the first.
    double term = 1.0;  // sigma^k / k!
    double sum = 0.0;
    for (int k = 0; k < 25; ++k) {
      sum += term / (n + k + 1);
      term *= sigma / (k + 1);
    }
    return sum;
  }
  // Integration by parts: I_n = (e^sigma - n I_{n-1}) / sigma, I_0 = (e^sigma - 1) / sigma.
  // Stable for |sigma| > 1 and the small n used here (error grows by n / |sigma| per step).
  double value = std::expm1(sigma) / sigma;
  for (int k = 1; k <= n; ++k) value = (std::exp(sigma) - k * value) / sigma;
  return value;
}

}  // namespace

Sim3d Sim3d::FromMatrix(const Matrix3x4d& matrix) {
  const Eigen::Matrix3d scaled_rotation = matrix.leftCols<3>();
  const double det = scaled_rotation.determinant();
  VLOC_CHECK_GT(det, 0.0) << "Sim3d::FromMatrix needs a positive determinant";
  const double scale = std::cbrt(det);
  const Eigen::Matrix3d rotation_matrix = scaled_rotation / scale;
  return {scale, Eigen::Quaterniond(rotation_matrix), matrix.col(3)};
}

Matrix3x4d Sim3d::ToMatrix() const {
  Matrix3x4d matrix;
  matrix.leftCols<3>() = scale * rotation.toRotationMatrix();
  matrix.col(3) = translation;
  return matrix;
}

Eigen::Matrix4d Sim3d::ToMatrix4() const {
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
  matrix.topRows<3>() = ToMatrix();
  return matrix;
}

Sim3d Sim3d::Inverse() const {
  VLOC_CHECK_GT(scale, 0.0) << "Sim3d::Inverse of a non-positive scale";
  const Eigen::Quaterniond inverse_rotation = rotation.conjugate();
  const double inverse_scale = 1.0 / scale;
  return {inverse_scale, inverse_rotation, -inverse_scale * (inverse_rotation * translation)};
}

Eigen::Matrix3d Sim3dTranslationJacobian(const Eigen::Vector3d& rotation_vector, double log_scale) {
  const double sigma = log_scale;
  const double theta = rotation_vector.norm();
  const Eigen::Matrix3d phi_hat = Skew(rotation_vector);
  const double a = PowerExpIntegral(0, sigma);
  double b = 0.0;
  double c = 0.0;
  if (theta < kSmallAngle) {
    // sin(theta u) / theta = u - theta^2 u^3 / 6, (1 - cos(theta u)) / theta^2 = u^2/2 - theta^2
    // u^4/24.
    const double theta2 = theta * theta;
    b = PowerExpIntegral(1, sigma) - theta2 / 6.0 * PowerExpIntegral(3, sigma);
    c = 0.5 * PowerExpIntegral(2, sigma) - theta2 / 24.0 * PowerExpIntegral(4, sigma);
  } else {
    // (e^z - 1) / z with z = sigma + i theta; e^sigma cos(theta) - 1 written without cancellation.
    const double exp_sigma = std::exp(sigma);
    const double sin_half = std::sin(0.5 * theta);
    const double re_num = std::expm1(sigma) - 2.0 * exp_sigma * sin_half * sin_half;
    const double im_num = exp_sigma * std::sin(theta);
    const double denom = sigma * sigma + theta * theta;
    const double re = (re_num * sigma + im_num * theta) / denom;  // integral e^{sigma u} cos
    const double im = (im_num * sigma - re_num * theta) / denom;  // integral e^{sigma u} sin
    b = im / theta;
    c = (a - re) / (theta * theta);
  }
  return a * Eigen::Matrix3d::Identity() + b * phi_hat + c * phi_hat * phi_hat;
}

Sim3d Sim3d::Exp(const Vector7d& tangent) {
  const Eigen::Vector3d rho = tangent.head<3>();
  const Eigen::Vector3d phi = tangent.segment<3>(3);
  const double sigma = tangent(6);
  return {std::exp(sigma), ExpSO3(phi), Sim3dTranslationJacobian(phi, sigma) * rho};
}

Vector7d Sim3d::Log() const {
  VLOC_CHECK_GT(scale, 0.0) << "Sim3d::Log of a non-positive scale";
  const Eigen::Vector3d phi = LogSO3(rotation);
  const double sigma = std::log(scale);
  // W is invertible for theta in [0, pi]: its eigenvalues are (e^z - 1) / z, z = sigma + i k theta,
  // k in {-1, 0, 1}, which vanish only at sigma = 0, theta = 2 pi m, m != 0.
  Vector7d tangent;
  tangent.head<3>() = Sim3dTranslationJacobian(phi, sigma).partialPivLu().solve(translation);
  tangent.segment<3>(3) = phi;
  tangent(6) = sigma;
  return tangent;
}

Rigid3d TransformPose(const Sim3d& new_from_old, const Rigid3d& old_from_cam) {
  return {new_from_old.rotation * old_from_cam.rotation, new_from_old * old_from_cam.translation};
}

Sim3d Interpolate(const Sim3d& a, const Sim3d& b, double t) {
  VLOC_CHECK(a.scale > 0.0 && b.scale > 0.0) << "Interpolate needs positive scales";
  const Rigid3d rigid = Interpolate(a.ToRigid3d(), b.ToRigid3d(), t);
  const double scale = std::exp((1.0 - t) * std::log(a.scale) + t * std::log(b.scale));
  return {scale, rigid.rotation, rigid.translation};
}

}  // namespace vloc
