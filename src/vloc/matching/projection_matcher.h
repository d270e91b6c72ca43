#pragma once

// Guided matching by projection: every query descriptor (e.g. of a map point) has a predicted
// position in the target image; it is matched to the nearest target keypoint in descriptor
// space among those within a radius of the prediction (ORB-SLAM's SearchByProjection,
// Mur-Artal et al., T-RO 2015, section V-D). For ORB the radius grows with the predicted octave,
// since keypoint positions of coarser levels are less precise, and candidates are limited to
// octaves near the predicted one.

#include <vector>

#include "vloc/features/types.h"
#include "vloc/matching/descriptor_matcher.h"
#include "vloc/matching/keypoint_grid.h"
#include "vloc/util/status.h"

namespace vloc {

// Predicted position of one query descriptor in the target image.
struct ProjectedPoint {
  float x = 0.0F;   // level-0 pixels of the target image
  float y = 0.0F;
  int octave = -1;  // predicted pyramid level; -1: unknown (any octave, radius not scaled)
};

struct ProjectionMatchOptions {
  float radius_px = 15.0F;    // search radius for octave 0 (and for unknown octaves)
  float scale_factor = 1.2F;  // radius of octave o: radius_px * scale_factor^o (1: no scaling)
  int octaves_below = 1;      // candidate octaves: [o - octaves_below, o + octaves_above]
  int octaves_above = 1;
  float ratio = 0.8F;         // best < ratio * second best among the candidates; 1 disables
  // Largest accepted distance: Hamming bits for binary descriptors (ORB-SLAM: 100), L2 for
  // float ones (at most 2 for L2-normalised descriptors, so the default keeps all).
  float max_distance = 100.0F;
  bool unique_train = true;   // a train keypoint goes to the nearest of the queries that chose it
  Status Validate() const;
};

// Matches query row i, predicted at predictions[i], to the best keypoint of `train` near it.
// `grid` must index train.keypoints. Results are sorted by query index; queries without a
// candidate or failing the ratio or distance tests are left out.
// Fails with kInvalidArgument when the options do not validate, the sizes disagree
// (predictions vs query rows, grid vs train keypoints), or the descriptors differ in type or
// columns from the train set's.
Result<std::vector<Match>> MatchByProjection(const cv::Mat& query_descriptors,
                                             const std::vector<ProjectedPoint>& predictions,
                                             const FeatureSet& train, const KeypointGrid& grid,
                                             const ProjectionMatchOptions& options);

}  // namespace vloc
