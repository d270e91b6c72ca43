#pragma once

// How optim hands a Rigid3d to Ceres: 7 doubles [qx, qy, qz, qw, tx, ty, tz] (Eigen's quaternion
// coefficient order, then the translation), updated on the left: T <- Exp(delta) * T with the
// 6-vector delta = [rho; phi] of geometry/rigid3d.h.
//
// The analytic cost functions here write their Jacobian with respect to delta into the first six
// columns of the 7-wide ambient Jacobian and zero into the last. Se3LeftManifold::PlusJacobian is
// [I_6; 0], so Ceres' product (ambient Jacobian) x (plus Jacobian) is exactly the Jacobian with
// respect to delta. This is the usual way to give Ceres a minimal-parameter analytic Jacobian.

#include <ceres/manifold.h>

#include <array>

#include "vloc/geometry/rigid3d.h"

namespace vloc::optim {

constexpr int kPoseSize = 7;
using PoseBlock = std::array<double, kPoseSize>;

PoseBlock ToPoseBlock(const Rigid3d& pose);
Rigid3d FromPoseBlock(const double* block);

class Se3LeftManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseSize; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace vloc::optim
