#include "vloc/optim/pose_refinement.h"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <memory>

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
  if (!(function_tolerance > 0) || !(function_tolerance < 1)) {
    return InvalidArgument("pose refinement: function_tolerance must be in (0, 1)");
  }
  return Status::Ok();
}

namespace {

// Whitened reprojection residual (u, v[, u_right]) of point p in the camera and its Jacobian with
// respect to p; false when p is not in front of the camera.
template <int kResiduals>
bool ProjectPoint(const PinholeIntrinsics& k, const PixelObservation& observation,
                  const Eigen::Vector3d& p, double* residuals,
                  Eigen::Matrix<double, kResiduals, 3>* d_point) {
  if (!(p.z() > 1e-9)) return false;
  const double s = 1.0 / observation.sigma_px;
  const double inv_z = 1.0 / p.z();
  const double u = k.fx * p.x() * inv_z + k.cx;
  residuals[0] = s * (u - observation.pixel.x());
  residuals[1] = s * (k.fy * p.y() * inv_z + k.cy - observation.pixel.y());
  if (kResiduals == 3) {
    residuals[kResiduals - 1] = s * (u - k.fx * k.baseline_m * inv_z - observation.right_u);
  }
  if (d_point == nullptr) return true;
  d_point->setZero();
  const double inv_z2 = inv_z * inv_z;
  (*d_point)(0, 0) = s * k.fx * inv_z;
  (*d_point)(0, 2) = -s * k.fx * p.x() * inv_z2;
  (*d_point)(1, 1) = s * k.fy * inv_z;
  (*d_point)(1, 2) = -s * k.fy * p.y() * inv_z2;
  if (kResiduals == 3) {
    (*d_point)(kResiduals - 1, 0) = s * k.fx * inv_z;
    (*d_point)(kResiduals - 1, 2) = s * k.fx * (k.baseline_m - p.x()) * inv_z2;
  }
  return true;
}

// d residual / d delta of the pose block (pose_parameters.h) from d residual / d p_c, for
// p_c = pose * point: d p_c / d delta = [I, -[p_c]x] (left perturbation); column 7 is zero.
template <int kResiduals>
void WritePoseJacobian(const Eigen::Matrix<double, kResiduals, 3>& d_pc,
                       const Eigen::Vector3d& pc, double* jacobian) {
  Eigen::Map<Eigen::Matrix<double, kResiduals, kPoseSize, Eigen::RowMajor>> j(jacobian);
  j.template leftCols<3>() = d_pc;
  j.template middleCols<3>(3) = -d_pc * Skew(pc);
  j.col(6).setZero();
}

// Reprojection of a fixed point under the pose block (paper eq. 1-2), with the number of
// residuals (2 mono, 3 stereo) fixed at compile time. Same residual and Jacobian as
// PoseReprojectionCost, without its heap allocation per correspondence: the costs of one
// refinement live in two vectors and the problem does not own them.
template <int kResiduals>
class FixedPointCost final : public ceres::SizedCostFunction<kResiduals, kPoseSize> {
 public:
  FixedPointCost(const PinholeIntrinsics& intrinsics, const PixelObservation& observation,
                 const Eigen::Vector3d& point_in_world)
      : intrinsics_(intrinsics), observation_(observation), point_in_world_(point_in_world) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    const Eigen::Map<const Eigen::Quaterniond> rotation(x);
    const Eigen::Map<const Eigen::Vector3d> translation(x + 4);
    const Eigen::Vector3d p = rotation * point_in_world_ + translation;
    const bool jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    Eigen::Matrix<double, kResiduals, 3> d_point;
    if (!ProjectPoint<kResiduals>(intrinsics_, observation_, p, residuals,
                                  jacobian ? &d_point : nullptr)) {
      return false;
    }
    if (jacobian) WritePoseJacobian<kResiduals>(d_point, p, jacobians[0]);
    return true;
  }

 private:
  PinholeIntrinsics intrinsics_;
  PixelObservation observation_;
  Eigen::Vector3d point_in_world_;
};

