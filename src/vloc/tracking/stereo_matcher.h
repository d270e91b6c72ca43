#pragma once

// Depth of ORB keypoints of the left image of a RECTIFIED stereo pair from the keypoints of the
// right image (paper eq. 3: depth = fx * b / d, disparity d = u_L - u_R).
//
// Rectification puts the two views of a point on one image row, at a disparity in
// [0, fx * b / min_depth_m], and, seen from the same distance, at the same scale. So:
//   - Candidates of a left keypoint are the right keypoints whose row differs by at most
//     row_tolerance_sigmas * sqrt(s_L^2 + s_R^2) (a keypoint's position is uncertain by about
//     its octave's scale s in each image), whose scale ratio s_R / s_L is within
//     [1 / max_scale_ratio, max_scale_ratio] and whose disparity is in the range above (less
//     one left-level pixel, for the detectors' jitter at infinity). A sorted index of the right
//     keypoints by row gives them without a pass over all.
//   - Descriptor matching: the nearest candidate in Hamming distance, kept when within
//     max_hamming_bits, clearly better than the nearest candidate elsewhere on the row (Lowe's
//     ratio test, IJCV 2004, on distances; candidates within two keypoint scales of the best
//     are the same corner found on a neighbouring octave and do not count), and mutual: the left
//     keypoint must be the nearest left candidate of its right keypoint (or the same corner on
//     another octave), the left-right consistency check of stereo matching.
//   - Sub-pixel disparity: on the left keypoint's pyramid level, the (2 * half_window_px + 1)^2
//     patch around it is correlated (ZNCC, matching/row_correlation.h) with the right level's row
//     at the integer disparities within search_px of the descriptor match's; the best must be a
//     local maximum there (both neighbours scanned and not above it) with ZNCC >= min_zncc and a
//     left patch of grey-level deviation >= min_patch_stddev, and a parabola through it and its
//     neighbours gives the sub-pixel disparity. ZNCC is invariant to the cameras' gain and offset,
//     so one threshold serves every exposure; a disparity below min_disparity_px is rejected.
//   - Repeated texture: the patch must also correlate better by zncc_margin at the match than
//     within one level pixel of every other candidate within max_hamming_bits. A period whose
//     true match went undetected may leave candidates whose descriptors differ just enough to
//     pass the ratio test; their patches still correlate alike.
//
// Coordinates are level-0 pixels (features/types.h); the level images are the input resized by
// 1 / scale, as the ORB extractor's pyramid.

#include <opencv2/core.hpp>

#include <vector>

#include "vloc/features/types.h"
#include "vloc/util/status.h"

namespace vloc::tracking {

struct StereoMatchOptions {
  // Candidates.
  float row_tolerance_sigmas = 1.5F;  // rows differ by <= this * sqrt(s_L^2 + s_R^2) px
  float max_scale_ratio = 1.3F;       // s_R / s_L in [1 / ratio, ratio]
  double min_depth_m = 0.1;           // disparities up to fx * b / min_depth_m
  // Descriptors.
  int max_hamming_bits = 80;          // of 256
  float ratio = 0.9F;                 // best < ratio * best elsewhere on the row; 1 disables
  bool mutual = true;                 // left-right consistency of the descriptor match
  // Sub-pixel refinement and outlier rejection, on the left keypoint's pyramid level.
  int half_window_px = 5;             // 11x11 patches
  int search_px = 2;                  // level pixels on each side of the descriptor's disparity
  // At 0.8 the noise of the test world's night session (dark, 4 grey levels) lost a third of its
  // matches and the odometry drifted more (ATE median of 13 runs 0.51 m against 0.41 m at 0.7);
  // 0.7 keeps the depths as accurate (against rendered depth) with 5 % more of them.
  float min_zncc = 0.7F;
  float zncc_margin = 0.1F;           // the match's ZNCC exceeds every competitor's by this
  float min_patch_stddev = 2.0F;      // grey levels (0..255)
  float min_disparity_px = 0.05F;     // level-0 pixels; smaller (or negative) is rejected
  Status Validate() const;
};

// Where the keypoints were lost, for tuning and logs.
struct StereoMatchStats {
  int descriptor_matches = 0;   // best candidate within max_hamming_bits
  int ambiguous = 0;            // failed the ratio test or a competitor correlates as well
  int not_mutual = 0;           // failed the left-right check
  int refinement_failed = 0;    // patch outside, flat, no local maximum or ZNCC too low
};

struct StereoMatchResult {
  std::vector<float> right_u;  // per left keypoint: u in the right image, -1 without a match
  std::vector<float> depth_m;  // per left keypoint: depth, 0 without a match
  int num_matches = 0;
  StereoMatchStats stats;
};

// `left_gray` and `right_gray`: CV_8UC1 rectified images of the same size, whose ORB features are
// `left` and `right` (binary descriptors). fx > 0 in pixels, baseline_m > 0.
// Fails with kInvalidArgument on images of other types or sizes, descriptors that are not binary,
// or bad options. Keypoints without a match get right_u -1 and depth 0.
Result<StereoMatchResult> MatchStereo(const cv::Mat& left_gray, const cv::Mat& right_gray,
                                      const FeatureSet& left, const FeatureSet& right, double fx,
                                      double baseline_m, const StereoMatchOptions& options = {});

}  // namespace vloc::tracking
