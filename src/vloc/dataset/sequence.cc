#include "vloc/dataset/sequence.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vloc/dataset/depth.h"
#include "vloc/dataset/image_file.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

std::string SizeString(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// Decodes an image and checks its size; `flags` are cv::imread flags.
Result<cv::Mat> ReadImage(const std::string& path, int flags, int width, int height) {
  VLOC_ASSIGN_OR_RETURN(cv::Mat image, ReadImageFile(path, flags));
  if (image.cols != width || image.rows != height) {
    return InvalidArgument(path + ": image is " + SizeString(image.cols, image.rows) +
                           ", expected " + SizeString(width, height) + " from the calibration");
  }
  return image;
}

Result<cv::Mat> ReadIntensityImage(const std::string& path, int width, int height) {
  VLOC_ASSIGN_OR_RETURN(cv::Mat image, ReadImage(path, cv::IMREAD_ANYCOLOR, width, height));
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    return InvalidArgument(path + ": expected an 8-bit gray or colour image");
  }
  return image;
}

}  // namespace

const char* SensorTypeName(SensorType sensor) {
  switch (sensor) {
    case SensorType::kMono:
      return "mono";
    case SensorType::kStereo:
      return "stereo";
    case SensorType::kRgbd:
      return "rgbd";
  }
  return "unknown";
}

Result<SensorType> ParseSensorTypeName(const std::string& name) {
  for (const SensorType s : {SensorType::kMono, SensorType::kStereo, SensorType::kRgbd}) {
    if (name == SensorTypeName(s)) return s;
  }
  return InvalidArgument("unknown sensor '" + name + "' (expected mono, stereo or rgbd)");
}

const char* SequenceFormatName(SequenceFormat format) {
  switch (format) {
    case SequenceFormat::kAuto:
      return "auto";
    case SequenceFormat::kEuroc:
      return "euroc";
    case SequenceFormat::kKitti:
      return "kitti";
    case SequenceFormat::kTum:
      return "tum";
    case SequenceFormat::kFourSeasons:
      return "4seasons";
    case SequenceFormat::kVloc:
      return "vloc";
  }
  return "unknown";
}

Result<SequenceFormat> ParseSequenceFormatName(const std::string& name) {
  for (const SequenceFormat f :
       {SequenceFormat::kAuto, SequenceFormat::kEuroc, SequenceFormat::kKitti, SequenceFormat::kTum,
        SequenceFormat::kFourSeasons, SequenceFormat::kVloc}) {
    if (name == SequenceFormatName(f)) return f;
  }
  return InvalidArgument("unknown sequence format '" + name +
                         "' (expected auto, euroc, kitti, tum, 4seasons or vloc)");
}

Result<Sequence> Sequence::Create(SequenceInfo info, SequenceCalibration calibration,
                                  std::vector<FrameRecord> frames, Trajectory reference_poses,
                                  std::optional<StereoRectifier> rectifier,
                                  std::optional<ImageRemap> undistortion) {
  const std::string where = info.directory.empty() ? info.name : info.directory;
  const Status camera_status = calibration.camera.Validate();
  if (!camera_status.ok()) return camera_status.WithContext(where + ": calibration");
  if (info.sensor == SensorType::kStereo) {
    if (!(calibration.baseline_m > 0.0) || !std::isfinite(calibration.baseline_m)) {
      return InvalidArgument(where + ": stereo baseline must be > 0, got " +
                             std::to_string(calibration.baseline_m));
    }
    const Status right_status = calibration.right_camera.Validate();
    if (!right_status.ok()) return right_status.WithContext(where + ": right camera");
  }
  if (info.sensor == SensorType::kRgbd &&
      (!(calibration.depth_scale > 0.0) || !std::isfinite(calibration.depth_scale))) {
    return InvalidArgument(where + ": depth scale must be > 0, got " +
                           std::to_string(calibration.depth_scale));
  }
  if (rectifier.has_value() && !calibration.raw_rig.has_value()) {
    return InvalidArgument(where + ": a rectifier needs the raw stereo rig");
  }
  if (undistortion.has_value()) {
    const ImageRemap& maps = *undistortion;
    if (rectifier.has_value() || info.sensor == SensorType::kStereo ||
        maps.map_x.type() != CV_32FC1 || maps.map_y.type() != CV_32FC1 ||
        maps.map_x.size() != maps.map_y.size() || maps.map_x.cols != calibration.camera.width() ||
        maps.map_x.rows != calibration.camera.height()) {
      return InvalidArgument(where + ": undistortion maps do not match the camera");
    }
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& frame = frames[i];
    if (frame.left_path.empty())
      return InvalidArgument(where + ": frame " + std::to_string(i) + " has no image");
    if (info.sensor == SensorType::kStereo && frame.right_path.empty()) {
      return InvalidArgument(where + ": stereo frame " + std::to_string(i) + " has no right image");
    }
    if (info.sensor == SensorType::kRgbd && frame.depth_path.empty()) {
      return InvalidArgument(where + ": RGB-D frame " + std::to_string(i) + " has no depth image");
    }
    if (i > 0 && frame.timestamp_s < frames[i - 1].timestamp_s) {
      return InvalidArgument(where + ": frame " + std::to_string(i) + " is earlier than frame " +
                             std::to_string(i - 1));
    }
  }
  Sequence sequence;
  sequence.info_ = std::move(info);
  sequence.calibration_ = std::move(calibration);
  sequence.frames_ = std::move(frames);
  sequence.reference_poses_ = std::move(reference_poses);
  sequence.rectifier_ = std::move(rectifier);
  sequence.undistortion_ = std::move(undistortion);
  return sequence;
}

