#pragma once

// Triangulation of one 3D point from N >= 2 calibrated views.
//
// Inputs are cam_from_world poses and, per view, either normalised image coordinates (x, y) of a
// pinhole camera (the ray (x, y, 1) in the camera frame) or bearing rays in the camera frame (any
// non-zero length; e.g. from a fisheye unprojection). The returned point is in the world frame.
//
// - Linear (DLT): the homogeneous X, |X| = 1, minimising sum_i |b_i x (P_i X)|^2 with
//   P_i = [R_i | t_i] and unit bearings b_i (Hartley & Zisserman, "Multiple View Geometry", 2nd
//   ed., sec. 12.2; the cross product with the bearing replaces the rows x P3 - P1, y P3 - P2). It
//   is the smallest right singular vector of the 4x4 matrix sum_i P_i^T (I - b_i b_i^T) P_i. The
//   world frame is first centred and scaled on the camera centres, so large coordinates stay
//   conditioned. Algebraic, not reprojection, error: refine with a non-linear solver if needed.
// - Midpoint (two views): the midpoint of the shortest segment between the two rays
//   (Hartley & Sturm, "Triangulation", CVIU 68(2), 1997, sec. 5.3).
//
// The checks are reported as data (TriangulationResult), not errors: the parallax (the largest
// angle between any two rays, in degrees), cheirality (depth > 0 in every camera, depth measured
// along the observed ray: for normalised coordinates it has the sign of the camera z whenever the
// point reprojects near the observation, exactly so without noise) and the largest angle between an
// observed ray and the ray to the point.

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "vloc/geometry/rigid3d.h"
#include "vloc/util/status.h"

namespace vloc {

struct TriangulationOptions {
  // Points whose largest ray angle is below this are kLowParallax (depth poorly constrained).
  double min_parallax_deg = 1.0;
  // Points whose ray error (angle between an observed ray and the ray from that camera to the
  // point) exceeds this in some view are kLargeError. For a pinhole with focal length f px an error
  // of e px near the image centre is atan(e / f). Infinity disables the check.
  double max_ray_error_deg = std::numeric_limits<double>::infinity();

  // Both in degrees: min_parallax_deg in [0, 180), max_ray_error_deg > 0.
  Status Validate() const;
};

enum class TriangulationStatus {
  kSuccess,
  kDegenerate,    // the rays are parallel or the solution is at infinity; point_in_world unset
  kBehindCamera,  // some depth <= 0
  kLowParallax,   // parallax_deg < min_parallax_deg
  kLargeError,    // max_ray_error_deg exceeded
};
const char* TriangulationStatusName(TriangulationStatus status);

struct TriangulationResult {
  // The first failed check, in the order of the enum.
  TriangulationStatus status = TriangulationStatus::kDegenerate;
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();
  double parallax_deg = 0.0;       // largest angle between two rays, in [0, 180]
  bool in_front_of_all = false;    // cheirality: depth > 0 in every view
  double min_depth = 0.0;          // smallest depth along the observed rays (world units)
  double max_ray_error_deg = 0.0;  // largest ray error over the views, in [0, 180]

  bool ok() const { return status == TriangulationStatus::kSuccess; }
};

// Preconditions (VLOC_CHECK): as many rays as poses, at least 2, rays non-zero, options valid.
TriangulationResult TriangulateLinear(const std::vector<Rigid3d>& cams_from_world,
                                      const std::vector<Eigen::Vector3d>& rays_in_cam,
                                      const TriangulationOptions& options = {});
TriangulationResult TriangulateLinearNormalized(
    const std::vector<Rigid3d>& cams_from_world,
    const std::vector<Eigen::Vector2d>& points_normalized,
    const TriangulationOptions& options = {});

// Preconditions (VLOC_CHECK): rays non-zero, options valid.
TriangulationResult TriangulateMidpoint(const Rigid3d& cam1_from_world,
                                        const Eigen::Vector3d& ray_in_cam1,
                                        const Rigid3d& cam2_from_world,
                                        const Eigen::Vector3d& ray_in_cam2,
                                        const TriangulationOptions& options = {});
TriangulationResult TriangulateMidpointNormalized(const Rigid3d& cam1_from_world,
                                                  const Eigen::Vector2d& point_normalized1,
                                                  const Rigid3d& cam2_from_world,
                                                  const Eigen::Vector2d& point_normalized2,
                                                  const TriangulationOptions& options = {});

// Fills parallax_deg, in_front_of_all, min_depth, max_ray_error_deg and status for a given point
// (e.g. after refinement). Same preconditions as TriangulateLinear.
TriangulationResult CheckTriangulatedPoint(const std::vector<Rigid3d>& cams_from_world,
                                           const std::vector<Eigen::Vector3d>& rays_in_cam,
                                           const Eigen::Vector3d& point_in_world,
                                           const TriangulationOptions& options = {});

}  // namespace vloc
