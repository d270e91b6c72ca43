#pragma once

// Feature quality on an image pair related by a known homography (HPatches protocol):
//   repeatability at eps: over the keypoints of each image whose warp lands inside the other image,
//     the fraction with a keypoint of the other image within eps px after warping, counted in both
//     directions: (n_a->b + n_b->a) / (visible_a + visible_b) (SuperPoint's definition);
//   mean matching accuracy (MMA) at t: the fraction of mutual-nearest-neighbour matches whose
//     reprojection error |H_b_from_a x_a - x_b| <= t px (D2-Net's definition).
// Includes a reference mutual-nearest-neighbour matcher (float: L2 via one matrix product; binary:
// Hamming) so the evaluation does not depend on the matching module.

#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

#include "vloc/features/types.h"
#include "vloc/util/status.h"

namespace vloc {

struct IndexMatch {
  int a = 0;
  int b = 0;
};

// Mutual nearest neighbours by descriptor distance. Precondition: both sets have one type and width.
std::vector<IndexMatch> MatchMutualNearestReference(const FeatureSet& a, const FeatureSet& b);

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

// `b_from_a` maps pixel coordinates of image a to image b (HPatches H_1_k).
HomographyPairMetrics EvaluateHomographyPair(const FeatureSet& a, const FeatureSet& b,
                                             const cv::Matx33d& b_from_a, cv::Size size_a,
                                             cv::Size size_b,
                                             const std::vector<IndexMatch>& matches,
                                             const HomographyEvalOptions& options = {});

// Reads a 3x3 homography (HPatches text: 3 lines of 3 numbers). Failure: kNotFound, kParseError
// naming the file and line.
Result<cv::Matx33d> ReadHomography(const std::string& path);

}  // namespace vloc
