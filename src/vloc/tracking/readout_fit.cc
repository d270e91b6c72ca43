#include "vloc/tracking/readout_fit.h"

#include <optional>
#include <vector>

namespace vloc::tracking {

ReadoutFit FitMapAtReadout(const LocalMap& map, const TrackingCamera& camera,
                           const KeyframeRates& rates, double readout_s,
                           const optim::BundleOptions& options) {
  ReadoutFit fit;
  if (map.keyframes().size() < 2) return fit;
  TrackingCamera at_readout = camera;
  at_readout.rolling_shutter_readout_s = readout_s;
  const double bf = camera.intrinsics.fx * camera.intrinsics.baseline_m;
  optim::BundleProblem problem;
  problem.intrinsics = camera.intrinsics;
  std::map<KeyframeId, int> keyframe_index;
  for (const auto& [id, kf] : map.keyframes()) {
    keyframe_index[id] = static_cast<int>(problem.keyframes.size());
    problem.keyframes.push_back({kf.cam_from_odom, problem.keyframes.empty()});  // oldest fixed
  }
  for (const auto& [pid, point] : map.points()) {
    if (point.NumObservations() < 2) continue;  // constrains no pose
    const int point_index = static_cast<int>(problem.points.size());
    problem.points.push_back({point.point_in_odom, false});
    for (const auto& [kid, keypoint] : point.observations) {
      const MapKeyframe& kf = *map.keyframe(kid);
      const Keypoint& key = kf.features.keypoints[keypoint];
      const cv::Point2f detected = kf.detected_pixels.empty()
                                       ? cv::Point2f(key.x, key.y)
                                       : kf.detected_pixels[keypoint];
      const auto rate = rates.find(kid);
      const std::optional<Eigen::Vector2d> pixel = CompensatedPixel(
          at_readout, rate != rates.end() ? rate->second : Eigen::Vector3d::Zero(), detected);
      if (!pixel) continue;
      optim::BundleObservation obs;
      obs.keyframe = keyframe_index[kid];
      obs.point = point_index;
      obs.observation.pixel = *pixel;
      // The right coordinate follows the keypoint, depth kept (as CompensateRollingShutter).
      obs.observation.right_u = kf.depth_m[keypoint] > 0.0F ? pixel->x() - bf / kf.depth_m[keypoint]
                                                            : -1.0;
      obs.observation.sigma_px = key.scale;
      problem.observations.push_back(obs);
    }
  }
  const optim::BundleResult result = optim::SolveBundle(problem, options);
  fit.residuals = result.residuals;
  fit.keyframes = static_cast<int>(problem.keyframes.size());
  fit.points = static_cast<int>(problem.points.size());
  return fit;
}

}  // namespace vloc::tracking
