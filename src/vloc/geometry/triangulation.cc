#include "vloc/geometry/triangulation.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>

#include "vloc/util/check.h"

namespace vloc {
namespace {

constexpr double kRadToDeg = 57.295779513082320876798;
// Camera centres closer than this (relative to their distance from the origin, plus one) count as
// one centre: without a baseline the depth is unobservable.
constexpr double kMinRelativeBaseline = 1e-12;
// |homogeneous w| below this (of a unit solution vector) is a point at infinity.
constexpr double kMinHomogeneousW = 1e-12;
// Rays closer to parallel than this angle (radians) have no closest point.
constexpr double kMinRayAngle = 1e-12;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return kRadToDeg * std::atan2(a.cross(b).norm(), a.dot(b));
}

Eigen::Vector3d CentreInWorld(const Rigid3d& cam_from_world) {
  return -(cam_from_world.rotation.conjugate() * cam_from_world.translation);
}

void CheckInputs(const std::vector<Rigid3d>& cams_from_world,
                 const std::vector<Eigen::Vector3d>& rays_in_cam,
                 const TriangulationOptions& options) {
  VLOC_CHECK_EQ(cams_from_world.size(), rays_in_cam.size());
  VLOC_CHECK_GE(cams_from_world.size(), 2u) << "triangulation needs two views";
  for (const Eigen::Vector3d& ray : rays_in_cam) {
    VLOC_CHECK(ray.squaredNorm() > 0.0) << "zero-length ray";
  }
  const Status status = options.Validate();
  VLOC_CHECK(status.ok()) << status.ToString();
}

// True when every camera centre coincides with the first (pure rotation: no baseline).
bool CentresCoincide(const std::vector<Rigid3d>& cams_from_world) {
  const Eigen::Vector3d first = CentreInWorld(cams_from_world.front());
  for (const Rigid3d& cam_from_world : cams_from_world) {
    const Eigen::Vector3d centre = CentreInWorld(cam_from_world);
    if ((centre - first).norm() > kMinRelativeBaseline * (1.0 + first.norm())) return false;
  }
  return true;
}

std::vector<Eigen::Vector3d> RaysFromNormalized(const std::vector<Eigen::Vector2d>& points) {
  std::vector<Eigen::Vector3d> rays;
  rays.reserve(points.size());
  for (const Eigen::Vector2d& point : points) rays.push_back(point.homogeneous());
  return rays;
}

TriangulationResult Degenerate() { return {}; }

}  // namespace

Status TriangulationOptions::Validate() const {
  if (!(min_parallax_deg >= 0.0 && min_parallax_deg < 180.0)) {
    return InvalidArgument("triangulation: min_parallax_deg must be in [0, 180), got " +
                           std::to_string(min_parallax_deg));
  }
  if (!(max_ray_error_deg > 0.0)) {
    return InvalidArgument("triangulation: max_ray_error_deg must be > 0, got " +
                           std::to_string(max_ray_error_deg));
  }
  return Status::Ok();
}

const char* TriangulationStatusName(TriangulationStatus status) {
  switch (status) {
    case TriangulationStatus::kSuccess:
      return "success";
    case TriangulationStatus::kDegenerate:
      return "degenerate";
    case TriangulationStatus::kBehindCamera:
      return "behind camera";
    case TriangulationStatus::kLowParallax:
      return "low parallax";
    case TriangulationStatus::kLargeError:
      return "large error";
  }
  return "unknown";
}

TriangulationResult CheckTriangulatedPoint(const std::vector<Rigid3d>& cams_from_world,
                                           const std::vector<Eigen::Vector3d>& rays_in_cam,
                                           const Eigen::Vector3d& point_in_world,
                                           const TriangulationOptions& options) {
  CheckInputs(cams_from_world, rays_in_cam, options);
  TriangulationResult result;
  result.point_in_world = point_in_world;
  result.min_depth = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector3d> rays_in_world;
  rays_in_world.reserve(rays_in_cam.size());
  for (size_t i = 0; i < cams_from_world.size(); ++i) {
    const Eigen::Vector3d ray = rays_in_cam[i].normalized();
    const Eigen::Vector3d point_in_cam = cams_from_world[i] * point_in_world;
    result.min_depth = std::min(result.min_depth, ray.dot(point_in_cam));
    // A point at the centre has no direction: count it as the worst error.
    const double error_deg = point_in_cam.squaredNorm() > 0.0 ? AngleDeg(ray, point_in_cam) : 180.0;
    result.max_ray_error_deg = std::max(result.max_ray_error_deg, error_deg);
    rays_in_world.push_back(cams_from_world[i].rotation.conjugate() * ray);
  }
  for (size_t i = 0; i < rays_in_world.size(); ++i) {
    for (size_t j = i + 1; j < rays_in_world.size(); ++j) {
      result.parallax_deg =
          std::max(result.parallax_deg, AngleDeg(rays_in_world[i], rays_in_world[j]));
    }
  }
  result.in_front_of_all = result.min_depth > 0.0;
  if (!result.in_front_of_all) {
    result.status = TriangulationStatus::kBehindCamera;
  } else if (result.parallax_deg < options.min_parallax_deg) {
    result.status = TriangulationStatus::kLowParallax;
  } else if (result.max_ray_error_deg > options.max_ray_error_deg) {
    result.status = TriangulationStatus::kLargeError;
  } else {
    result.status = TriangulationStatus::kSuccess;
  }
  return result;
}

