#include "vloc/tracking/tracking_frame.h"

#include <future>

#include <opencv2/imgproc.hpp>

#include <string>
#include <utility>

#include "vloc/util/timer.h"

namespace vloc::tracking {

optim::PixelObservation TrackingFrame::Observation(size_t i) const {
  const Keypoint& kp = features.keypoints[i];
  optim::PixelObservation observation;
  observation.pixel = Eigen::Vector2d(kp.x, kp.y);
  observation.right_u = has_depth(i) ? right_u[i] : -1.0;
  observation.sigma_px = kp.scale;
  return observation;
}

optim::PixelObservation TrackingFrame::DetectedObservation(size_t i) const {
  optim::PixelObservation observation = Observation(i);
  const cv::Point2f& detected = detected_pixels[i];
  // The disparity u - u_right stays that of the depth.
  if (observation.is_stereo()) observation.right_u += detected.x - observation.pixel.x();
  observation.pixel = Eigen::Vector2d(detected.x, detected.y);
  return observation;
}

Eigen::Vector3d TrackingFrame::PointInCam(size_t i,
                                          const optim::PinholeIntrinsics& intrinsics) const {
  const Keypoint& kp = features.keypoints[i];
  const double z = depth_m[i];
  return {(kp.x - intrinsics.cx) * z / intrinsics.fx, (kp.y - intrinsics.cy) * z / intrinsics.fy,
          z};
}

Status FrameBuilderOptions::Validate() const {
  VLOC_RETURN_IF_ERROR(orb.Validate());
  VLOC_RETURN_IF_ERROR(stereo.Validate());
  if (right_num_features < 0) return InvalidArgument("frame: right_num_features must be >= 0");
  if (!(rgbd_virtual_baseline_m > 0.0) || !(close_depth_baselines > 0.0)) {
    return InvalidArgument("frame: rgbd_virtual_baseline_m and close_depth_baselines must be > 0");
  }
  if (!(min_depth_m > 0.0) || !(max_depth_m > min_depth_m)) {
    return InvalidArgument("frame: need 0 < min_depth_m < max_depth_m");
  }
  if (!(grid_cell_px > 0.0F)) return InvalidArgument("frame: grid_cell_px must be > 0");
  if (!(rolling_shutter_readout_ms < 1000.0)) {
    return InvalidArgument("frame: rolling_shutter_readout_ms must be < 1000 (< 0: calibration)");
  }
  return Status::Ok();
}

FrameBuilder::FrameBuilder(const FrameBuilderOptions& options, const TrackingCamera& camera,
                           OrbExtractor left, OrbExtractor right)
    : options_(options),
      camera_(camera),
      left_extractor_(std::move(left)),
      right_extractor_(std::move(right)) {}

Result<FrameBuilder> FrameBuilder::Create(const FrameBuilderOptions& options,
                                          const SequenceCalibration& calibration,
                                          SensorType sensor) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  if (sensor == SensorType::kMono) {
    return InvalidArgument("tracking: mono sequences are not supported (stereo or RGB-D needed)");
  }
  const Camera& cam = calibration.camera;
  if (cam.model() != CameraModelId::kPinhole) {
    return InvalidArgument(std::string("tracking: needs a rectified/undistorted pinhole camera, got ") +
                           cam.model_name());
  }
  VLOC_RETURN_IF_ERROR(cam.Validate());
  TrackingCamera camera;
  camera.sensor = sensor;
  camera.width = cam.width();
  camera.height = cam.height();
  camera.intrinsics.fx = cam.fx();
  camera.intrinsics.fy = cam.fy();
  camera.intrinsics.cx = cam.cx();
  camera.intrinsics.cy = cam.cy();
  if (sensor == SensorType::kStereo) {
    if (!(calibration.baseline_m > 0.0)) {
      return InvalidArgument("tracking: stereo calibration without a positive baseline");
    }
    camera.intrinsics.baseline_m = calibration.baseline_m;
  } else {
    camera.intrinsics.baseline_m = options.rgbd_virtual_baseline_m;
  }
  camera.close_depth_m = options.close_depth_baselines * camera.intrinsics.baseline_m;
  camera.rolling_shutter_readout_s = options.rolling_shutter_readout_ms >= 0.0
                                         ? options.rolling_shutter_readout_ms / 1000.0
                                         : calibration.rolling_shutter_readout_s;
  VLOC_ASSIGN_OR_RETURN(OrbExtractor left, OrbExtractor::Create(options.orb));
  OrbExtractorOptions right_options = options.orb;
  if (options.right_num_features > 0) right_options.num_features = options.right_num_features;
  VLOC_ASSIGN_OR_RETURN(OrbExtractor right, OrbExtractor::Create(right_options));
  return FrameBuilder(options, camera, std::move(left), std::move(right));
}

