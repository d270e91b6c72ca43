#include "vloc/mapping/keyframe_pairs.h"

#include <algorithm>
#include <cmath>

namespace vloc {

Status KeyframePairOptions::Validate() const {
  if (window < 1) return InvalidArgument("map build: association_window must be >= 1");
  if (!(overlap_distance_m >= 0)) return InvalidArgument("map build: overlap_distance_m must be >= 0");
  if (!(overlap_angle_deg >= 0 && overlap_angle_deg <= 180))
    return InvalidArgument("map build: overlap_angle_deg must be in [0, 180]");
  if (max_overlap_pairs < 0) return InvalidArgument("map build: max_overlap_pairs must be >= 0");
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
      std::vector<std::pair<double, int>> partners;  // (squared distance, keyframe)
      for (int j = 0; j < n; ++j) {
        if (j == i || (recording_of(i) == recording_of(j) && std::abs(i - j) <= options.window)) {
          continue;  // a window pair (or near enough in time to be one)
        }
        const double squared = (centers[i] - centers[j]).squaredNorm();
        if (squared <= max_squared && axes[i].dot(axes[j]) >= min_cos) partners.emplace_back(squared, j);
      }
      std::sort(partners.begin(), partners.end());
      if (options.max_overlap_pairs > 0 && static_cast<int>(partners.size()) > options.max_overlap_pairs) {
        partners.resize(options.max_overlap_pairs);
      }
      for (const auto& [squared, j] : partners) pairs.emplace_back(std::min(i, j), std::max(i, j));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

}  // namespace vloc
