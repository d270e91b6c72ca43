#pragma once

// Patch correlation along the rows of a rectified stereo pair, shared by the odometry's ORB stereo
// matcher (tracking/stereo_matcher.h) and the map builder's patch stereo (mapping/patch_stereo.h).
//
// Rectified pair: a point seen at (u, v) in the left image is seen at (u - d, v) in the right
// one, d >= 0 the disparity in pixels (d = fx * baseline / depth).
//
// ScanRowZncc compares the (2h + 1)^2 left patch centred on the integer pixel (u, v) with the
// right patches centred on (u - d, v) for every integer d in a range, by zero-mean normalised
// cross-correlation,
//   zncc(d) = sum_i (L_i - mean L)(R_i(d) - mean R(d)) / sqrt(sum_i (L_i - mean L)^2 *
//                                                             sum_i (R_i(d) - mean R(d))^2),
// which is invariant to a gain and an offset of the grey levels between the cameras and lies in
// [-1, 1]. Since the left patch is made zero-mean, the right mean drops out of the cross term.

#include <opencv2/core.hpp>

#include <vector>

namespace vloc {

struct RowZnccScan {
  float left_stddev = 0.0F;  // grey-level standard deviation of the left patch
  int first_disparity = 0;   // scores[k] is zncc(first_disparity + k)
  // One score per disparity of the scanned range; -1 where the right patch is flat. Empty when
  // no right patch of the range lies inside the image.
  std::vector<float> scores;
  std::vector<float> left_patch;  // the zero-mean left patch, row-major (kept for reuse)

  int last_disparity() const { return first_disparity + static_cast<int>(scores.size()) - 1; }
  // Index of the highest score (the lowest index among equal ones); -1 when empty.
  int BestIndex() const;
};

// Scans disparities [min_disparity, max_disparity], clipped to the right patches that fit in the
// image. Returns false (and leaves *scan cleared) when the left patch does not fit in the image.
// `scan` is an output reused across calls to save allocations.
// Preconditions (VLOC_CHECK): left and right both CV_8UC1 or both CV_32FC1, of one size;
// half_window >= 1.
bool ScanRowZncc(const cv::Mat& left, const cv::Mat& right, int u, int v, int half_window,
                 int min_disparity, int max_disparity, RowZnccScan* scan);

// Sub-sample position of the maximum of a sampled curve: the vertex of the parabola through
// (-1, before), (0, at), (1, after), clamped to [-0.5, 0.5]; 0 when the three samples are not
// concave (at must be the local maximum for the result to mean anything).
double ParabolaPeakOffset(double before, double at, double after);

// True when every score farther than `exclusion` samples from `best` is below
// scores[best] - margin: the peak is not repeated elsewhere in the range (repetitive texture).
bool IsUniquePeak(const std::vector<float>& scores, int best, int exclusion, float margin);

}  // namespace vloc
