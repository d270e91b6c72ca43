#pragma once

// How a map point is seen by its observing keyframes: the unit mean of the directions from the
// point to the camera centres, the largest angle of a direction to that mean, the largest angle
// between two directions (parallax) and the range of distances. Shared by the map assembly and
// the built-in back-end's filters (map_builder.h).

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "vloc/mapping/triangulated_tracks.h"

namespace vloc::internal {

struct ViewingGeometry {
  bool ok = false;  // false: no observation, or the directions cancel out
  Eigen::Vector3d mean_direction = Eigen::Vector3d::Zero();
  double max_angle_rad = 0.0;
  double parallax_rad = 0.0;
  double min_distance_m = std::numeric_limits<double>::infinity();
  double max_distance_m = 0.0;
};

// centers: camera centres in the map frame, indexed by observation keyframe.
inline ViewingGeometry ComputeViewingGeometry(const Eigen::Vector3d& point_in_map,
                                              const std::vector<Eigen::Vector3d>& centers,
                                              const std::vector<TrackObservation>& observations) {
  ViewingGeometry g;
  std::vector<Eigen::Vector3d> directions;
  for (const TrackObservation& o : observations) {
    const Eigen::Vector3d d = centers[o.keyframe] - point_in_map;
    const double distance = d.norm();
    if (!(distance > 0)) continue;
    g.min_distance_m = std::min(g.min_distance_m, distance);
    g.max_distance_m = std::max(g.max_distance_m, distance);
    directions.push_back(d / distance);
    g.mean_direction += directions.back();
  }
  if (!(g.mean_direction.norm() > 0)) return g;
  g.mean_direction.normalize();
  for (size_t a = 0; a < directions.size(); ++a) {
    g.max_angle_rad = std::max(g.max_angle_rad, std::acos(std::clamp(directions[a].dot(g.mean_direction), -1.0, 1.0)));
    for (size_t b = a + 1; b < directions.size(); ++b) {
      g.parallax_rad = std::max(g.parallax_rad, std::acos(std::clamp(directions[a].dot(directions[b]), -1.0, 1.0)));
    }
  }
  g.ok = true;
  return g;
}

}  // namespace vloc::internal
