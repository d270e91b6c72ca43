#pragma once

// Sim3d: a similarity transform in Sim(3), named by the frames it maps between:
//   point_in_b = b_from_a * point_in_a = scale * R * point_in_a + translation,
//   c_from_a = c_from_b * b_from_a   (composition reads right to left).
// Used for aligning a trajectory or map whose scale is unknown (monocular) to a reference frame.
//
// Tangent vectors (Lie algebra sim(3)) are 7-vectors [rho; phi; sigma]: rho the translation part,
// phi the rotation vector, sigma = log(scale). This extends Rigid3d's [rho; phi] ordering by one
// row. The exponential map is (Strasdat, "Local Accuracy and Global Consistency for Efficient
// Visual SLAM", PhD thesis 2012, sec. 2.4.4; Eade, "Lie Groups for Computer Vision", sec. 6):
//   R = exp(phi^),  scale = exp(sigma),  translation = W(phi, sigma) * rho,
//   W = integral_0^1 exp(sigma u) exp(u phi^) du = A I + B phi^ + C phi^2,
// with theta = |phi|, A = (e^sigma - 1) / sigma, B = Im((e^z - 1) / z) / theta,
// C = (A - Re((e^z - 1) / z)) / theta^2, z = sigma + i theta (limits taken for sigma, theta -> 0).
// With sigma = 0, W is SO(3)'s left Jacobian and Exp/Log reduce to Rigid3d's.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vloc/geometry/rigid3d.h"

namespace vloc {

using Vector7d = Eigen::Matrix<double, 7, 1>;

struct Sim3d {
  double scale = 1.0;                                            // > 0
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // kept unit-norm
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Sim3d() = default;
  Sim3d(double scale_in, const Eigen::Quaterniond& rotation_in,
        const Eigen::Vector3d& translation_in)
      : scale(scale_in), rotation(rotation_in.normalized()), translation(translation_in) {}
  // The rigid transform as a similarity with scale 1.
  explicit Sim3d(const Rigid3d& b_from_a)
      : scale(1.0), rotation(b_from_a.rotation), translation(b_from_a.translation) {}

  static Sim3d Identity() { return {}; }
  // From [s R | t]; s is the cube root of det, R is projected onto SO(3) through the quaternion.
  // Precondition: det(left 3x3) > 0.
  static Sim3d FromMatrix(const Matrix3x4d& matrix);

  Matrix3x4d ToMatrix() const;  // [s R | t]
  Eigen::Matrix4d ToMatrix4() const;
  // Drops the scale: the rotation and translation as a rigid transform.
  Rigid3d ToRigid3d() const { return {rotation, translation}; }

  // Precondition: scale > 0.
  Sim3d Inverse() const;

  // Exponential and logarithm maps between sim(3) and Sim(3), see the header comment.
  static Sim3d Exp(const Vector7d& tangent);
  Vector7d Log() const;
};

inline Eigen::Vector3d operator*(const Sim3d& b_from_a, const Eigen::Vector3d& point_in_a) {
  return b_from_a.scale * (b_from_a.rotation * point_in_a) + b_from_a.translation;
}

inline Sim3d operator*(const Sim3d& c_from_b, const Sim3d& b_from_a) {
  return {c_from_b.scale * b_from_a.scale, c_from_b.rotation * b_from_a.rotation,
          c_from_b * b_from_a.translation};
}

inline Sim3d Inverse(const Sim3d& b_from_a) { return b_from_a.Inverse(); }

// Moves a camera pose by a similarity: given new_from_old and old_from_cam (a world_from_cam pose
// in the old frame), returns new_from_cam with the scale taken out of the camera frame, i.e.
// rotation R * R_cam and translation (camera centre) new_from_old * t_cam. This is how an aligned
// trajectory is obtained from an estimated one (eval's ATE).
Rigid3d TransformPose(const Sim3d& new_from_old, const Rigid3d& old_from_cam);

// Similarity between a (t = 0) and b (t = 1): rotation by slerp, translation linear, scale
// geometric (log-linear). t outside [0, 1] extrapolates. Matches Rigid3d's Interpolate for scale 1.
Sim3d Interpolate(const Sim3d& a, const Sim3d& b, double t);

// Sim(3)'s W(phi, sigma) matrix of the header comment (translation part of Exp).
Eigen::Matrix3d Sim3dTranslationJacobian(const Eigen::Vector3d& rotation_vector, double log_scale);

}  // namespace vloc
