#pragma once

// Rigid3d: a rigid transform in SE(3), named by the frames it maps between:
//   point_in_cam = cam_from_world * point_in_world,
//   cam_from_world = cam_from_rig * rig_from_world   (composition reads right to left).
// Tangent vectors are ordered [rho (translation part); phi (rotation vector)], as in Sophus and
// Barfoot, "State Estimation for Robotics", eq. 7.80.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vloc {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix3x4d = Eigen::Matrix<double, 3, 4>;

struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // kept unit-norm
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  Rigid3d(const Eigen::Quaterniond& rotation_in, const Eigen::Vector3d& translation_in)
      : rotation(rotation_in.normalized()), translation(translation_in) {}

  static Rigid3d Identity() { return {}; }
  // From [R | t]; R is projected onto SO(3) through the quaternion.
  static Rigid3d FromMatrix(const Matrix3x4d& matrix);

  Matrix3x4d ToMatrix() const;
  Eigen::Matrix4d ToMatrix4() const;

  Rigid3d Inverse() const {
    const Eigen::Quaterniond inverse_rotation = rotation.conjugate();
    return {inverse_rotation, -(inverse_rotation * translation)};
  }

  // Exponential and logarithm maps between se(3) and SE(3).
  static Rigid3d Exp(const Vector6d& tangent);
  Vector6d Log() const;

  // Rotation angle in radians, in [0, pi].
  double RotationAngle() const;
};

inline Eigen::Vector3d operator*(const Rigid3d& b_from_a, const Eigen::Vector3d& point_in_a) {
  return b_from_a.rotation * point_in_a + b_from_a.translation;
}

inline Rigid3d operator*(const Rigid3d& c_from_b, const Rigid3d& b_from_a) {
  return {c_from_b.rotation * b_from_a.rotation, c_from_b * b_from_a.translation};
}

inline Rigid3d Inverse(const Rigid3d& b_from_a) { return b_from_a.Inverse(); }

// Pose between a (t = 0) and b (t = 1): rotation by slerp, translation linear. t outside [0, 1]
// extrapolates. This is the interpolation of trajectories between timestamps.
Rigid3d Interpolate(const Rigid3d& a, const Rigid3d& b, double t);

// SO(3) helpers shared by SE(3) and Sim(3).
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);
Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& rotation_vector);
Eigen::Vector3d LogSO3(const Eigen::Quaterniond& rotation);
// Left Jacobian of SO(3) and its inverse (Barfoot eq. 7.77 and 7.79).
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& rotation_vector);
Eigen::Matrix3d InverseLeftJacobianSO3(const Eigen::Vector3d& rotation_vector);

}  // namespace vloc
