#pragma once

// A trajectory: timestamped camera poses. Poses are world_from_cam (camera-to-world), the
// convention of the TUM, EuRoC and KITTI files; "world" is whatever frame the source uses
// (the motion-capture frame, the map, or the first camera of an odometry run).

#include <optional>
#include <vector>

#include "vloc/geometry/rigid3d.h"

namespace vloc {

struct StampedPose {
  double timestamp_s = 0.0;
  Rigid3d world_from_cam;
};

using Trajectory = std::vector<StampedPose>;

// The pose of `by_time` (ordered by timestamp) nearest `timestamp_s` (the earlier of two equally
// near), if within `max_difference_s`.
std::optional<Rigid3d> NearestPose(const Trajectory& by_time, double timestamp_s,
                                   double max_difference_s);

}  // namespace vloc