namespace {

cv::Mat ToGray(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat gray;
  cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

}  // namespace

Result<TrackingFrame> FrameBuilder::Build(const Frame& frame, FrameTimings* timings) const {
  const cv::Size size(camera_.width, camera_.height);
  if (frame.left.empty() || frame.left.size() != size) {
    return InvalidArgument("frame " + std::to_string(frame.index) + ": image size differs from " +
                           "the calibration's");
  }
  TrackingFrame out;
  out.index = frame.index;
  out.timestamp_s = frame.timestamp_s;
  FrameTimings local_timings;
  const bool stereo = camera_.sensor == SensorType::kStereo;
  if (stereo && (frame.right.empty() || frame.right.size() != size)) {
    return InvalidArgument("frame " + std::to_string(frame.index) +
                           ": stereo frame without a right image of the calibration's size");
  }
  Stopwatch watch;
  const cv::Mat left_gray = ToGray(frame.left);
  const cv::Mat right_gray = stereo ? ToGray(frame.right) : cv::Mat();
  // The right image's ORB runs beside the left one's (as ORB-SLAM does): the extractors are
  // independent and Extract is const, so the two share nothing.
  std::future<Result<FeatureSet>> right_features;
  if (stereo) {
    right_features = std::async(options_.parallel_stereo_extraction ? std::launch::async
                                                                     : std::launch::deferred,
                                [this, &right_gray] { return right_extractor_.Extract(right_gray); });
  }
  Result<FeatureSet> left_features = left_extractor_.Extract(left_gray);
  Result<FeatureSet> right_result = stereo ? right_features.get() : Result<FeatureSet>(FeatureSet());
  VLOC_ASSIGN_OR_RETURN(out.features, std::move(left_features));
  local_timings.extraction_ms = watch.ElapsedMs();
  const size_t n = out.features.size();
  out.right_u.assign(n, -1.0F);
  out.depth_m.assign(n, 0.0F);

  if (stereo) {
    VLOC_ASSIGN_OR_RETURN(const FeatureSet right, std::move(right_result));
    watch.Restart();
    if (n > 0) {
      VLOC_ASSIGN_OR_RETURN(StereoMatchResult stereo,
                            MatchStereo(left_gray, right_gray, out.features, right,
                                        camera_.intrinsics.fx, camera_.intrinsics.baseline_m,
                                        options_.stereo));
      out.right_u = std::move(stereo.right_u);
      out.depth_m = std::move(stereo.depth_m);
    }
    local_timings.stereo_ms = watch.ElapsedMs();
  } else {
    if (frame.depth.empty() || frame.depth.size() != size || frame.depth.type() != CV_32FC1) {
      return InvalidArgument("frame " + std::to_string(frame.index) +
                             ": RGB-D frame without a CV_32FC1 depth image of the image's size");
    }
    watch.Restart();
    const double bf = camera_.intrinsics.fx * camera_.intrinsics.baseline_m;
    for (size_t i = 0; i < n; ++i) {
      const Keypoint& kp = out.features.keypoints[i];
      const int u = static_cast<int>(std::lround(kp.x));
      const int v = static_cast<int>(std::lround(kp.y));
      if (u < 0 || v < 0 || u >= size.width || v >= size.height) continue;
      const float z = frame.depth.at<float>(v, u);
      if (!(z >= options_.min_depth_m && z <= options_.max_depth_m)) continue;
      out.depth_m[i] = z;
      out.right_u[i] = static_cast<float>(kp.x - bf / z);
    }
    local_timings.stereo_ms = watch.ElapsedMs();
  }
  out.grid = std::make_shared<const KeypointGrid>(out.features.keypoints, options_.grid_cell_px);
  out.point_ids.assign(n, PointId());
  out.level_sigma.resize(left_extractor_.options().num_levels);
  for (int l = 0; l < left_extractor_.options().num_levels; ++l) {
    out.level_sigma[l] = left_extractor_.LevelScale(l);
  }
  if (timings != nullptr) *timings = local_timings;
  return out;
}

double RowTime(const TrackingCamera& camera, double y) {
  return (y - camera.intrinsics.cy) * camera.rolling_shutter_readout_s / camera.height;
}

std::optional<Eigen::Vector2d> CompensatedPixel(const TrackingCamera& camera,
                                                const Eigen::Vector3d& angular_velocity,
                                                const cv::Point2f& detected) {
  const optim::PinholeIntrinsics& k = camera.intrinsics;
  const double tau = RowTime(camera, detected.y);
  // The ray seen at time t + tau, in the camera at t.
  const Eigen::Vector3d ray =
      ExpSO3(-tau * angular_velocity) *
      Eigen::Vector3d((detected.x - k.cx) / k.fx, (detected.y - k.cy) / k.fy, 1.0);
  if (!(ray.z() > 1e-6)) return std::nullopt;
  return Eigen::Vector2d(k.fx * ray.x() / ray.z() + k.cx, k.fy * ray.y() / ray.z() + k.cy);
}

void CompensateRollingShutter(const TrackingCamera& camera,
                              const Eigen::Vector3d& angular_velocity, TrackingFrame* frame) {
  if (!(camera.rolling_shutter_readout_s > 0.0) || frame->size() == 0) return;
  const optim::PinholeIntrinsics& k = camera.intrinsics;
  const double bf = k.fx * k.baseline_m;
  frame->angular_velocity = angular_velocity;
  if (frame->detected_pixels.size() != frame->size()) {
    frame->detected_pixels.resize(frame->size());
    for (size_t i = 0; i < frame->size(); ++i) {
      frame->detected_pixels[i] = {frame->features.keypoints[i].x, frame->features.keypoints[i].y};
    }
  }
  for (size_t i = 0; i < frame->size(); ++i) {
    Keypoint& kp = frame->features.keypoints[i];
    const std::optional<Eigen::Vector2d> pixel =
        CompensatedPixel(camera, angular_velocity, frame->detected_pixels[i]);
    if (!pixel) continue;
    kp.x = static_cast<float>(pixel->x());
    kp.y = static_cast<float>(pixel->y());
    if (frame->has_depth(i)) frame->right_u[i] = static_cast<float>(kp.x - bf / frame->depth_m[i]);
  }
  if (frame->grid != nullptr) {
    frame->grid = std::make_shared<const KeypointGrid>(frame->features.keypoints,
                                                       frame->grid->cell_size_px());
  }
}

}  // namespace vloc::tracking
