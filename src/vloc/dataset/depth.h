#pragma once

// Depth image conversion for RGB-D sequences.

#include <opencv2/core.hpp>

#include "vloc/util/status.h"

namespace vloc {

// TUM RGB-D stores depth as 16-bit PNG with 5000 units per metre.
constexpr double kTumDepthScale = 5000.0;

// Converts a raw 16-bit depth image (CV_16UC1, `depth_scale` units per metre) to metres
// (CV_32FC1, value / depth_scale). Raw 0 means "no measurement" and stays 0.
// InvalidArgument when the image is empty or not CV_16UC1, or depth_scale is not finite and > 0.
Result<cv::Mat> DepthToMeters(const cv::Mat& depth_raw16, double depth_scale);

}  // namespace vloc
