#pragma once

// Geometry of keyframe pairs shared by the triangulation back-ends of BuildMap: keypoints as
// normalised rays, and the distance of a match to the epipolar line of the known poses.

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "vloc/camera/camera.h"
#include "vloc/features/types.h"
#include "vloc/geometry/rigid3d.h"

namespace vloc::internal {

// Normalised coordinates (x/z, y/z of the ray) of every keypoint, undistorted by its camera.
struct UndistortedKeyframe {
  std::vector<Eigen::Vector2d> normalized;
  std::vector<char> valid;  // ray in front of the camera
};

inline UndistortedKeyframe Undistort(const Camera& camera, const FeatureSet& features) {
  UndistortedKeyframe out;
  out.normalized.resize(features.size());
  out.valid.assign(features.size(), 0);
  for (size_t k = 0; k < features.size(); ++k) {
    const Eigen::Vector3d ray =
        camera.Unproject(Eigen::Vector2d(features.keypoints[k].x, features.keypoints[k].y));
    if (ray.z() > 1e-6 && ray.allFinite()) {
      out.normalized[k] = ray.head<2>() / ray.z();
      out.valid[k] = 1;
    }
  }
  return out;
}

// Distance in pixels (of a camera with focal length focal_px) of x_i to the epipolar line of
// x_j, for normalised points and essential = [t]x R of i_from_j; infinity when undefined.
inline double EpipolarDistancePx(const Eigen::Matrix3d& essential, const Eigen::Vector2d& x_j,
                                 const Eigen::Vector2d& x_i, double focal_px) {
  const Eigen::Vector3d line = essential * x_j.homogeneous();
  const double norm = line.head<2>().norm();
  if (!(norm > 0)) return std::numeric_limits<double>::infinity();
  return std::abs(x_i.homogeneous().dot(line)) / norm * focal_px;
}

}  // namespace vloc::internal
