#include "vloc/geometry/trajectory.h"

#include <algorithm>
#include <cmath>

namespace vloc {

std::optional<Rigid3d> NearestPose(const Trajectory& by_time, double timestamp_s,
                                   double max_difference_s) {
  const auto after = std::lower_bound(
      by_time.begin(), by_time.end(), timestamp_s,
      [](const StampedPose& pose, double time) { return pose.timestamp_s < time; });
  const StampedPose* best = nullptr;
  if (after != by_time.end()) best = &*after;
  if (after != by_time.begin()) {
    const StampedPose* before = &*(after - 1);
    if (best == nullptr || timestamp_s - before->timestamp_s <= best->timestamp_s - timestamp_s) {
      best = before;
    }
  }
  if (best == nullptr || std::abs(best->timestamp_s - timestamp_s) > max_difference_s) {
    return std::nullopt;
  }
  return best->world_from_cam;
}

}  // namespace vloc
