#pragma once

// Feature quality on an image pair related by a known homography (HPatches protocol):
//   repeatability at eps: over the keypoints of each image whose warp lands inside the other image,
//     the fraction with a keypoint of the other image within eps px after warping, counted in both
//     directions: (n_a->b + n_b->a) / (visible_a + visible_b) (SuperPoint's definition);
//   mean matching accuracy (MMA) at t: the fraction of the given matches whose reprojection error
//     |H_b_from_a x_a - x_b| <= t px (D2-Net's definition; with mutual nearest neighbours and no
//     ratio test it is the HPatches MMA of D2-Net and XFeat).
// The matches come from the project's one matcher (descriptor_matcher.h, or LighterGlue): query
// indexes the keypoints of image a, train those of image b. It lives in `matching` because it
// scores matches; `features` knows nothing of matching.

#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

#include "vloc/features/types.h"
#include "vloc/matching/descriptor_matcher.h"
#include "vloc/util/status.h"

namespace vloc {

struct HomographyPairMetrics {
  int num_keypoints_a = 0;
  int num_keypoints_b = 0;
  double repeatability = 0.0;  // at HomographyEvalOptions::repeatability_px
  int num_matches = 0;
  std::vector<double> thresholds_px;
  std::vector<double> mma;  // one per threshold
};

struct HomographyEvalOptions {
  double repeatability_px = 3.0;
  std::vector<double> thresholds_px = {1.0, 3.0, 5.0};
};

// `b_from_a` maps pixel coordinates of image a to image b (HPatches H_1_k). Precondition: every
// match indexes valid keypoints (VLOC_CHECK).
HomographyPairMetrics EvaluateHomographyPair(const FeatureSet& a, const FeatureSet& b,
                                             const cv::Matx33d& b_from_a, cv::Size size_a,
                                             cv::Size size_b,
                                             const std::vector<Match>& matches,
                                             const HomographyEvalOptions& options = {});

// Reads a 3x3 homography (HPatches text: 3 lines of 3 numbers). Failure: kNotFound, kParseError
// naming the file and line.
Result<cv::Matx33d> ReadHomography(const std::string& path);

}  // namespace vloc
