#pragma once

// Stereo rectification of a calibrated raw camera pair into one rectified pinhole camera shared
// by both images, with the right camera displaced along +x of the rectified frame by the baseline
// (disparity d = u_left - u_right = fx * baseline_m / depth). Uses OpenCV: cv::stereoRectify with
// CALIB_ZERO_DISPARITY and alpha = 0 (only valid pixels), and undistort/rectify maps computed once
// at Create() and applied with cv::remap (bilinear).
//
// Supported raw models: pinhole and radtan in any combination, or two kannala_brandt cameras
// (through cv::fisheye::stereoRectify, balance 0). Both cameras must have the same image size.
// A kannala_brandt camera paired with another model returns Unimplemented.

#include <opencv2/core.hpp>

#include "vloc/camera/camera.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/util/status.h"

namespace vloc {

struct StereoRig {
  Camera left;
  Camera right;
  // point_in_right = right_from_left * point_in_left (raw camera frames, metres).
  Rigid3d right_from_left;
};

class StereoRectifier {
 public:
  // InvalidArgument when a camera fails Validate(), the image sizes differ, the baseline is ~0,
  // or the right camera is not to the right of the left one (rectification would be vertical or
  // mirrored); Unimplemented for a kannala_brandt camera paired with another model.
  static Result<StereoRectifier> Create(const StereoRig& rig);

  // Pinhole, no distortion, the size of the raw images; the same for left and right.
  const Camera& rectified_camera() const { return rectified_camera_; }
  // Distance between the two camera centres, metres (> 0).
  double baseline_m() const { return baseline_m_; }
  // Rotation (zero translation) of the raw left camera frame into the rectified left frame:
  // point_in_rect_left = rectified_from_left() * point_in_left.
  Rigid3d rectified_from_left() const { return rectified_from_left_; }
  // The same for the right camera into the rectified right frame.
  Rigid3d rectified_from_right() const { return rectified_from_right_; }

  // Remaps raw images (any type cv::remap supports, e.g. CV_8UC1) into rectified images of the
  // same size, bilinear. Precondition (VLOC_CHECK): both inputs have the raw size of the rig.
  // Output Mats are (re)allocated; they may not alias the inputs.
  void Rectify(const cv::Mat& left_raw, const cv::Mat& right_raw, cv::Mat* left,
               cv::Mat* right) const;

 private:
  StereoRectifier() = default;

  Camera rectified_camera_;
  double baseline_m_ = 0;
  Rigid3d rectified_from_left_;
  Rigid3d rectified_from_right_;
  cv::Size raw_size_;
  // Fixed-point maps (CV_16SC2 + CV_16UC1) for fast remapping.
  cv::Mat left_map1_, left_map2_, right_map1_, right_map2_;
};

}  // namespace vloc
