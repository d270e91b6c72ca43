#include "vloc/optim/bundle_adjustment.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace vloc::optim {
namespace {

class AbortCallback final : public ceres::IterationCallback {
 public:
  explicit AbortCallback(const std::atomic<bool>* abort) : abort_(abort) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& /*summary*/) override {
    return abort_->load() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* abort_;
};

struct Parameters {
  std::vector<PoseBlock> poses;
  std::vector<Eigen::Vector3d> points;
  PoseBlock odom_from_map{};
};

double Threshold(const BundleOptions& options, const PixelObservation& observation) {
  return observation.is_stereo() ? options.chi2_stereo : options.chi2_mono;
}

// Builds and solves one pass over the observations flagged as inliers.
ceres::Solver::Summary SolvePass(const BundleProblem& input, const BundleOptions& options,
                                 bool robust, int iterations,
                                 const std::vector<char>& observation_inliers,
                                 const std::vector<char>& map_inliers, Parameters* parameters) {
  // One loss per threshold, shared by the residuals and owned here.
  std::unique_ptr<ceres::LossFunction> mono_loss;
  std::unique_ptr<ceres::LossFunction> stereo_loss;
  if (robust) {
    mono_loss = std::make_unique<ceres::HuberLoss>(std::sqrt(options.chi2_mono));
    stereo_loss = std::make_unique<ceres::HuberLoss>(std::sqrt(options.chi2_stereo));
  }
  auto loss_for = [&](const PixelObservation& observation) {
    return observation.is_stereo() ? stereo_loss.get() : mono_loss.get();
  };
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const bool with_map = !input.map_observations.empty();
  // The elimination order Ceres would find by itself (points first, then poses), given so that
  // its preprocessor does not search for an independent set on every solve.
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (size_t k = 0; k < input.keyframes.size(); ++k) {
    problem.AddParameterBlock(parameters->poses[k].data(), kPoseSize, new Se3LeftManifold);
    if (input.keyframes[k].fixed) {
      problem.SetParameterBlockConstant(parameters->poses[k].data());
    } else {
      ordering->AddElementToGroup(parameters->poses[k].data(), 1);
    }
  }
  for (size_t i = 0; i < input.observations.size(); ++i) {
    if (!observation_inliers[i]) continue;
    const BundleObservation& o = input.observations[i];
    double* point = parameters->points[static_cast<size_t>(o.point)].data();
    problem.AddResidualBlock(ReprojectionCost::Create(input.intrinsics, o.observation),
                             loss_for(o.observation),
                             parameters->poses[static_cast<size_t>(o.keyframe)].data(), point);
    if (input.points[static_cast<size_t>(o.point)].fixed) {
      problem.SetParameterBlockConstant(point);
    } else if (!ordering->IsMember(point)) {
      ordering->AddElementToGroup(point, 0);
    }
  }
  for (const BundlePosePrior& prior : input.pose_priors) {
    if (input.keyframes[static_cast<size_t>(prior.keyframe)].fixed) continue;
    Eigen::Matrix<double, 6, 6> sqrt_information = Eigen::Matrix<double, 6, 6>::Zero();
    sqrt_information.diagonal().head<3>().setConstant(1.0 / prior.sigma_translation_m);
    sqrt_information.diagonal().tail<3>().setConstant(1.0 / prior.sigma_rotation_rad);
    problem.AddResidualBlock(PosePriorCost::Create(prior.cam_from_odom, sqrt_information), nullptr,
                             parameters->poses[static_cast<size_t>(prior.keyframe)].data());
  }
  // The paper's code: the map term reaches odom_from_map alone, through held copies of the
  // keyframe poses (they live as long as the problem).
  std::vector<PoseBlock> held;
  if (with_map) {
    double* map_block = parameters->odom_from_map.data();
    problem.AddParameterBlock(map_block, kPoseSize, new Se3LeftManifold);
    if (options.refine_odom_from_map) ordering->AddElementToGroup(map_block, 1);
    if (!options.map_term_moves_keyframes) held = parameters->poses;
    for (size_t i = 0; i < input.map_observations.size(); ++i) {
      if (!map_inliers[i]) continue;
      const MapObservation& o = input.map_observations[i];
      double* pose = options.map_term_moves_keyframes
                         ? parameters->poses[static_cast<size_t>(o.keyframe)].data()
                         : held[static_cast<size_t>(o.keyframe)].data();
      problem.AddResidualBlock(
          MapReprojectionCost::Create(input.intrinsics, o.observation, o.point_in_map),
          loss_for(o.observation), pose, map_block);
      if (!options.map_term_moves_keyframes) problem.SetParameterBlockConstant(pose);
    }
    if (options.refine_odom_from_map) {
      Eigen::Matrix<double, 6, 6> sqrt_information = Eigen::Matrix<double, 6, 6>::Zero();
      sqrt_information.diagonal().head<3>().setConstant(1.0 / options.prior_sigma_translation_m);
      sqrt_information.diagonal().tail<3>().setConstant(1.0 / options.prior_sigma_rotation_rad);
      // Log(A * T * T0^-1 * A^-1) = Ad(A) * Log(T * T0^-1): the prior's whitening at the anchor A
      // is that at the odom origin times the adjoint [R, skew(t) R; 0, R] of A.
      const Rigid3d& anchor = input.prior_anchor_from_odom;
      const Eigen::Matrix3d r = anchor.rotation.toRotationMatrix();
      Eigen::Matrix<double, 6, 6> adjoint = Eigen::Matrix<double, 6, 6>::Zero();
      adjoint.topLeftCorner<3, 3>() = r;
      adjoint.topRightCorner<3, 3>() = Skew(anchor.translation) * r;
      adjoint.bottomRightCorner<3, 3>() = r;
      problem.AddResidualBlock(
          PosePriorCost::Create(*input.odom_from_map, sqrt_information * adjoint), nullptr,
          map_block);
    } else {
      problem.SetParameterBlockConstant(map_block);
    }
  }
  ceres::Solver::Options solver_options;
  int free_poses = 0;
  for (const BundleKeyframe& k : input.keyframes) free_poses += k.fixed ? 0 : 1;
  bool dense = options.linear_solver == BundleLinearSolver::kDenseSchur;
  if (options.linear_solver == BundleLinearSolver::kAuto) {
    dense = free_poses <= options.max_poses_for_dense_schur;
  }
  solver_options.linear_solver_type = dense ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  solver_options.max_num_iterations = iterations;
  if (ordering->NumElements() > 0 && ordering->NumGroups() == 2) {
    solver_options.linear_solver_ordering = ordering;
  }
  solver_options.logging_type = ceres::SILENT;
  solver_options.num_threads = options.num_threads;
  AbortCallback abort(options.abort);
  if (options.abort != nullptr) solver_options.callbacks.push_back(&abort);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  return summary;
}

// odom_from_map alone on the map observations, keyframes held, robust, without a prior: the
// start of the joint solve (BundleOptions::odom_from_map_first_iterations).
void SolveOdomFromMapOnly(const BundleProblem& input, const BundleOptions& options,
                          const std::vector<PoseBlock>& poses, PoseBlock* odom_from_map) {
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::HuberLoss loss(std::sqrt(options.chi2_mono));
  std::vector<PoseBlock> held = poses;
  problem.AddParameterBlock(odom_from_map->data(), kPoseSize, new Se3LeftManifold);
  for (const MapObservation& o : input.map_observations) {
    double* pose = held[static_cast<size_t>(o.keyframe)].data();
    problem.AddResidualBlock(
        MapReprojectionCost::Create(input.intrinsics, o.observation, o.point_in_map), &loss, pose,
        odom_from_map->data());
    problem.SetParameterBlockConstant(pose);
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.odom_from_map_first_iterations;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
}

}  // namespace

void BundleResidualStats::Add(const BundleResidualStats& other) {
  observations += other.observations;
  beyond_bound += other.beyond_bound;
  rows += other.rows;
  truncated_chi2 += other.truncated_chi2;
}

double BundleResidualStats::RmsPx() const {
  return rows > 0 ? std::sqrt(truncated_chi2 / static_cast<double>(rows)) : 0.0;
}

Status BundleOptions::Validate() const {
  if (robust_iterations < 0 || inlier_iterations < 0 || robust_iterations + inlier_iterations < 1) {
    return InvalidArgument("bundle adjustment: iteration counts must be >= 0 and not both 0");
  }
  if (!(chi2_mono > 0) || !(chi2_stereo > 0)) {
    return InvalidArgument("bundle adjustment: chi-square thresholds must be > 0");
  }
  if (!(prior_sigma_rotation_rad > 0) || !(prior_sigma_translation_m > 0)) {
    return InvalidArgument("bundle adjustment: prior standard deviations must be > 0");
  }
  if (num_threads < 1) return InvalidArgument("bundle adjustment: num_threads must be >= 1");
  if (max_poses_for_dense_schur < 0) {
    return InvalidArgument("bundle adjustment: max_poses_for_dense_schur must be >= 0");
  }
  return Status::Ok();
}

BundleResult SolveBundle(const BundleProblem& input, const BundleOptions& options) {
  VLOC_CHECK(options.Validate().ok()) << options.Validate().ToString();
  const int num_keyframes = static_cast<int>(input.keyframes.size());
  const int num_points = static_cast<int>(input.points.size());
  for (const BundleObservation& o : input.observations) {
    VLOC_CHECK(o.keyframe >= 0 && o.keyframe < num_keyframes) << "bad keyframe index";
    VLOC_CHECK(o.point >= 0 && o.point < num_points) << "bad point index";
  }
  for (const MapObservation& o : input.map_observations) {
    VLOC_CHECK(o.keyframe >= 0 && o.keyframe < num_keyframes) << "bad keyframe index";
  }
  for (const BundlePosePrior& p : input.pose_priors) {
    VLOC_CHECK(p.keyframe >= 0 && p.keyframe < num_keyframes) << "bad pose-prior keyframe index";
    VLOC_CHECK(p.sigma_rotation_rad > 0 && p.sigma_translation_m > 0) << "pose-prior sigmas must be > 0";
  }
  VLOC_CHECK(input.map_observations.empty() || input.odom_from_map.has_value())
      << "map observations need a starting odom_from_map";

  Parameters parameters;
  for (const BundleKeyframe& k : input.keyframes) {
    parameters.poses.push_back(ToPoseBlock(k.cam_from_odom));
  }
  for (const BundlePoint& p : input.points) parameters.points.push_back(p.point_in_odom);
  if (input.odom_from_map) parameters.odom_from_map = ToPoseBlock(*input.odom_from_map);

  BundleResult result;
  // Observations of points behind their camera at the start cannot be evaluated (Ceres would
  // reject the whole problem): they start as outliers and are classified again after the robust
  // pass.
  const Rigid3d initial_odom_from_map = input.odom_from_map.value_or(Rigid3d());
  for (const BundleObservation& o : input.observations) {
    const Eigen::Vector3d point_in_cam =
        input.keyframes[static_cast<size_t>(o.keyframe)].cam_from_odom *
        input.points[static_cast<size_t>(o.point)].point_in_odom;
    result.observation_inliers.push_back(point_in_cam.z() > 1e-9 ? 1 : 0);
  }
  for (const MapObservation& o : input.map_observations) {
    const Eigen::Vector3d point_in_cam =
        input.keyframes[static_cast<size_t>(o.keyframe)].cam_from_odom *
        (initial_odom_from_map * o.point_in_map);
    result.map_observation_inliers.push_back(point_in_cam.z() > 1e-9 ? 1 : 0);
  }

  if (!input.map_observations.empty() && options.refine_odom_from_map &&
      options.odom_from_map_first_iterations > 0) {
    SolveOdomFromMapOnly(input, options, parameters.poses, &parameters.odom_from_map);
  }
  if (!input.observations.empty() || !input.map_observations.empty()) {
    bool converged_or_usable = true;
    if (options.robust_iterations > 0) {
      const ceres::Solver::Summary summary =
          SolvePass(input, options, /*robust=*/true, options.robust_iterations,
                    result.observation_inliers, result.map_observation_inliers, &parameters);
      result.initial_cost = summary.initial_cost;
      converged_or_usable = summary.IsSolutionUsable();
    }
    // Classify every observation at the robust solution.
    auto cam_from_odom = [&](int k) {
      return FromPoseBlock(parameters.poses[static_cast<size_t>(k)].data());
    };
    const Rigid3d odom_from_map = FromPoseBlock(parameters.odom_from_map.data());
    for (size_t i = 0; i < input.observations.size(); ++i) {
      const BundleObservation& o = input.observations[i];
      const double chi2 =
          ChiSquare(input.intrinsics, o.observation,
                    cam_from_odom(o.keyframe) * parameters.points[static_cast<size_t>(o.point)]);
      result.observation_inliers[i] = chi2 <= Threshold(options, o.observation) ? 1 : 0;
    }
    for (size_t i = 0; i < input.map_observations.size(); ++i) {
      const MapObservation& o = input.map_observations[i];
      const double chi2 = ChiSquare(input.intrinsics, o.observation,
                                    cam_from_odom(o.keyframe) * (odom_from_map * o.point_in_map));
      result.map_observation_inliers[i] = chi2 <= Threshold(options, o.observation) ? 1 : 0;
    }
    result.aborted = options.abort != nullptr && options.abort->load();
    if (options.inlier_iterations > 0 && !result.aborted) {
      const ceres::Solver::Summary summary =
          SolvePass(input, options, /*robust=*/false, options.inlier_iterations,
                    result.observation_inliers, result.map_observation_inliers, &parameters);
      if (options.robust_iterations == 0) result.initial_cost = summary.initial_cost;
      result.final_cost = summary.final_cost;
      converged_or_usable = converged_or_usable && summary.IsSolutionUsable();
    }
    result.success = converged_or_usable;
  } else {
    result.success = true;
  }

  for (const PoseBlock& pose : parameters.poses) {
    result.cam_from_odom.push_back(FromPoseBlock(pose.data()));
  }
  result.points_in_odom = parameters.points;
  if (input.odom_from_map) result.odom_from_map = FromPoseBlock(parameters.odom_from_map.data());
  for (char inlier : result.observation_inliers) result.num_outliers += inlier ? 0 : 1;
  for (char inlier : result.map_observation_inliers) result.num_outliers += inlier ? 0 : 1;
  for (const BundleObservation& o : input.observations) {
    const double bound = Threshold(options, o.observation);
    const double chi2 = ChiSquare(input.intrinsics, o.observation,
                                  result.cam_from_odom[static_cast<size_t>(o.keyframe)] *
                                      result.points_in_odom[static_cast<size_t>(o.point)]);
    BundleResidualStats& r = result.residuals;
    ++r.observations;
    r.rows += o.observation.residual_size();
    r.beyond_bound += chi2 > bound ? 1 : 0;
    r.truncated_chi2 += std::min(chi2, bound);
  }
  return result;
}

}  // namespace vloc::optim
