#pragma once

// Keypoint selection on a unified score map (paper Sec. III-B, after OpenCV's goodFeaturesToTrack):
// keep the 3x3 local maxima above a threshold, then take them strongest first, rejecting any within
// `min_distance_px` of one already taken ("maximum spacing sampling"), until `max_keypoints`.
// A grid of min_distance-sized cells makes the spacing test O(1) per candidate.

#include <opencv2/core.hpp>

#include <utility>
#include <vector>

#include "vloc/util/status.h"

namespace vloc {

struct KeypointSelectionOptions {
  int max_keypoints = 1000;
  float min_distance_px = 4.0F;  // in score-map pixels; 0 keeps every local maximum
  float min_score = 0.0F;        // candidates need score > min_score
  int border_px = 4;             // candidates need this distance to the valid region's edge

  Status Validate() const;
};

struct ScoredPixel {
  int x = 0;
  int y = 0;
  float score = 0.0F;
};

// Reuses its buffers across calls; one instance per thread.
class KeypointSelector {
 public:
  // Selects in the top-left `valid` region of `score_map` (CV_32F); pixels outside it (padding)
  // are never selected and do not suppress. `mask`, if not empty, is CV_8U of valid's size and
  // keeps pixels where it is non-zero. Result sorted by descending score.
  // Precondition: options validated, valid within the map.
  const std::vector<ScoredPixel>& Select(const cv::Mat& score_map, cv::Size valid,
                                         const cv::Mat& mask,
                                         const KeypointSelectionOptions& options);

 private:
  void CollectLocalMaxima(const cv::Mat& score_map, cv::Size valid, const cv::Mat& mask,
                          const KeypointSelectionOptions& options);
  // Runs the spacing test over candidates_[begin, end) in order; returns false when full.
  bool AcceptSpaced(size_t begin, size_t end, const KeypointSelectionOptions& options);

  cv::Mat dilated_;
  std::vector<ScoredPixel> candidates_;
  std::vector<ScoredPixel> selected_;
  std::vector<int> grid_head_;  // per grid cell: index of its first selected point, or -1
  std::vector<int> next_;       // per selected point: next in its cell's list, or -1
  int grid_cols_ = 0;
  int grid_rows_ = 0;
  float cell_size_ = 1.0F;
};

}  // namespace vloc