const FrameRecord& Sequence::frame_record(size_t index) const {
  VLOC_CHECK(index < frames_.size()) << "frame " << index << " of " << frames_.size();
  return frames_[index];
}

double Sequence::duration_s() const {
  return frames_.size() < 2 ? 0.0 : frames_.back().timestamp_s - frames_.front().timestamp_s;
}

double Sequence::median_fps() const {
  if (frames_.size() < 2) return 0.0;
  std::vector<double> intervals;
  intervals.reserve(frames_.size() - 1);
  for (size_t i = 1; i < frames_.size(); ++i) {
    intervals.push_back(frames_[i].timestamp_s - frames_[i - 1].timestamp_s);
  }
  const auto middle = intervals.begin() + static_cast<std::ptrdiff_t>(intervals.size() / 2);
  std::nth_element(intervals.begin(), middle, intervals.end());
  return *middle > 0.0 ? 1.0 / *middle : 0.0;
}

std::optional<Rigid3d> Sequence::ReferencePoseAt(size_t index, double max_time_difference_s) const {
  return NearestPose(reference_poses_, timestamp_s(index), max_time_difference_s);
}

size_t Sequence::NumFramesWithReferencePose(double max_time_difference_s) const {
  size_t count = 0;
  for (size_t i = 0; i < frames_.size(); ++i) {
    if (ReferencePoseAt(i, max_time_difference_s).has_value()) ++count;
  }
  return count;
}

Result<Sequence> Sequence::BackAndForth(int passes) const {
  const std::string where = info_.directory.empty() ? info_.name : info_.directory;
  if (passes < 1) {
    return InvalidArgument(where + ": passes must be >= 1, got " + std::to_string(passes));
  }
  if (passes == 1) return *this;
  if (frames_.size() < 2) {
    return InvalidArgument(where + ": playing back and forth needs at least two frames");
  }
  const size_t n = frames_.size();
  Sequence played = *this;
  played.frames_.clear();
  played.reference_poses_.clear();
  played.frames_.reserve(n + static_cast<size_t>(passes - 1) * (n - 1));
  double timestamp_s = frames_.front().timestamp_s;
  size_t previous = 0;
  const auto play = [&](size_t index) {
    if (!played.frames_.empty()) {
      timestamp_s += std::abs(frames_[index].timestamp_s - frames_[previous].timestamp_s);
    }
    FrameRecord record = frames_[index];
    record.timestamp_s = timestamp_s;
    played.frames_.push_back(std::move(record));
    if (const std::optional<Rigid3d> pose = ReferencePoseAt(index)) {
      played.reference_poses_.push_back({timestamp_s, *pose});
    }
    previous = index;
  };
  for (size_t i = 0; i < n; ++i) play(i);
  for (int pass = 1; pass < passes; ++pass) {
    const bool backward = pass % 2 == 1;
    for (size_t k = 1; k < n; ++k) play(backward ? n - 1 - k : k);
  }
  return played;
}

Result<Frame> Sequence::LoadFrame(size_t index) const {
  const FrameRecord& record = frame_record(index);
  Frame frame;
  frame.index = index;
  frame.timestamp_s = record.timestamp_s;
  // Raw images have the raw cameras' size when they are rectified here.
  const Camera& left_raw = rectifier_ ? calibration_.raw_rig->left : calibration_.camera;
  VLOC_ASSIGN_OR_RETURN(cv::Mat left,
                        ReadIntensityImage(record.left_path, left_raw.width(), left_raw.height()));
  if (info_.sensor == SensorType::kStereo) {
    const Camera& right_raw = rectifier_ ? calibration_.raw_rig->right : calibration_.right_camera;
    VLOC_ASSIGN_OR_RETURN(cv::Mat right, ReadIntensityImage(record.right_path, right_raw.width(),
                                                            right_raw.height()));
    if (rectifier_) {
      rectifier_->Rectify(left, right, &frame.left, &frame.right);
    } else {
      frame.left = std::move(left);
      frame.right = std::move(right);
    }
  } else if (undistortion_) {
    cv::remap(left, frame.left, undistortion_->map_x, undistortion_->map_y, cv::INTER_LINEAR,
              cv::BORDER_CONSTANT);
  } else {
    frame.left = std::move(left);
  }
  if (info_.sensor == SensorType::kRgbd) {
    VLOC_ASSIGN_OR_RETURN(const cv::Mat raw,
                          ReadImage(record.depth_path, cv::IMREAD_ANYDEPTH,
                                    calibration_.camera.width(), calibration_.camera.height()));
    if (raw.type() != CV_16UC1) {
      return InvalidArgument(record.depth_path + ": depth image must be 16-bit, 1 channel");
    }
    cv::Mat raw_in_cam = raw;
    if (undistortion_) {
      cv::remap(raw, raw_in_cam, undistortion_->map_x, undistortion_->map_y, cv::INTER_NEAREST,
                cv::BORDER_CONSTANT, cv::Scalar(0));
    }
    Result<cv::Mat> depth = DepthToMeters(raw_in_cam, calibration_.depth_scale);
    if (!depth.ok()) return depth.status().WithContext(record.depth_path);
    frame.depth = std::move(depth).value();
  }
  return frame;
}

}  // namespace vloc
