#pragma once

// One frame as the tracker sees it: ORB features of the left (colour) image, a depth and a right
// image coordinate per keypoint, a grid for radius queries, and the associations found while
// tracking.
//
// Depth per keypoint comes from stereo matching on the rectified pair (stereo_matcher.h) or from
// the depth image (RGB-D). For RGB-D the right coordinate is that of a virtual stereo camera of
// baseline `virtual_baseline_m` (ORB-SLAM2's "bf" for RGB-D): u_right = u - fx * b / depth, so
// both sensors give the same stereo observations (u, v, u_right) to the optimiser.

#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <vector>

#include "vloc/dataset/sequence.h"
#include "vloc/features/orb_extractor.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/matching/keypoint_grid.h"
#include "vloc/optim/reprojection_costs.h"
#include "vloc/tracking/ids.h"
#include "vloc/tracking/stereo_matcher.h"
#include "vloc/util/status.h"

namespace vloc::tracking {

// The camera the tracker works with: rectified / undistorted pinhole, with the (virtual) baseline
// in intrinsics.baseline_m.
struct TrackingCamera {
  optim::PinholeIntrinsics intrinsics;
  int width = 0;
  int height = 0;
  SensorType sensor = SensorType::kRgbd;
  // Keypoints nearer than this (ORB-SLAM: 40 baselines) have a reliable depth ("close").
  double close_depth_m = 3.2;
  // Rolling shutter: seconds from the first image row to the last (0: global shutter). A frame's
  // pose is that of the row through the principal point.
  double rolling_shutter_readout_s = 0.0;
};

struct TrackingFrame {
  size_t index = 0;
  double timestamp_s = 0.0;
  FeatureSet features;
  std::vector<float> right_u;   // per keypoint; < 0: no depth
  std::vector<float> depth_m;   // per keypoint; <= 0: no depth
  std::shared_ptr<const KeypointGrid> grid;
  std::vector<float> level_sigma;  // sigma_px of an observation per octave (= scale)

  // Filled by tracking.
  Rigid3d cam_from_odom;
  std::vector<PointId> point_ids;  // per keypoint: the local map point matched to it, or invalid
  int num_tracked = 0;             // inlier associations after the last pose optimisation
  // Rolling shutter: the keypoint positions as detected, kept once CompensateRollingShutter has
  // moved the keypoints, and the angular velocity (rad/s, camera frame) they were moved with:
  // the prediction before tracking, the estimate after.
  std::vector<cv::Point2f> detected_pixels;
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();

  size_t size() const { return features.size(); }
  bool has_depth(size_t i) const { return depth_m[i] > 0.0F; }
  // Observation of keypoint i: stereo when it has a depth.
  optim::PixelObservation Observation(size_t i) const;
  // The same at the detected position (precondition: detected_pixels filled).
  optim::PixelObservation DetectedObservation(size_t i) const;
  // Back-projection of keypoint i with its depth, in the camera frame (precondition: has_depth).
  Eigen::Vector3d PointInCam(size_t i, const optim::PinholeIntrinsics& intrinsics) const;
};

// Rolling-shutter compensation for a rotating camera (rotation only: a hand-held or vehicle camera
// turns far more within a readout than it moves). Row v is exposed tau = (v - cy) / height *
// readout after the principal-point row; with the camera turning at `angular_velocity` (rad/s,
// in the camera frame: cam(t + tau) = Exp(angular_velocity * tau) * cam(t)), each keypoint is
// moved to where the frame's pose at the principal-point row would have seen it, its right
// coordinate follows (depth kept) and the grid is rebuilt. It always starts from the detected
// positions, so it may be called again with a better angular velocity. No-op for a global
// shutter.
void CompensateRollingShutter(const TrackingCamera& camera,
                              const Eigen::Vector3d& angular_velocity, TrackingFrame* frame);
// Seconds after the principal-point row at which image row y was exposed.
double RowTime(const TrackingCamera& camera, double y);
// One keypoint of CompensateRollingShutter: where the camera at the principal-point row's time
// would have seen the ray detected at `detected`; empty when that ray turns behind the camera.
std::optional<Eigen::Vector2d> CompensatedPixel(const TrackingCamera& camera,
                                                const Eigen::Vector3d& angular_velocity,
                                                const cv::Point2f& detected);

struct FrameTimings {
  double extraction_ms = 0.0;
  double stereo_ms = 0.0;  // stereo matching or depth lookup
};

struct FrameBuilderOptions {
  OrbExtractorOptions orb;                // left / colour image
  int right_num_features = 0;             // right image; 0: as orb.num_features
  StereoMatchOptions stereo;
  double rgbd_virtual_baseline_m = 0.08;  // ORB-SLAM2's TUM setting (bf = 40 at fx = 517)
  double close_depth_baselines = 40.0;    // close_depth_m = this * baseline
  double min_depth_m = 0.1;               // RGB-D depths outside [min, max] are ignored
  double max_depth_m = 10.0;
  // Rolling-shutter readout of the colour / left camera in milliseconds; < 0: the sequence
  // calibration's (TUM fr1: 20 ms, others 0).
  double rolling_shutter_readout_ms = -1.0;
  float grid_cell_px = 16.0F;
  bool parallel_stereo_extraction = true;  // right image's ORB on a second thread
  Status Validate() const;
};

class FrameBuilder {
 public:
  // The tracking camera from a sequence's calibration: stereo and RGB-D need a pinhole camera
  // (rectified / undistorted); mono sequences are not supported (kInvalidArgument).
  static Result<FrameBuilder> Create(const FrameBuilderOptions& options,
                                     const SequenceCalibration& calibration, SensorType sensor);

  // Extracts features, depth and the grid. Stereo frames need `right`, RGB-D frames `depth`
  // (CV_32FC1 metres); missing or mis-sized images give kInvalidArgument. A black or textureless
  // image gives a frame without features, not an error.
  Result<TrackingFrame> Build(const Frame& frame, FrameTimings* timings = nullptr) const;

  const TrackingCamera& camera() const { return camera_; }
  const OrbExtractor& extractor() const { return left_extractor_; }

 private:
  FrameBuilder(const FrameBuilderOptions& options, const TrackingCamera& camera,
               OrbExtractor left, OrbExtractor right);

  FrameBuilderOptions options_;
  TrackingCamera camera_;
  OrbExtractor left_extractor_;
  OrbExtractor right_extractor_;
};

}  // namespace vloc::tracking
