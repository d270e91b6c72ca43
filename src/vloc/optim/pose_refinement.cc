#include "vloc/optim/pose_refinement.h"

#include <ceres/ceres.h>

#include <cmath>

namespace vloc::optim {

Status PoseRefinementOptions::Validate() const {
  if (num_rounds < 1) return InvalidArgument("pose refinement: num_rounds must be >= 1");
  if (iterations_per_round < 1) {
    return InvalidArgument("pose refinement: iterations_per_round must be >= 1");
  }
  if (!(chi2_mono > 0) || !(chi2_stereo > 0)) {
    return InvalidArgument("pose refinement: chi-square thresholds must be > 0");
  }
  if (min_inliers < 3) return InvalidArgument("pose refinement: min_inliers must be >= 3");
  return Status::Ok();
}

PoseRefinementResult RefinePose(const PinholeIntrinsics& intrinsics,
                                const std::vector<PoseCorrespondence>& correspondences,
                                const Rigid3d& initial_cam_from_world,
                                const PoseRefinementOptions& options) {
  VLOC_CHECK(options.Validate().ok()) << options.Validate().ToString();
  PoseRefinementResult result;
  result.cam_from_world = initial_cam_from_world;
  const size_t n = correspondences.size();
  // A point behind the initial camera cannot be evaluated (Ceres would reject the whole problem):
  // it starts as an outlier and may come back after the first round.
  result.inliers.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const PoseCorrespondence& c = correspondences[i];
    result.inliers[i] = (initial_cam_from_world * c.point_in_world).z() > 1e-9 ? 1 : 0;
  }
  if (n < 3) {
    result.inliers.assign(n, 0);
    return result;
  }
  auto threshold = [&](const PixelObservation& o) {
    return o.is_stereo() ? options.chi2_stereo : options.chi2_mono;
  };

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.iterations_per_round;
  solver_options.logging_type = ceres::SILENT;
  solver_options.num_threads = 1;

  PoseBlock pose = ToPoseBlock(initial_cam_from_world);
  for (int round = 0; round < options.num_rounds; ++round) {
    const bool robust = round + 1 < options.num_rounds;
    ceres::Problem problem;
    problem.AddParameterBlock(pose.data(), kPoseSize, new Se3LeftManifold);
    int active = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!result.inliers[i]) continue;
      const PoseCorrespondence& c = correspondences[i];
      ceres::LossFunction* loss =
          robust ? new ceres::HuberLoss(std::sqrt(threshold(c.observation))) : nullptr;
      problem.AddResidualBlock(
          PoseReprojectionCost::Create(intrinsics, c.observation, c.point_in_world), loss,
          pose.data());
      ++active;
    }
    if (active < 3) break;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);

    const Rigid3d cam_from_world = FromPoseBlock(pose.data());
    for (size_t i = 0; i < n; ++i) {
      const PoseCorrespondence& c = correspondences[i];
      const double chi2 = ChiSquare(intrinsics, c.observation, cam_from_world * c.point_in_world);
      result.inliers[i] = chi2 <= threshold(c.observation) ? 1 : 0;
    }
  }
  result.cam_from_world = FromPoseBlock(pose.data());
  double sum_squares = 0.0;
  int num_residuals = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!result.inliers[i]) continue;
    ++result.num_inliers;
    const PoseCorrespondence& c = correspondences[i];
    sum_squares += ChiSquare(intrinsics, c.observation, result.cam_from_world * c.point_in_world);
    num_residuals += c.observation.residual_size();
  }
  if (num_residuals > 0) result.inlier_rms_px = std::sqrt(sum_squares / num_residuals);
  result.success = result.num_inliers >= options.min_inliers;
  return result;
}

}  // namespace vloc::optim