// FixedPointCost for a rolling-shutter camera turning at the angular velocity of a second
// parameter block w: the row was exposed `row_time_s` after the pose's time, when the point in
// the camera was p = Exp(w tau) * p_c ~ p_c + tau * (w x p_c) (tau * |w| is a few milliradians).
template <int kResiduals>
class RollingShutterPointCost final : public ceres::SizedCostFunction<kResiduals, kPoseSize, 3> {
 public:
  RollingShutterPointCost(const PinholeIntrinsics& intrinsics, const PixelObservation& observation,
                          const Eigen::Vector3d& point_in_world, double row_time_s)
      : intrinsics_(intrinsics), observation_(observation), point_in_world_(point_in_world),
        tau_(row_time_s) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    const Eigen::Map<const Eigen::Quaterniond> rotation(x);
    const Eigen::Map<const Eigen::Vector3d> translation(x + 4);
    const Eigen::Map<const Eigen::Vector3d> w(parameters[1]);
    const Eigen::Vector3d pc = rotation * point_in_world_ + translation;
    const Eigen::Vector3d p = pc + tau_ * w.cross(pc);
    Eigen::Matrix<double, kResiduals, 3> d_point;
    if (!ProjectPoint<kResiduals>(intrinsics_, observation_, p, residuals,
                                  jacobians != nullptr ? &d_point : nullptr)) {
      return false;
    }
    if (jacobians == nullptr) return true;
    if (jacobians[0] != nullptr) {
      // d p / d p_c = I + tau [w]x.
      WritePoseJacobian<kResiduals>(d_point * (Eigen::Matrix3d::Identity() + tau_ * Skew(w)), pc,
                                    jacobians[0]);
    }
    if (jacobians[1] != nullptr) {
      // d p / d w = -tau [p_c]x.
      Eigen::Map<Eigen::Matrix<double, kResiduals, 3, Eigen::RowMajor>> j(jacobians[1]);
      j = -tau_ * d_point * Skew(pc);
    }
    return true;
  }

 private:
  PinholeIntrinsics intrinsics_;
  PixelObservation observation_;
  Eigen::Vector3d point_in_world_;
  double tau_;
};

}  // namespace

