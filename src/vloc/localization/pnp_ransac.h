#pragma once

// Camera pose from 2D-3D correspondences with outliers: PnP inside OpenCV's USAC RANSAC
// (cv::solvePnPRansac with cv::UsacParams: P3P minimal samples, MSAC scoring, inner local
// optimisation of the best model, a seeded random state), on pixels of a pinhole camera. OpenCV stays inside the .cc.

#include <optional>
#include <vector>

#include "vloc/geometry/rigid3d.h"
#include "vloc/optim/reprojection_costs.h"
#include "vloc/util/status.h"

namespace vloc {

struct PnpRansacOptions {
  double max_error_px = 6.0;  // inlier threshold on the reprojection error
  double confidence = 0.999;
  int max_iterations = 1000;
  int min_inliers = 12;  // fewer: no pose
  int seed = 0;          // RANSAC's random state (the same inputs give the same pose)
  Status Validate() const;
};

struct PnpRansacResult {
  Rigid3d cam_from_world;
  std::vector<int> inliers;  // indices into the correspondences, ascending
};

// points_in_world[i] is seen at pixels[i] (undistorted, of a camera with these intrinsics; the
// baseline is ignored). nullopt with fewer than max(4, min_inliers) correspondences, when RANSAC
// finds no model, or when the model has fewer than min_inliers inliers. Options must validate.
std::optional<PnpRansacResult> EstimatePoseRansac(const std::vector<Eigen::Vector3d>& points_in_world,
                                                  const std::vector<Eigen::Vector2d>& pixels,
                                                  const optim::PinholeIntrinsics& intrinsics,
                                                  const PnpRansacOptions& options);

}  // namespace vloc
