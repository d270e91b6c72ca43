#pragma once

// Pose-only optimisation (paper eq. 1, 2): the camera pose that minimises the robust reprojection
// error of known 3D points, with rounds of outlier rejection as ORB-SLAM's PoseOptimization:
// each round solves with a Huber kernel, then re-classifies every correspondence (outliers of an
// earlier round may come back) by its chi-square against the 95 % threshold; the last round runs
// without the kernel on the inliers only. A robust round that leaves the inlier set unchanged
// ends the robust rounds early (the next one would start where it converged). One Ceres problem
// serves all rounds (residual blocks of outliers removed, returning inliers added).

#include <vector>

#include "vloc/geometry/rigid3d.h"
#include "vloc/optim/reprojection_costs.h"
#include "vloc/util/status.h"

namespace vloc::optim {

struct PoseRefinementOptions {
  int num_rounds = 4;
  int iterations_per_round = 10;
  double chi2_mono = 5.991;    // chi-square 95 %, 2 degrees of freedom
  double chi2_stereo = 7.815;  // chi-square 95 %, 3 degrees of freedom
  int min_inliers = 10;        // below this the result is not a success
  // A round's solve stops when an iteration lowers the cost by less than this fraction (Ceres'
  // function_tolerance; its default 1e-6 spends iterations on sub-millipixel changes).
  double function_tolerance = 1e-5;

  Status Validate() const;
};

struct PoseCorrespondence {
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();
  PixelObservation observation;
  // Rolling shutter: when the observation's image row was exposed, seconds after the pose's time.
  double row_time_s = 0.0;
};

// Rolling shutter: the camera's angular velocity w (rad/s, camera frame: cam(t + dt) =
// Exp(w dt) * cam(t)) becomes a parameter of the refinement, held near `mean` with `sigma`;
// correspondence i is then the point as the camera saw it row_time_s after the pose's time.
struct AngularVelocityPrior {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double sigma = 0.5;  // rad/s
};

struct PoseRefinementResult {
  bool success = false;  // at least min_inliers inliers after the last round
  Rigid3d cam_from_world;
  std::vector<char> inliers;  // one flag per correspondence
  int num_inliers = 0;
  double inlier_rms_px = 0.0;  // RMS of the inliers' whitened residual coordinates
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // with an AngularVelocityPrior
};

// `initial_cam_from_world` must be near the answer (a motion model or the last pose); points behind
// the initial camera start as outliers.
PoseRefinementResult RefinePose(const PinholeIntrinsics& intrinsics,
                                const std::vector<PoseCorrespondence>& correspondences,
                                const Rigid3d& initial_cam_from_world,
                                const PoseRefinementOptions& options = {},
                                const AngularVelocityPrior* angular_velocity = nullptr);

// Covariance of cam_from_world under the correspondences' pixel sigmas: the inverse of the
// Gauss-Newton information, the sum of J^T J of their whitened residuals (mono or stereo rows), in
// the tangent of the left perturbation [rho; phi]. Correspondences behind the camera are skipped;
// too few of them leave the information singular (the result is then not finite).
Eigen::Matrix<double, 6, 6> PoseCovariance(const PinholeIntrinsics& intrinsics,
                                           const std::vector<PoseCorrespondence>& correspondences,
                                           const Rigid3d& cam_from_world);

}  // namespace vloc::optim
