#pragma once

// `vloc synth check DIR`: the calibrated difficulty of a synth folder (issue #3, the paper's
// Fig. 1). For frame pairs at nearly the same place it counts each feature's correct matches.
// The features and their matching come from the caller as a PairMatcher (the apps layer builds
// them from the features and matching modules: ORB or a learned extractor, mutual nearest
// neighbour with Lowe's ratio test), so this module stays free of both.
// A match is correct when the first keypoint's true surface point (a ray cast into the exact
// world of the first frame) reprojects within max_reprojection_px of the matched keypoint in the
// second frame and is not occluded there (ray cast into the second frame's world).
// Same condition: map frame i against map frame i + 2 (1 m further on). Across conditions: a
// query frame of another session against the map frame nearest in position with a heading within
// 20 degrees (sessions named *_reverse are skipped). The aim for ORB is a cross-condition median
// below 25 % of the same-condition median; learned features should keep clearly more.

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vloc/util/status.h"

namespace vloc::synth {

// One correspondence: pixel (xa, ya) in image a with (xb, yb) in image b.
struct PointMatch {
  double xa = 0, ya = 0, xb = 0, yb = 0;
};

// Detects and matches features between two 8-bit BGR images of the same size.
using PairMatcher =
    std::function<Result<std::vector<PointMatch>>(const cv::Mat& image_a, const cv::Mat& image_b)>;

struct CheckFeature {
  std::string name;  // for the report: "orb", "xfeat", ...
  PairMatcher matcher;
  std::string matching;  // for the report: how `matcher` matches, e.g. "mutual NN, ratio 0.8"
};

struct CheckOptions {
  std::string map_session = "day";
  int max_pairs_per_session = 12;
  double max_reprojection_px = 3.0;
  double max_pair_distance_m = 2.0;
};

struct SessionDifficulty {
  std::string session;                // "day (same condition)" for the reference row
  std::vector<int> correct_matches;   // one per pair
  std::vector<int> total_matches;
  double median_correct = 0.0;
  double median_total = 0.0;
  double ratio_to_same = 0.0;         // median_correct / same-condition median
};

struct FeatureDifficulty {
  std::string feature;
  std::string matching;
  SessionDifficulty same_condition;
  std::vector<SessionDifficulty> cross_condition;
  double median_cross_ratio = 0.0;    // median over sessions of ratio_to_same
  double median_cross_correct = 0.0;  // median over sessions of median_correct
};

struct CheckReport {
  std::vector<FeatureDifficulty> features;  // in the order given
};

// NotFound / ParseError for a folder that is not a synth folder (no synth.yaml, no map session);
// InvalidArgument without features; a matcher's own error as it is.
Result<CheckReport> CheckDifficulty(const std::string& dir, const CheckOptions& options,
                                    const std::vector<CheckFeature>& features);
// One table row per feature and session, then per feature the cross-condition median.
std::string FormatCheckReport(const CheckReport& report);

}  // namespace vloc::synth
