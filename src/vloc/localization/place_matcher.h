#pragma once

// 2D-3D descriptor matching of one query image against several overlapping sets of map points
// ("places": a retrieved keyframe with its covisible ones), sharing one distance computation:
// the distances from every query descriptor to every point of the union of the places are
// computed once (one matrix product for float descriptors, d^2 = 2 - 2 q.p for L2-normalised
// rows; Hamming for binary ones), then each place takes its nearest neighbours from its columns.
// Neighbouring places share most of their points, so this costs about one place's matching
// instead of one per place.
//
// A match of query row q to point p passes when p is q's nearest point in the place, its
// distance is below ratio times the second nearest's and below max_distance, and (mutual) q is
// p's nearest query row among all of the image's descriptors.

#include <Eigen/Core>
#include <vector>

#include "vloc/map/prior_map.h"
#include "vloc/matching/descriptor_matcher.h"

namespace vloc {

class PlaceMatcher {
 public:
  // `points`: indices into map.points(), the union of every place that will be matched.
  // `query_descriptors`: rows of the map's descriptor type and width (checked by the caller).
  PlaceMatcher(const PriorMap& map, const cv::Mat& query_descriptors, std::vector<int> points,
               float ratio, float max_distance);

  // Matches in one place (indices into map.points(), each in the union): Match::query is the
  // query row, Match::train the point index. Sorted by query row.
  std::vector<Match> MatchPlace(const std::vector<int>& place_points) const;

 private:
  std::vector<int> points_;  // sorted union
  // distances_(q, c): distance from query row q to point points_[c].
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> distances_;
  std::vector<int> nearest_query_;  // per column
  float ratio_;
  float max_distance_;
};

}  // namespace vloc
