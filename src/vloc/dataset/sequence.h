#pragma once

// Sequence: one recording as the readers (euroc_reader.h, kitti_reader.h, tum_reader.h,
// fourseasons_reader.h, vloc_format.h) return it. Only paths are stored; images are decoded on
// demand by LoadFrame(index), so opening a sequence is cheap and random access is possible.
//
// Frames of reference:
//  - "cam" is the camera of the images LoadFrame returns: for stereo sequences that is the
//    RECTIFIED left camera (the readers rectify raw stereo pairs on load), for RGB-D the colour
//    camera, for mono the only camera.
//  - reference_poses() are world_from_cam of that camera, in the frame of the dataset's ground
//    truth (motion capture for EuRoC/TUM, the first camera for KITTI, 4Seasons' visual world).
//  - Stereo (rectified): the right camera is the left one translated by +baseline_m along its
//    x axis, i.e. right_from_left = (I, (-baseline_m, 0, 0)); disparity = fx * baseline_m / z.
//
// Images: left/right are 8-bit, 1 channel (gray) or 3 channels (BGR) as stored on disk; depth
// is CV_32FC1 in metres with 0 = no measurement. A file that is missing, does not decode or has a
// size other than the calibration's gives a Status naming the file.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vloc/camera/camera.h"
#include "vloc/dataset/stereo_rectifier.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/geometry/trajectory.h"
#include "vloc/util/status.h"

namespace vloc {

enum class SensorType { kMono, kStereo, kRgbd };
const char* SensorTypeName(SensorType sensor);  // "mono", "stereo", "rgbd"
Result<SensorType> ParseSensorTypeName(const std::string& name);

enum class SequenceFormat { kAuto, kEuroc, kKitti, kTum, kFourSeasons, kVloc };
// "auto", "euroc", "kitti", "tum", "4seasons", "vloc".
const char* SequenceFormatName(SequenceFormat format);
Result<SequenceFormat> ParseSequenceFormatName(const std::string& name);

struct SequenceCalibration {
  // Camera of the images LoadFrame returns (left / colour). For rectified stereo: pinhole.
  Camera camera;
  // Stereo only: the right camera (equal to `camera` after rectification) and the baseline.
  Camera right_camera;
  double baseline_m = 0.0;
  // RGB-D only: raw 16-bit depth units per metre (TUM: 5000).
  double depth_scale = 0.0;
  // Rolling shutter of the (left / colour) camera: seconds from the exposure of the first image
  // row to that of the last, rows top to bottom; 0 for a global shutter.
  double rolling_shutter_readout_s = 0.0;
  // Stereo from raw images: rotation of the raw left camera into the rectified left camera
  // (point_in_cam = cam_from_raw_left * point_in_raw_left); identity when nothing is rectified.
  Rigid3d cam_from_raw_left;
  // Raw (unrectified) cameras and their extrinsics, for information (stereo from raw images).
  std::optional<StereoRig> raw_rig;
  // When the reader undistorts mono/RGB-D images itself (TUM: the Camera API has no k3): the
  // OpenCV distortion vector (k1 k2 p1 p2 k3) of the raw images, whose intrinsics equal
  // `camera`'s. Empty when images are used as stored.
  std::vector<double> raw_opencv_distortion;
};

// Undistortion of mono/RGB-D images: for each output pixel, the raw pixel to sample (CV_32FC1
// maps for cv::remap, the size of the output image). Intensity images are sampled bilinearly,
// depth nearest-neighbour (no mixing of depths across edges).
struct ImageRemap {
  cv::Mat map_x;
  cv::Mat map_y;
};

// One frame's files (absolute or relative to the working folder) and timestamp.
struct FrameRecord {
  double timestamp_s = 0.0;
  std::string left_path;
  std::string right_path;  // stereo only
  std::string depth_path;  // RGB-D only
};

struct Frame {
  size_t index = 0;
  double timestamp_s = 0.0;
  cv::Mat left;   // rectified for stereo
  cv::Mat right;  // stereo only, rectified
  cv::Mat depth;  // RGB-D only, CV_32FC1 metres
};

struct SequenceInfo {
  std::string name;       // e.g. the folder name
  std::string directory;  // folder the sequence was read from
  SequenceFormat format = SequenceFormat::kAuto;
  SensorType sensor = SensorType::kMono;
  // Things a user should know (e.g. a default calibration was assumed); one line each.
  std::vector<std::string> warnings;
};

class Sequence {
 public:
  // Checks consistency: a valid camera, timestamps not decreasing, a right path for each stereo
  // frame and a depth path for each RGB-D frame, a positive baseline / depth scale. The
  // rectifier (stereo from raw images) maps raw images of raw_rig's size to `camera`'s size; the
  // remap (mono/RGB-D) keeps the size. At most one of the two.
  static Result<Sequence> Create(SequenceInfo info, SequenceCalibration calibration,
                                 std::vector<FrameRecord> frames, Trajectory reference_poses,
                                 std::optional<StereoRectifier> rectifier = std::nullopt,
                                 std::optional<ImageRemap> undistortion = std::nullopt);

  const SequenceInfo& info() const { return info_; }
  SensorType sensor() const { return info_.sensor; }
  const SequenceCalibration& calibration() const { return calibration_; }
  size_t size() const { return frames_.size(); }
  const FrameRecord& frame_record(size_t index) const;
  double timestamp_s(size_t index) const { return frame_record(index).timestamp_s; }
  // Last minus first timestamp (0 for fewer than two frames).
  double duration_s() const;
  // Frames per second from the median frame interval (0 for fewer than two frames).
  double median_fps() const;

  // Reference (ground truth) poses of the camera, world_from_cam; may be empty, and need not be
  // at the frame timestamps (e.g. 200 Hz motion capture).
  const Trajectory& reference_poses() const { return reference_poses_; }
  // The reference pose nearest in time to frame `index`, if one lies within max_time_difference_s.
  std::optional<Rigid3d> ReferencePoseAt(size_t index, double max_time_difference_s = 0.01) const;
  // Number of frames that have a reference pose within max_time_difference_s.
  size_t NumFramesWithReferencePose(double max_time_difference_s = 0.01) const;

  // The recording played `passes` times, alternately forward and backward, as one longer
  // recording without a seam (a soak test's repeated laps: the camera drives the path back and
  // forth, every step between two frames one the recording has). The turning frame is not
  // repeated, so there are size() + (passes - 1) * (size() - 1) frames; their timestamps go on
  // increasing by the recording's own intervals. The reference poses are those of the frames
  // (ReferencePoseAt within 0.01 s) at the new timestamps. passes = 1: a copy.
  // InvalidArgument for passes < 1, or passes > 1 with fewer than two frames.
  Result<Sequence> BackAndForth(int passes) const;

  // Decodes frame `index` (VLOC_CHECKs index < size()). NotFound for a missing image, DataLoss
  // for one that does not decode, InvalidArgument for a wrong size or type; messages name the file.
  Result<Frame> LoadFrame(size_t index) const;

 private:
  Sequence() = default;

  SequenceInfo info_;
  SequenceCalibration calibration_;
  std::vector<FrameRecord> frames_;
  Trajectory reference_poses_;
  std::optional<StereoRectifier> rectifier_;
  std::optional<ImageRemap> undistortion_;
};

}  // namespace vloc
