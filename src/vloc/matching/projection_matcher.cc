#include "vloc/matching/projection_matcher.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <string>

namespace vloc {
namespace {

float SquaredL2(const float* a, const float* b, int dims) {
  float sum = 0.0F;
  for (int k = 0; k < dims; ++k) {
    const float d = a[k] - b[k];
    sum += d * d;
  }
  return sum;
}

}  // namespace

Status ProjectionMatchOptions::Validate() const {
  if (!(radius_px > 0.0F)) {
    return InvalidArgument("projection match: radius_px must be > 0, got " +
                           std::to_string(radius_px));
  }
  if (!(scale_factor >= 1.0F)) {
    return InvalidArgument("projection match: scale_factor must be >= 1, got " +
                           std::to_string(scale_factor));
  }
  if (octaves_below < 0 || octaves_above < 0) {
    return InvalidArgument("projection match: octaves_below and octaves_above must be >= 0");
  }
  if (!(ratio > 0.0F && ratio <= 1.0F)) {
    return InvalidArgument("projection match: ratio must be in (0, 1], got " +
                           std::to_string(ratio));
  }
  if (!(max_distance >= 0.0F)) {
    return InvalidArgument("projection match: max_distance must be >= 0, got " +
                           std::to_string(max_distance));
  }
  return Status::Ok();
}

Result<std::vector<Match>> MatchByProjection(const cv::Mat& query_descriptors,
                                             const std::vector<ProjectedPoint>& predictions,
                                             const FeatureSet& train, const KeypointGrid& grid,
                                             const ProjectionMatchOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  if (static_cast<size_t>(query_descriptors.rows) != predictions.size()) {
    return InvalidArgument("projection match: " + std::to_string(query_descriptors.rows) +
                           " query descriptors but " + std::to_string(predictions.size()) +
                           " predictions");
  }
  if (grid.size() != train.size() ||
      static_cast<size_t>(train.descriptors.rows) != train.size()) {
    return InvalidArgument("projection match: the grid (" + std::to_string(grid.size()) +
                           " keypoints) or the descriptors (" +
                           std::to_string(train.descriptors.rows) + " rows) do not match the " +
                           std::to_string(train.size()) + " train keypoints");
  }
  if (predictions.empty() || train.empty()) return std::vector<Match>();
  const bool binary = train.descriptor_type == DescriptorType::kBinary;
  const int expected_type = binary ? CV_8UC1 : CV_32FC1;
  if (query_descriptors.type() != expected_type || train.descriptors.type() != expected_type ||
      query_descriptors.cols != train.descriptors.cols) {
    return InvalidArgument("projection match: query descriptors (type " +
                           std::to_string(query_descriptors.type()) + ", " +
                           std::to_string(query_descriptors.cols) +
                           " columns) differ from the train descriptors (type " +
                           std::to_string(train.descriptors.type()) + ", " +
                           std::to_string(train.descriptors.cols) + " columns)");
  }

  const int dims = query_descriptors.cols;
  // Distances are compared squared for float descriptors.
  const float ratio = binary ? options.ratio : options.ratio * options.ratio;
  const float max_distance = binary ? options.max_distance
                                    : options.max_distance * options.max_distance;
  std::vector<Match> matches;
  std::vector<int> candidates;
  for (size_t i = 0; i < predictions.size(); ++i) {
    const ProjectedPoint& p = predictions[i];
    float radius = options.radius_px;
    int min_octave = INT_MIN;
    int max_octave = INT_MAX;
    if (p.octave >= 0) {
      radius *= std::pow(options.scale_factor, static_cast<float>(p.octave));
      min_octave = p.octave - options.octaves_below;
      max_octave = p.octave + options.octaves_above;
    }
    grid.Query(p.x, p.y, radius, min_octave, max_octave, &candidates);
    float best = std::numeric_limits<float>::infinity();
    float second = best;
    int best_index = -1;
    for (const int j : candidates) {  // ascending: ties keep the lowest index
      const float d =
          binary ? static_cast<float>(HammingDistance(query_descriptors.ptr<uchar>(static_cast<int>(i)),
                                                      train.descriptors.ptr<uchar>(j), dims))
                 : SquaredL2(query_descriptors.ptr<float>(static_cast<int>(i)),
                             train.descriptors.ptr<float>(j), dims);
      if (d < best) {
        second = best;
        best = d;
        best_index = j;
      } else if (d < second) {
        second = d;
      }
    }
    if (best_index < 0 || best > max_distance) continue;
    if (options.ratio < 1.0F && candidates.size() > 1 && !(best < ratio * second)) continue;
    matches.push_back({static_cast<int>(i), best_index, binary ? best : std::sqrt(best)});
  }

  if (options.unique_train) {
    // The nearest query keeps each train keypoint; equal distances go to the lower query.
    std::vector<int> owner(train.size(), -1);
    for (size_t m = 0; m < matches.size(); ++m) {
      int& o = owner[matches[m].train];
      if (o < 0 || matches[m].distance < matches[o].distance) o = static_cast<int>(m);
    }
    std::vector<Match> unique;
    unique.reserve(matches.size());
    for (size_t m = 0; m < matches.size(); ++m) {
      if (owner[matches[m].train] == static_cast<int>(m)) unique.push_back(matches[m]);
    }
    matches.swap(unique);
  }
  return matches;
}

}  // namespace vloc
