#include "vloc/mapping/keyframe_pairs.h"

#include <algorithm>
#include <cmath>

namespace vloc {

Status KeyframePairOptions::Validate() const {
  if (window < 1) return InvalidArgument("map build: association_window must be >= 1");
  if (!(overlap_distance_m >= 0)) return InvalidArgument("map build: overlap_distance_m must be >= 0");
  if (!(overlap_angle_deg >= 0 && overlap_angle_deg <= 180))
    return InvalidArgument("map build: overlap_angle_deg must be in [0, 180]");
  return Status::Ok();
}

std::vector<std::pair<int, int>> SelectKeyframePairs(const std::vector<Rigid3d>& cam_from_map,
                                                     const std::vector<int>& recording,
                                                     const KeyframePairOptions& options) {
  const int n = static_cast<int>(cam_from_map.size());
  auto recording_of = [&](int k) { return recording.empty() ? 0 : recording[k]; };
  std::vector<Eigen::Vector3d> centers(n), axes(n);
  for (int k = 0; k < n; ++k) {
    const Rigid3d map_from_cam = cam_from_map[k].Inverse();
    centers[k] = map_from_cam.translation;
    axes[k] = map_from_cam.rotation * Eigen::Vector3d::UnitZ();
  }
  std::vector<std::pair<int, int>> pairs;
  for (int j = 0; j < n; ++j) {
    int earlier = 0;
    for (int i = j - 1; i >= 0 && earlier < options.window; --i) {
      if (recording_of(i) != recording_of(j)) continue;
      pairs.emplace_back(i, j);
      ++earlier;
    }
  }
  if (options.overlap_distance_m > 0) {
    const double min_cos = std::cos(options.overlap_angle_deg * M_PI / 180.0);
    const double max_squared = options.overlap_distance_m * options.overlap_distance_m;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if ((centers[i] - centers[j]).squaredNorm() <= max_squared && axes[i].dot(axes[j]) >= min_cos) {
          pairs.emplace_back(i, j);
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

}  // namespace vloc
