#include "vloc/optim/pose_parameters.h"

#include <Eigen/Core>

namespace vloc::optim {

PoseBlock ToPoseBlock(const Rigid3d& pose) {
  const Eigen::Quaterniond q = pose.rotation.normalized();
  return {
      q.x(), q.y(), q.z(), q.w(), pose.translation.x(), pose.translation.y(), pose.translation.z()};
}

Rigid3d FromPoseBlock(const double* block) {
  return {Eigen::Quaterniond(block[3], block[0], block[1], block[2]),
          Eigen::Vector3d(block[4], block[5], block[6])};
}

bool Se3LeftManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Vector6d tangent = Eigen::Map<const Vector6d>(delta);
  const PoseBlock updated = ToPoseBlock(Rigid3d::Exp(tangent) * FromPoseBlock(x));
  std::copy(updated.begin(), updated.end(), x_plus_delta);
  return true;
}

bool Se3LeftManifold::PlusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, kPoseSize, 6, Eigen::RowMajor>> j(jacobian);
  j.setZero();
  j.topRows<6>().setIdentity();
  return true;
}

bool Se3LeftManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Rigid3d difference = FromPoseBlock(y) * FromPoseBlock(x).Inverse();
  Eigen::Map<Vector6d> tangent(y_minus_x);
  tangent = difference.Log();
  return true;
}

bool Se3LeftManifold::MinusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, kPoseSize, Eigen::RowMajor>> j(jacobian);
  j.setZero();
  j.leftCols<6>().setIdentity();
  return true;
}

}  // namespace vloc::optim
