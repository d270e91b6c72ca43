#pragma once

// Analytic reprojection costs for Ceres on rectified (pinhole) observations, one per concept:
//   ReprojectionCost          z - pi(cam_from_world * point_in_world)        blocks: pose, point
//   PoseReprojectionCost      the same with the point held inside the cost   block: pose
//   MapReprojectionCost       z - pi(cam_from_odom * odom_from_map * point_in_map)
//                                                                  blocks: cam pose, odom_from_map
// The first is paper eq. 1 (pose only, with the point block held constant) and eq. 4 (point
// only, with the pose held constant); the second is the prior-map term of the hierarchical local
// BA (paper eq. 6 in DESIGN.md's frames). Jacobians are those of paper eq. 2, 5, 7 and 8 for the
// left perturbation of pose_parameters.h.
//
// An observation is mono (u, v) or stereo (u, v, u_right) with u_right = u - fx * baseline / z,
// as ORB-SLAM's stereo edges. Residuals are whitened by 1 / sigma_px.

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "vloc/optim/pose_parameters.h"

namespace vloc::optim {

struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double baseline_m = 0;  // stereo baseline (or virtual baseline for RGB-D); 0 for mono
};

struct PixelObservation {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double right_u = -1;    // u in the right image; < 0 when the observation is mono
  double sigma_px = 1.0;  // standard deviation of the pixel measurement

  bool is_stereo() const { return right_u >= 0; }
  int residual_size() const { return is_stereo() ? 3 : 2; }
};

// Whitened residual of a point in the camera frame against an observation (2 or 3 rows) and,
// optionally, its Jacobian with respect to point_in_cam. False when the point is behind.
bool ProjectionResidual(const PinholeIntrinsics& intrinsics, const PixelObservation& observation,
                        const Eigen::Vector3d& point_in_cam, double* residual,
                        Eigen::Matrix<double, 3, 3>* d_residual_d_point);

// d(point_in_cam)/d(delta) for point_in_cam = Exp(delta) * cam_from_x * point, the left
// perturbation delta = [rho; phi] of pose_parameters.h: [I, -skew(point_in_cam)].
Eigen::Matrix<double, 3, 6> DPointDLeftDelta(const Eigen::Vector3d& point_in_cam);

// Squared whitened residual, comparable to chi-square thresholds with 2 (mono) or 3 (stereo)
// degrees of freedom. +inf when the point is behind the camera.
double ChiSquare(const PinholeIntrinsics& intrinsics, const PixelObservation& observation,
                 const Eigen::Vector3d& point_in_cam);

class ReprojectionCost final : public ceres::CostFunction {
 public:
  static ceres::CostFunction* Create(const PinholeIntrinsics& intrinsics,
                                     const PixelObservation& observation);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  ReprojectionCost(const PinholeIntrinsics& intrinsics, const PixelObservation& observation);
  PinholeIntrinsics intrinsics_;
  PixelObservation observation_;
};

// ReprojectionCost with the point fixed inside the cost: one parameter block (the pose), so a
// pose-only problem has no constant point blocks to build and skip (paper eq. 1).
class PoseReprojectionCost final : public ceres::CostFunction {
 public:
  static ceres::CostFunction* Create(const PinholeIntrinsics& intrinsics,
                                     const PixelObservation& observation,
                                     const Eigen::Vector3d& point_in_world);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  PoseReprojectionCost(const PinholeIntrinsics& intrinsics, const PixelObservation& observation,
                       const Eigen::Vector3d& point_in_world);
  PinholeIntrinsics intrinsics_;
  PixelObservation observation_;
  Eigen::Vector3d point_in_world_;
};

class MapReprojectionCost final : public ceres::CostFunction {
 public:
  static ceres::CostFunction* Create(const PinholeIntrinsics& intrinsics,
                                     const PixelObservation& observation,
                                     const Eigen::Vector3d& point_in_map);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  MapReprojectionCost(const PinholeIntrinsics& intrinsics, const PixelObservation& observation,
                      const Eigen::Vector3d& point_in_map);
  PinholeIntrinsics intrinsics_;
  PixelObservation observation_;
  Eigen::Vector3d point_in_map_;
};

// Weak prior holding a pose near `prior`: residual = sqrt_information * Log(pose * prior^-1).
// The Jacobian uses the small-error approximation d Log / d delta = I (the prior is soft and the
// error small, so the exact inverse left Jacobian of SE(3) changes nothing of consequence).
class PosePriorCost final : public ceres::SizedCostFunction<6, kPoseSize> {
 public:
  static ceres::CostFunction* Create(const Rigid3d& prior,
                                     const Eigen::Matrix<double, 6, 6>& sqrt_information);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  PosePriorCost(const Rigid3d& prior, const Eigen::Matrix<double, 6, 6>& sqrt_information);
  Rigid3d prior_inverse_;
  Eigen::Matrix<double, 6, 6> sqrt_information_;
};

}  // namespace vloc::optim
