#include "vloc/optim/reprojection_costs.h"

#include <limits>

namespace vloc::optim {

Eigen::Matrix<double, 3, 6> DPointDLeftDelta(const Eigen::Vector3d& point_in_cam) {
  Eigen::Matrix<double, 3, 6> d;
  d.leftCols<3>().setIdentity();
  d.rightCols<3>() = -Skew(point_in_cam);
  return d;
}

namespace {

using RowMajor2x7 = Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor>;
using RowMajor3x7 = Eigen::Matrix<double, 3, kPoseSize, Eigen::RowMajor>;

// Writes rows x 7 ambient Jacobian (last column zero) from a rows x 6 tangent Jacobian.
void WritePoseJacobian(int rows, const Eigen::Matrix<double, 3, 6>& tangent, double* out) {
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < 6; ++c) out[r * kPoseSize + c] = tangent(r, c);
    out[r * kPoseSize + 6] = 0.0;
  }
}

}  // namespace

bool ProjectionResidual(const PinholeIntrinsics& k, const PixelObservation& observation,
                        const Eigen::Vector3d& p, double* residual,
                        Eigen::Matrix<double, 3, 3>* d_residual_d_point) {
  if (!(p.z() > 1e-9)) return false;
  const double inv_z = 1.0 / p.z();
  const double u = k.fx * p.x() * inv_z + k.cx;
  const double v = k.fy * p.y() * inv_z + k.cy;
  const double w = 1.0 / observation.sigma_px;
  residual[0] = w * (u - observation.pixel.x());
  residual[1] = w * (v - observation.pixel.y());
  const bool stereo = observation.is_stereo();
  if (stereo) residual[2] = w * (u - k.fx * k.baseline_m * inv_z - observation.right_u);
  if (d_residual_d_point != nullptr) {
    const double inv_z2 = inv_z * inv_z;
    d_residual_d_point->setZero();
    (*d_residual_d_point)(0, 0) = w * k.fx * inv_z;
    (*d_residual_d_point)(0, 2) = -w * k.fx * p.x() * inv_z2;
    (*d_residual_d_point)(1, 1) = w * k.fy * inv_z;
    (*d_residual_d_point)(1, 2) = -w * k.fy * p.y() * inv_z2;
    if (stereo) {
      (*d_residual_d_point)(2, 0) = w * k.fx * inv_z;
      (*d_residual_d_point)(2, 2) = w * (-k.fx * p.x() + k.fx * k.baseline_m) * inv_z2;
    }
  }
  return true;
}

double ChiSquare(const PinholeIntrinsics& intrinsics, const PixelObservation& observation,
                 const Eigen::Vector3d& point_in_cam) {
  double residual[3] = {0, 0, 0};
  if (!ProjectionResidual(intrinsics, observation, point_in_cam, residual, nullptr)) {
    return std::numeric_limits<double>::infinity();
  }
  return residual[0] * residual[0] + residual[1] * residual[1] + residual[2] * residual[2];
}

ReprojectionCost::ReprojectionCost(const PinholeIntrinsics& intrinsics,
                                   const PixelObservation& observation)
    : intrinsics_(intrinsics), observation_(observation) {
  set_num_residuals(observation.residual_size());
  mutable_parameter_block_sizes()->assign({kPoseSize, 3});
}

ceres::CostFunction* ReprojectionCost::Create(const PinholeIntrinsics& intrinsics,
                                              const PixelObservation& observation) {
  return new ReprojectionCost(intrinsics, observation);
}

bool ReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  const Rigid3d cam_from_world = FromPoseBlock(parameters[0]);
  const Eigen::Vector3d point_in_world(parameters[1][0], parameters[1][1], parameters[1][2]);
  const Eigen::Vector3d point_in_cam = cam_from_world * point_in_world;
  Eigen::Matrix<double, 3, 3> d_residual_d_point;
  const bool need_jacobian = jacobians != nullptr;
  if (!ProjectionResidual(intrinsics_, observation_, point_in_cam, residuals,
                          need_jacobian ? &d_residual_d_point : nullptr)) {
    return false;  // behind the camera: Ceres rejects the step
  }
  if (!need_jacobian) return true;
  const int rows = num_residuals();
  if (jacobians[0] != nullptr) {
    const Eigen::Matrix<double, 3, 6> d_pose = d_residual_d_point * DPointDLeftDelta(point_in_cam);
    WritePoseJacobian(rows, d_pose, jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    const Eigen::Matrix3d d_point = d_residual_d_point * cam_from_world.rotation.toRotationMatrix();
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < 3; ++c) jacobians[1][r * 3 + c] = d_point(r, c);
    }
  }
  return true;
}

