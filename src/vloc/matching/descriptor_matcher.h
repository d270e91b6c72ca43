#pragma once

// Brute-force descriptor matching: nearest neighbour in descriptor space with Lowe's ratio test
// (Lowe, IJCV 2004, section 7.1) and an optional mutual (cross) check.
//
// Float descriptors (DescriptorType::kFloat, CV_32F rows) are compared by L2 distance computed
// from one matrix product per block of query rows: d^2(a, b) = |a|^2 + |b|^2 - 2 a.b, which is
// 2 - 2 a.b for the L2-normalised descriptors of the learned extractors. Binary descriptors
// (kBinary, CV_8U rows, ORB: 32 bytes) are compared by Hamming distance in bits.
//
// Ties: among equal distances the lowest train (or query) index wins; a tie between best and
// second best fails any ratio below 1.

#include <limits>
#include <vector>

#include "vloc/features/types.h"
#include "vloc/util/status.h"

namespace vloc {

// One correspondence: row `query` of the query descriptors with row `train` of the train set.
struct Match {
  int query = -1;
  int train = -1;
  float distance = 0.0F;  // L2 for float descriptors, Hamming bits for binary ones
};

struct DescriptorMatchOptions {
  // Keep a match when best < ratio * second best (distances, not squared). 1 disables the test.
  float ratio = 0.8F;
  // Keep a match only when the query is also the nearest query of its train descriptor.
  bool mutual = true;
  // Keep a match only when its distance is <= max_distance (L2 or bits). Infinity disables.
  float max_distance = std::numeric_limits<float>::infinity();
  Status Validate() const;
};

// Matches every query row to its nearest train row. Results are sorted by query index.
// Fails with kInvalidArgument when the options do not validate, the matrices do not have the
// element type of `type` (CV_32FC1 or CV_8UC1) or their column counts differ. Empty inputs give
// no matches.
Result<std::vector<Match>> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                            DescriptorType type,
                                            const DescriptorMatchOptions& options);

// The same on two feature sets; they must have the same descriptor type.
Result<std::vector<Match>> MatchFeatures(const FeatureSet& query, const FeatureSet& train,
                                         const DescriptorMatchOptions& options);

// Hamming distance in bits between two binary descriptor rows of `bytes` bytes.
int HammingDistance(const uchar* a, const uchar* b, int bytes);

}  // namespace vloc
