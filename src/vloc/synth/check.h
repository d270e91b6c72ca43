#pragma once

// `vloc synth check DIR`: the calibrated difficulty of a synth folder (issue #3, the paper's
// Fig. 1). For frame pairs at nearly the same place it counts ORB's correct matches:
//   ORB: OpenCV, 1000 features; matching: mutual nearest neighbour (Hamming) with Lowe's ratio
//   test; a match is correct when the keypoint's true surface point (a ray cast into the exact
//   world of the first frame) reprojects within 3 px of the matched keypoint in the second frame
//   and is not occluded there (ray cast into the second frame's world).
// Same condition: day frame i against day frame i + 2 (1 m further on). Across conditions: a
// query frame of another session against the day frame nearest in position with a heading within
// 20 degrees. The aim is a cross-condition median below 25 % of the same-condition median.

#include <string>
#include <vector>

#include "vloc/util/status.h"

namespace vloc::synth {

struct CheckOptions {
  std::string map_session = "day";
  int max_pairs_per_session = 12;
  int num_features = 1000;
  double ratio = 0.8;
  double max_reprojection_px = 3.0;
  double max_pair_distance_m = 2.0;
};

struct SessionDifficulty {
  std::string session;                // "day (same condition)" for the reference row
  std::vector<int> correct_matches;   // one per pair
  std::vector<int> total_matches;
  double median_correct = 0.0;
  double ratio_to_same = 0.0;         // median_correct / same-condition median
};

struct CheckReport {
  SessionDifficulty same_condition;
  std::vector<SessionDifficulty> cross_condition;
  double median_cross_ratio = 0.0;  // median over sessions of ratio_to_same
};

// NotFound / ParseError for a folder that is not a synth folder (no synth.yaml, no map session).
Result<CheckReport> CheckDifficulty(const std::string& dir, const CheckOptions& options);
std::string FormatCheckReport(const CheckReport& report);

}  // namespace vloc::synth
