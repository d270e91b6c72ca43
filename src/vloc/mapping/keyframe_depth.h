#pragma once

// Keyframe selection and per-keypoint depth for map building.
//
// SelectKeyframes: frame 0, then every frame whose camera moved at least `min_distance_m` or
// turned at least `min_angle_deg` from the last selected one (poses world_from_cam). Frames
// without a pose (nullopt) are skipped. With max_keyframes > 0 the selection is thinned evenly
// to at most that many.
//
// StereoDepth: for rectified stereo (right camera = left translated by +baseline along x), each
// left keypoint is matched to the right keypoint with the nearest descriptor among those on the
// same row (|dy| <= row_tolerance_px) with a disparity in [min_disparity_px, fx * baseline /
// min_depth_m]; accepted when it passes the ratio test and the distance limit. Depth =
// fx * baseline / disparity; 0 where no match is accepted. No sub-pixel refinement: the
// multi-view refinement of map building (map_builder.h) averages the disparity error out.
//
// DepthFromImage: the depth image (CV_32FC1 metres, 0 = none) at the nearest pixel of each
// keypoint; 0 outside the image.

#include <optional>
#include <vector>

#include "vloc/features/types.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/util/status.h"

namespace vloc {

std::vector<size_t> SelectKeyframes(const std::vector<std::optional<Rigid3d>>& world_from_cam,
                                    double min_distance_m, double min_angle_deg,
                                    size_t max_keyframes = 0);

struct StereoDepthOptions {
  float row_tolerance_px = 1.5F;
  float min_disparity_px = 1.0F;
  double min_depth_m = 0.3;
  float ratio = 0.9F;
  float max_float_distance = 1.0F;   // L2, learned descriptors
  float max_binary_distance = 64.0F; // Hamming bits, ORB
  Status Validate() const;
};

// `left` and `right` have the same descriptor type and width (checked: InvalidArgument).
Result<std::vector<float>> StereoDepth(const FeatureSet& left, const FeatureSet& right, double fx,
                                       double baseline_m, const StereoDepthOptions& options = {});

// Precondition: depth is CV_32FC1 (checked).
std::vector<float> DepthFromImage(const cv::Mat& depth, const std::vector<Keypoint>& keypoints);

}  // namespace vloc
