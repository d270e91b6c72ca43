#pragma once

// Depth of left keypoints from a RECTIFIED stereo pair (paper eq. 3: depth = fx * b / (u_L - u_R)),
// as ORB-SLAM's Frame::ComputeStereoMatches (Mur-Artal and Tardos, "ORB-SLAM2", T-RO 2017,
// section III-A):
//   1. Row search: every right keypoint is filed under the image rows within 2 * scale of its
//      row; a left keypoint's candidates are the right keypoints of its row with octave within one
//      of its own and u_R in [u_L - fx, u_L] (depth >= baseline).
//   2. Descriptor distance: the candidate of smallest Hamming distance, kept below
//      max_hamming_bits.
//   3. Sub-pixel refinement on the left keypoint's pyramid level: an 11x11 patch (intensities
//      minus the centre pixel) slid along the row by +-sad_search_px around the match, sum of
//      absolute differences, a parabola through the best and its two neighbours. Matches whose
//      best shift lies on the border of the search or whose parabola step exceeds one pixel are
//      dropped.
//   4. Outliers: matches with a SAD above sad_outlier_factor * median SAD are dropped.
//
// Coordinates are level-0 pixels (features/types.h); the level images are the input resized by
// 1 / scale as the ORB extractor builds its pyramid.

#include <opencv2/core.hpp>

#include <vector>

#include "vloc/features/types.h"
#include "vloc/util/status.h"

namespace vloc::tracking {

struct StereoMatchOptions {
  int max_hamming_bits = 75;         // ORB-SLAM: (TH_HIGH + TH_LOW) / 2
  int sad_half_window_px = 5;        // 11x11 patches
  int sad_search_px = 5;             // shifts tried on each side of the descriptor match
  float row_band_scale = 2.0F;       // right keypoints span rows +- row_band_scale * scale
  float sad_outlier_factor = 2.1F;   // ORB-SLAM: 1.5 * 1.4
  Status Validate() const;
};

struct StereoMatchResult {
  std::vector<float> right_u;  // per left keypoint: u in the right image, -1 without a match
  std::vector<float> depth_m;  // per left keypoint: depth, 0 without a match
  int num_matches = 0;
};

// `left_gray` and `right_gray`: CV_8UC1 rectified images of the same size, whose ORB features are
// `left` and `right` (binary descriptors). fx > 0 in pixels, baseline_m > 0.
// Fails with kInvalidArgument on images of other types or sizes, descriptors that are not binary,
// or bad options.
Result<StereoMatchResult> MatchStereo(const cv::Mat& left_gray, const cv::Mat& right_gray,
                                      const FeatureSet& left, const FeatureSet& right, double fx,
                                      double baseline_m, const StereoMatchOptions& options = {});

}  // namespace vloc::tracking