PoseReprojectionCost::PoseReprojectionCost(const PinholeIntrinsics& intrinsics,
                                           const PixelObservation& observation,
                                           const Eigen::Vector3d& point_in_world)
    : intrinsics_(intrinsics), observation_(observation), point_in_world_(point_in_world) {
  set_num_residuals(observation.residual_size());
  mutable_parameter_block_sizes()->assign({kPoseSize});
}

ceres::CostFunction* PoseReprojectionCost::Create(const PinholeIntrinsics& intrinsics,
                                                  const PixelObservation& observation,
                                                  const Eigen::Vector3d& point_in_world) {
  return new PoseReprojectionCost(intrinsics, observation, point_in_world);
}

bool PoseReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const Eigen::Vector3d point_in_cam = FromPoseBlock(parameters[0]) * point_in_world_;
  Eigen::Matrix<double, 3, 3> d_residual_d_point;
  const bool need_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
  if (!ProjectionResidual(intrinsics_, observation_, point_in_cam, residuals,
                          need_jacobian ? &d_residual_d_point : nullptr)) {
    return false;
  }
  if (need_jacobian) {
    WritePoseJacobian(num_residuals(), d_residual_d_point * DPointDLeftDelta(point_in_cam),
                      jacobians[0]);
  }
  return true;
}

MapReprojectionCost::MapReprojectionCost(const PinholeIntrinsics& intrinsics,
                                         const PixelObservation& observation,
                                         const Eigen::Vector3d& point_in_map)
    : intrinsics_(intrinsics), observation_(observation), point_in_map_(point_in_map) {
  set_num_residuals(observation.residual_size());
  mutable_parameter_block_sizes()->assign({kPoseSize, kPoseSize});
}

ceres::CostFunction* MapReprojectionCost::Create(const PinholeIntrinsics& intrinsics,
                                                 const PixelObservation& observation,
                                                 const Eigen::Vector3d& point_in_map) {
  return new MapReprojectionCost(intrinsics, observation, point_in_map);
}

bool MapReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  const Rigid3d cam_from_odom = FromPoseBlock(parameters[0]);
  const Rigid3d odom_from_map = FromPoseBlock(parameters[1]);
  const Eigen::Vector3d point_in_odom = odom_from_map * point_in_map_;
  const Eigen::Vector3d point_in_cam = cam_from_odom * point_in_odom;
  Eigen::Matrix<double, 3, 3> d_residual_d_point;
  const bool need_jacobian = jacobians != nullptr;
  if (!ProjectionResidual(intrinsics_, observation_, point_in_cam, residuals,
                          need_jacobian ? &d_residual_d_point : nullptr)) {
    return false;
  }
  if (!need_jacobian) return true;
  const int rows = num_residuals();
  if (jacobians[0] != nullptr) {
    WritePoseJacobian(rows, d_residual_d_point * DPointDLeftDelta(point_in_cam), jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    // point_in_cam = cam_from_odom * Exp(delta) * odom_from_map * point_in_map.
    const Eigen::Matrix<double, 3, 6> d_map = d_residual_d_point *
                                              cam_from_odom.rotation.toRotationMatrix() *
                                              DPointDLeftDelta(point_in_odom);
    WritePoseJacobian(rows, d_map, jacobians[1]);
  }
  return true;
}

PosePriorCost::PosePriorCost(const Rigid3d& prior,
                             const Eigen::Matrix<double, 6, 6>& sqrt_information)
    : prior_inverse_(prior.Inverse()), sqrt_information_(sqrt_information) {}

ceres::CostFunction* PosePriorCost::Create(const Rigid3d& prior,
                                           const Eigen::Matrix<double, 6, 6>& sqrt_information) {
  return new PosePriorCost(prior, sqrt_information);
}

bool PosePriorCost::Evaluate(double const* const* parameters, double* residuals,
                             double** jacobians) const {
  const Vector6d error = (FromPoseBlock(parameters[0]) * prior_inverse_).Log();
  Eigen::Map<Vector6d> whitened(residuals);
  whitened = sqrt_information_ * error;
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 6, kPoseSize, Eigen::RowMajor>> j(jacobians[0]);
    j.setZero();
    j.leftCols<6>() = sqrt_information_;
  }
  return true;
}

}  // namespace vloc::optim