PoseRefinementResult RefinePose(const PinholeIntrinsics& intrinsics,
                                const std::vector<PoseCorrespondence>& correspondences,
                                const Rigid3d& initial_cam_from_world,
                                const PoseRefinementOptions& options,
                                const AngularVelocityPrior* angular_velocity) {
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

  // One problem for all rounds: the costs and losses live here (the problem owns none of them),
  // a round removes the residual blocks of new outliers and adds those of returning inliers
  // (fast removal), and the last round switches the kernel off through the loss wrappers.
  std::vector<std::unique_ptr<ceres::CostFunction>> costs(n);
  for (size_t i = 0; i < n; ++i) {
    const PoseCorrespondence& c = correspondences[i];
    if (angular_velocity != nullptr) {
      if (c.observation.is_stereo()) {
        costs[i] = std::make_unique<RollingShutterPointCost<3>>(intrinsics, c.observation,
                                                                c.point_in_world, c.row_time_s);
      } else {
        costs[i] = std::make_unique<RollingShutterPointCost<2>>(intrinsics, c.observation,
                                                                c.point_in_world, c.row_time_s);
      }
    } else if (c.observation.is_stereo()) {
      costs[i] = std::make_unique<FixedPointCost<3>>(intrinsics, c.observation, c.point_in_world);
    } else {
      costs[i] = std::make_unique<FixedPointCost<2>>(intrinsics, c.observation, c.point_in_world);
    }
  }
  ceres::HuberLoss huber_mono(std::sqrt(options.chi2_mono));
  ceres::HuberLoss huber_stereo(std::sqrt(options.chi2_stereo));
  ceres::LossFunctionWrapper loss_mono(&huber_mono, ceres::DO_NOT_TAKE_OWNERSHIP);
  ceres::LossFunctionWrapper loss_stereo(&huber_stereo, ceres::DO_NOT_TAKE_OWNERSHIP);
  Se3LeftManifold manifold;
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.enable_fast_removal = true;
  ceres::Problem problem(problem_options);
  PoseBlock pose = ToPoseBlock(initial_cam_from_world);
  problem.AddParameterBlock(pose.data(), kPoseSize, &manifold);
  std::vector<ceres::ResidualBlockId> blocks(n, nullptr);
  // Rolling shutter: the angular velocity is a second block, held near its prior.
  Eigen::Vector3d w = angular_velocity != nullptr ? angular_velocity->mean : Eigen::Vector3d::Zero();
  std::unique_ptr<ceres::CostFunction> w_prior_cost;
  std::vector<double*> blocks_of_point = {pose.data()};
  if (angular_velocity != nullptr) {
    problem.AddParameterBlock(w.data(), 3);
    const ceres::Matrix sqrt_information =
        Eigen::Matrix3d::Identity() / angular_velocity->sigma;
    w_prior_cost = std::make_unique<ceres::NormalPrior>(sqrt_information, angular_velocity->mean);
    problem.AddResidualBlock(w_prior_cost.get(), nullptr, w.data());
    blocks_of_point.push_back(w.data());
  }
  // The point in the camera when its row was exposed.
  auto point_in_cam = [&](const Rigid3d& cam_from_world, const PoseCorrespondence& c) {
    const Eigen::Vector3d pc = cam_from_world * c.point_in_world;
    return angular_velocity != nullptr ? Eigen::Vector3d(pc + c.row_time_s * w.cross(pc)) : pc;
  };

  ceres::Solver::Options solver_options;
  // 6 unknowns: the normal equations are tiny (measured faster than DENSE_QR here).
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.iterations_per_round;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.logging_type = ceres::SILENT;
  solver_options.num_threads = 1;

  std::vector<char> previous;
  for (int round = 0; round < options.num_rounds; ++round) {
    bool last = round + 1 == options.num_rounds;
    // The inlier set did not change in the last robust round: another robust round would start
    // where that one converged, so go straight to the final (kernel-free) round.
    if (!last && round > 0 && previous == result.inliers) {
      last = true;
      round = options.num_rounds - 1;
    }
    previous = result.inliers;
    if (last) {
      loss_mono.Reset(nullptr, ceres::DO_NOT_TAKE_OWNERSHIP);
      loss_stereo.Reset(nullptr, ceres::DO_NOT_TAKE_OWNERSHIP);
    }
    int active = 0;
    for (size_t i = 0; i < n; ++i) {
      if (result.inliers[i] && blocks[i] == nullptr) {
        ceres::LossFunction* loss =
            correspondences[i].observation.is_stereo() ? &loss_stereo : &loss_mono;
        blocks[i] = problem.AddResidualBlock(costs[i].get(), loss, blocks_of_point);
      } else if (!result.inliers[i] && blocks[i] != nullptr) {
        problem.RemoveResidualBlock(blocks[i]);
        blocks[i] = nullptr;
      }
      active += result.inliers[i] ? 1 : 0;
    }
    if (active < 3) break;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);

    const Rigid3d cam_from_world = FromPoseBlock(pose.data());
    for (size_t i = 0; i < n; ++i) {
      const PoseCorrespondence& c = correspondences[i];
      const double chi2 = ChiSquare(intrinsics, c.observation, point_in_cam(cam_from_world, c));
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
    sum_squares += ChiSquare(intrinsics, c.observation, point_in_cam(result.cam_from_world, c));
    num_residuals += c.observation.residual_size();
  }
  if (num_residuals > 0) result.inlier_rms_px = std::sqrt(sum_squares / num_residuals);
  result.angular_velocity = w;
  result.success = result.num_inliers >= options.min_inliers;
  return result;
}

Eigen::Matrix<double, 6, 6> PoseCovariance(const PinholeIntrinsics& intrinsics,
                                           const std::vector<PoseCorrespondence>& correspondences,
                                           const Rigid3d& cam_from_world) {
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  for (const PoseCorrespondence& c : correspondences) {
    const Eigen::Vector3d point_in_cam = cam_from_world * c.point_in_world;
    double residual[3];
    Eigen::Matrix<double, 3, 3> d_residual_d_point;
    if (!ProjectionResidual(intrinsics, c.observation, point_in_cam, residual, &d_residual_d_point)) {
      continue;
    }
    const int rows = c.observation.residual_size();
    const Eigen::Matrix<double, 3, 6> j = d_residual_d_point * DPointDLeftDelta(point_in_cam);
    information += j.topRows(rows).transpose() * j.topRows(rows);
  }
  return information.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
}

}  // namespace vloc::optim
