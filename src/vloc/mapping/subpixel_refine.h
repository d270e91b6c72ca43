#pragma once

// Sub-pixel alignment of a keypoint observation to a reference observation of the same point in
// another image (translation only), used by BuildMap to remove the detector's pixel jitter from a
// track before triangulation: every observation is moved to where the reference's patch is, so
// all of them see the same surface point.
//
// AlignPatch: the (2 * half_window + 1)^2 patch around `reference_px` in `reference` (bilinear
// samples) is compared by zero-mean normalised cross-correlation (ZNCC) with the target image at
// every integer offset within +-search_px of `guess_px`; the best offset must not lie on the
// border of that range. From there a Gauss-Newton alignment (translation plus gain and bias of
// the grey levels, at most `iterations` steps) refines the position to sub-pixel. Accepted when
// the reference patch has texture (grey-level standard deviation >= min_stddev), the final ZNCC
// is >= min_score and the refined position stayed within one pixel of the best integer offset.
//
// Pixels: x right, y down, integer coordinates at pixel centres (the keypoints' convention).
// Images: 8-bit, 1 channel. Patches that reach outside an image are rejected.

#include <opencv2/core.hpp>

#include "vloc/util/status.h"

namespace vloc {

struct SubpixelOptions {
  int half_window = 5;    // 11x11 patches
  int search_px = 3;      // integer search range around the guess
  int iterations = 10;    // Gauss-Newton steps at most
  float min_score = 0.8F;  // ZNCC at the refined position
  float min_stddev = 4.0F;  // grey levels of the reference patch
  Status Validate() const;
};

struct SubpixelAlignment {
  bool ok = false;
  cv::Point2d position_px;  // in the target image
  double score = -1.0;      // final ZNCC
};

// `scale`: the target's image size of the surface relative to the reference's (e.g. depth in the
// reference camera / depth in the target camera); the reference patch is sampled at a pitch of
// 1 / scale so that it shows what the target's unit-pitch patch shows (forward motion of half a
// metre at 3 m changes the scale by 17 %, which translation-only alignment does not absorb).
// Preconditions (VLOC_CHECK): both images CV_8UC1, scale > 0. Options must be valid.
SubpixelAlignment AlignPatch(const cv::Mat& reference, const cv::Point2d& reference_px,
                             const cv::Mat& target, const cv::Point2d& guess_px,
                             const SubpixelOptions& options, double scale = 1.0);

}  // namespace vloc
