#pragma once

// Sub-pixel stereo depth of keypoints by patch correlation along the row of a rectified pair
// (the right camera is the left one translated by +baseline along x, so a point at depth z
// appears at u_right = u_left - fx * baseline / z on the same row).
//
// For each left keypoint, the (2 * half_window + 1)^2 patch around its rounded pixel is compared
// by zero-mean normalised cross-correlation (ZNCC) with the right image at every integer
// disparity in [min_disparity_px, fx * baseline / min_depth_m]. Accepted when the best score is
// at least `min_score`, the patch has texture (grey-level standard deviation >= min_stddev), the
// best is unique (every score more than 2 px of disparity away is below best - uniqueness_margin)
// and it is not at either end of the range. The disparity is refined to sub-pixel by a parabola
// through the scores at d - 1, d, d + 1; depth = fx * baseline / disparity, 0 where rejected.
//
// Compared with matching independently detected right keypoints (keyframe_depth.h StereoDepth),
// this does not inherit the detector's jitter of about a pixel in each image: on the synthetic
// world the disparity error drops from ~1-2 px to a few tenths.
// With `refine`, the disparity is taken from a Gauss-Newton patch alignment started at the
// parabola's result instead (see the option).

#include <opencv2/core.hpp>
#include <vector>

#include "vloc/features/types.h"
#include "vloc/util/status.h"

namespace vloc {

struct PatchStereoOptions {
  int half_window = 5;
  float min_disparity_px = 1.0F;
  double min_depth_m = 0.3;
  float min_score = 0.85F;
  float uniqueness_margin = 0.05F;
  float min_stddev = 4.0F;  // grey levels (0..255)
  // After the parabola, align the left patch in the right image by Gauss-Newton (translation,
  // gain and bias; subpixel_refine.h AlignPatch) and take its x as the right position; the
  // parabola through ZNCC scores is biased towards whole pixels ("pixel locking"). Depths whose
  // alignment fails or leaves the row by more than half a pixel are rejected.
  bool refine = true;
  Status Validate() const;
};

// `left` and `right` are 8-bit images (1 or 3 channels) of the same size. Failure:
// InvalidArgument for other image types or sizes, fx or baseline <= 0, or bad options.
Result<std::vector<float>> PatchStereoDepth(const cv::Mat& left, const cv::Mat& right,
                                            const std::vector<Keypoint>& keypoints, double fx,
                                            double baseline_m, const PatchStereoOptions& options = {});

}  // namespace vloc