TriangulationResult TriangulateLinear(const std::vector<Rigid3d>& cams_from_world,
                                      const std::vector<Eigen::Vector3d>& rays_in_cam,
                                      const TriangulationOptions& options) {
  CheckInputs(cams_from_world, rays_in_cam, options);
  if (CentresCoincide(cams_from_world)) return Degenerate();

  // Normalise the world frame: X = centre + spread * X', with centre and spread the mean of the
  // camera centres and their mean distance to it. Then R X + t = spread * (R X' + t'),
  // t' = (R centre + t) / spread, and the rows of each view are [b]_x [R | t'].
  const size_t num_views = cams_from_world.size();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Rigid3d& cam_from_world : cams_from_world) centre += CentreInWorld(cam_from_world);
  centre /= static_cast<double>(num_views);
  double spread = 0.0;
  for (const Rigid3d& cam_from_world : cams_from_world) {
    spread += (CentreInWorld(cam_from_world) - centre).norm();
  }
  spread /= static_cast<double>(num_views);

  // sum_i |[b_i]_x P_i X|^2 = X^T (sum_i P_i^T (I - b_i b_i^T) P_i) X for unit b_i: the 4x4
  // normal matrix keeps the solve fixed-size (one small SVD for any N).
  Eigen::Matrix4d normal_matrix = Eigen::Matrix4d::Zero();
  for (size_t i = 0; i < num_views; ++i) {
    const Rigid3d& cam_from_world = cams_from_world[i];
    Matrix3x4d projection;
    projection.leftCols<3>() = cam_from_world.rotation.toRotationMatrix();
    projection.col(3) = (cam_from_world * centre) / spread;
    const Eigen::Vector3d ray = rays_in_cam[i].normalized();
    const Matrix3x4d rows = projection - ray * (ray.transpose() * projection);
    normal_matrix += rows.transpose() * rows;
  }
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(normal_matrix, Eigen::ComputeFullV);
  const Eigen::Vector4d homogeneous = svd.matrixV().col(3);
  if (std::abs(homogeneous(3)) < kMinHomogeneousW) return Degenerate();
  const Eigen::Vector3d point_in_world = centre + spread * homogeneous.head<3>() / homogeneous(3);
  return CheckTriangulatedPoint(cams_from_world, rays_in_cam, point_in_world, options);
}

TriangulationResult TriangulateLinearNormalized(
    const std::vector<Rigid3d>& cams_from_world,
    const std::vector<Eigen::Vector2d>& points_normalized, const TriangulationOptions& options) {
  return TriangulateLinear(cams_from_world, RaysFromNormalized(points_normalized), options);
}

TriangulationResult TriangulateMidpoint(const Rigid3d& cam1_from_world,
                                        const Eigen::Vector3d& ray_in_cam1,
                                        const Rigid3d& cam2_from_world,
                                        const Eigen::Vector3d& ray_in_cam2,
                                        const TriangulationOptions& options) {
  const std::vector<Rigid3d> cams_from_world = {cam1_from_world, cam2_from_world};
  const std::vector<Eigen::Vector3d> rays_in_cam = {ray_in_cam1, ray_in_cam2};
  CheckInputs(cams_from_world, rays_in_cam, options);
  if (CentresCoincide(cams_from_world)) return Degenerate();

  // Closest points c1 + l1 d1 and c2 + l2 d2 on the two (unit-direction) lines: the normal
  // equations of min |c1 - c2 + l1 d1 - l2 d2|^2, with 1 - (d1.d2)^2 = |d1 x d2|^2.
  const Eigen::Vector3d c1 = CentreInWorld(cam1_from_world);
  const Eigen::Vector3d c2 = CentreInWorld(cam2_from_world);
  const Eigen::Vector3d d1 = cam1_from_world.rotation.conjugate() * ray_in_cam1.normalized();
  const Eigen::Vector3d d2 = cam2_from_world.rotation.conjugate() * ray_in_cam2.normalized();
  const double sin2 = d1.cross(d2).squaredNorm();
  if (sin2 < kMinRayAngle * kMinRayAngle) return Degenerate();
  const Eigen::Vector3d offset = c1 - c2;
  const double cos12 = d1.dot(d2);
  const double depth1 = (cos12 * d2.dot(offset) - d1.dot(offset)) / sin2;
  const double depth2 = (d2.dot(offset) - cos12 * d1.dot(offset)) / sin2;
  const Eigen::Vector3d point_in_world = 0.5 * (c1 + depth1 * d1 + c2 + depth2 * d2);
  return CheckTriangulatedPoint(cams_from_world, rays_in_cam, point_in_world, options);
}

TriangulationResult TriangulateMidpointNormalized(const Rigid3d& cam1_from_world,
                                                  const Eigen::Vector2d& point_normalized1,
                                                  const Rigid3d& cam2_from_world,
                                                  const Eigen::Vector2d& point_normalized2,
                                                  const TriangulationOptions& options) {
  return TriangulateMidpoint(cam1_from_world, point_normalized1.homogeneous(), cam2_from_world,
                             point_normalized2.homogeneous(), options);
}

}  // namespace vloc
