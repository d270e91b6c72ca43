#pragma once

// Local bundle adjustment with an optional prior-map term: the hierarchical local BA of the paper
// (Sec. III-E) in DESIGN.md's frames. It minimises over the free keyframe poses cam_j_from_odom,
// the free points point_i_in_odom and, when there are prior-map observations, one shared
// odom_from_map:
//
//   sum_ij rho(|z_ij - pi(cam_j_from_odom * point_i_in_odom)|^2)
// + sum_lj rho(|z_lj - pi(cam_j_from_odom * odom_from_map * point_l_in_map)|^2)
// + |prior(odom_from_map)|^2
// + sum_p |prior_p(cam_p_from_odom)|^2   (optional per-keyframe pose priors, see BundlePosePrior)
//
// Both terms reach the keyframe poses. Fixed keyframes (older ones in the window) and fixed
// points constrain the gauge; the caller must fix at least one keyframe, or give map
// observations, or the solution is defined only up to a rigid motion.
//
// As ORB-SLAM's LocalBundleAdjustment it runs in two passes: a robust pass, then, after dropping
// observations whose chi-square exceeds the 95 % threshold, a second pass on the inliers. With
// every keyframe fixed it refines points only (paper eq. 4, multi-view depth refinement).

#include <atomic>
#include <cstdint>
#include <optional>
#include <vector>

#include "vloc/geometry/rigid3d.h"
#include "vloc/optim/reprojection_costs.h"
#include "vloc/util/status.h"

namespace vloc::optim {

struct BundleKeyframe {
  Rigid3d cam_from_odom;
  bool fixed = false;
};

struct BundlePoint {
  Eigen::Vector3d point_in_odom = Eigen::Vector3d::Zero();
  bool fixed = false;
};

// keyframe and point are indices into BundleProblem::keyframes and ::points.
struct BundleObservation {
  int keyframe = -1;
  int point = -1;
  PixelObservation observation;
};

// An observation of a fixed prior-map point by a keyframe of the window.
struct MapObservation {
  int keyframe = -1;
  Eigen::Vector3d point_in_map = Eigen::Vector3d::Zero();
  PixelObservation observation;
};

// A 6-DOF Gaussian prior on a free keyframe's pose: the residual is Log(cam_from_odom *
// prior^-1) (translation rows, then rotation rows, left perturbation as pose_parameters.h),
// whitened by the standard deviations. With priors on free keyframes the gauge is fixed even when
// no keyframe is; map building uses them to refine poses around the reference poses. Priors on
// fixed keyframes are ignored.
struct BundlePosePrior {
  int keyframe = -1;  // index into BundleProblem::keyframes
  Rigid3d cam_from_odom;
  double sigma_rotation_rad = 0.01;
  double sigma_translation_m = 0.01;
};

struct BundleProblem {
  PinholeIntrinsics intrinsics;
  std::vector<BundleKeyframe> keyframes;
  std::vector<BundlePoint> points;
  std::vector<BundleObservation> observations;
  std::vector<MapObservation> map_observations;
  std::vector<BundlePosePrior> pose_priors;  // empty: no pose prior (the default)
  // Required when map_observations is not empty: the starting estimate, also the centre of the
  // weak prior that keeps one bad association from making the trajectory jump.
  std::optional<Rigid3d> odom_from_map;
  // The frame in which the prior on odom_from_map is isotropic (BundleOptions::prior_sigma_*):
  // its change is measured as the change of anchor_from_odom * odom_from_map, e.g. of the newest
  // keyframe's camera in the map. At the odom origin (identity) a turn of odom_from_map about
  // the window, 200 m away, would cost the prior the translation the turn makes there; on the
  // test world's 600 m drive that held odom_from_map off by degrees.
  Rigid3d prior_anchor_from_odom;
};

// Linear solver of the Gauss-Newton steps. The Schur complement is over the poses: with the tens
// of poses of a local window it is small, and a dense factorisation beats a sparse one.
enum class BundleLinearSolver {
  kAuto,         // dense Schur up to max_poses_for_dense_schur free poses, sparse above
  kDenseSchur,
  kSparseSchur,
};

struct BundleOptions {
  int robust_iterations = 5;
  int inlier_iterations = 10;
  double chi2_mono = 5.991;
  double chi2_stereo = 7.815;
  bool refine_odom_from_map = true;
  // Before the joint solve, odom_from_map alone is fitted to the map observations with the
  // keyframes held, for this many iterations (0: not). A discrepancy of a few degrees (the
  // odometry turning wrong at a corner) otherwise leaves the map observations beyond the
  // chi-square bound after the robust pass; they are dropped as outliers and the correction is
  // lost (the test world's 600 m drive: a 2 degree error of odom_from_map persisted for 5 s
  // against 330-inlier alignments every 0.5 s).
  int odom_from_map_first_iterations = 10;
  // False: the map term reaches odom_from_map only (keyframe poses held in it), as the paper's
  // code does; for comparison (DESIGN.md wants both terms to reach the keyframes).
  bool map_term_moves_keyframes = true;
  // Standard deviations of the prior on odom_from_map around its starting estimate.
  double prior_sigma_rotation_rad = 0.05;
  double prior_sigma_translation_m = 0.25;
  int num_threads = 1;
  BundleLinearSolver linear_solver = BundleLinearSolver::kAuto;
  int max_poses_for_dense_schur = 40;
  // When set and it becomes true (another thread: a new keyframe is waiting), the solve stops
  // after the current iteration with the estimate so far, and the inlier pass is skipped
  // (ORB-SLAM's mbAbortBA). Null: never aborts.
  const std::atomic<bool>* abort = nullptr;

  Status Validate() const;
};

// How well a solved bundle fits its point observations (the map observations are not counted), as
// a truncated least-squares cost at fixed bounds: each observation contributes its chi-square at
// the final estimate, whitened by its sigma_px (the keypoint's octave scale), capped at the 95 %
// bound of BundleOptions (chi2_mono, chi2_stereo); an outlier, kept or excluded from the inlier
// pass, counts at the bound. A change that drops observations as outliers therefore does not lower
// the cost, and sums of runs at the same bounds compare.
struct BundleResidualStats {
  int64_t observations = 0;
  int64_t beyond_bound = 0;  // chi-square above the bound at the final estimate
  int64_t rows = 0;          // residual rows: 2 per mono, 3 per stereo observation
  double truncated_chi2 = 0.0;

  void Add(const BundleResidualStats& other);
  // sqrt(truncated_chi2 / rows): the RMS residual per row in pixels of the keypoint's octave
  // (pixels for octave 0); 0 without observations.
  double RmsPx() const;
};

struct BundleResult {
  bool success = false;  // Ceres converged or ran out of iterations with a usable solution
  std::vector<Rigid3d> cam_from_odom;
  std::vector<Eigen::Vector3d> points_in_odom;
  std::optional<Rigid3d> odom_from_map;
  std::vector<char> observation_inliers;
  std::vector<char> map_observation_inliers;
  int num_outliers = 0;
  bool aborted = false;  // options.abort stopped the solve early
  double initial_cost = 0.0;
  double final_cost = 0.0;
  BundleResidualStats residuals;  // at the final estimate
};

// Preconditions (checked; a violation aborts): indices in observations and pose priors are valid,
// pose-prior sigmas are > 0.
BundleResult SolveBundle(const BundleProblem& problem, const BundleOptions& options = {});

}  // namespace vloc::optim
