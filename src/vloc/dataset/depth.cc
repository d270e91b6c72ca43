#include "vloc/dataset/depth.h"

#include <cmath>
#include <string>

namespace vloc {

Result<cv::Mat> DepthToMeters(const cv::Mat& depth_raw16, double depth_scale) {
  if (depth_raw16.empty()) return InvalidArgument("depth image is empty");
  if (depth_raw16.type() != CV_16UC1) {
    return InvalidArgument("depth image must be 16-bit single channel (CV_16UC1), got type " +
                           std::to_string(depth_raw16.type()) + " with " +
                           std::to_string(depth_raw16.channels()) + " channel(s)");
  }
  if (!std::isfinite(depth_scale) || depth_scale <= 0) {
    return InvalidArgument("depth scale must be finite and > 0, got " +
                           std::to_string(depth_scale));
  }
  // 0 / scale stays exactly 0, so invalid pixels need no mask.
  cv::Mat meters;
  depth_raw16.convertTo(meters, CV_32F, 1.0 / depth_scale);
  return meters;
}

}  // namespace vloc
