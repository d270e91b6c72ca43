#include "vloc/localization/place_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vloc/util/check.h"

namespace vloc {

PlaceMatcher::PlaceMatcher(const PriorMap& map, const cv::Mat& query_descriptors,
                           std::vector<int> points, float ratio, float max_distance)
    : points_(std::move(points)), ratio_(ratio), max_distance_(max_distance) {
  std::sort(points_.begin(), points_.end());
  points_.erase(std::unique(points_.begin(), points_.end()), points_.end());
  const int rows = query_descriptors.rows;
  const int cols = static_cast<int>(points_.size());
  distances_.resize(rows, cols);
  const cv::Mat& all = map.descriptors();
  if (map.metadata().descriptor_type == DescriptorType::kFloat) {
    VLOC_CHECK(query_descriptors.type() == CV_32F && query_descriptors.cols == all.cols);
    const int dim = all.cols;
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> train(cols, dim);
    for (int c = 0; c < cols; ++c) {
      train.row(c) = Eigen::Map<const Eigen::RowVectorXf>(all.ptr<float>(points_[static_cast<size_t>(c)]), dim);
    }
    const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> query(
        query_descriptors.ptr<float>(), rows, dim);
    distances_.noalias() = query * train.transpose();
    distances_ = (2.0F - 2.0F * distances_.array()).max(0.0F).sqrt().matrix();
  } else {
    VLOC_CHECK(query_descriptors.type() == CV_8U && query_descriptors.cols == all.cols);
    for (int q = 0; q < rows; ++q) {
      for (int c = 0; c < cols; ++c) {
        distances_(q, c) = static_cast<float>(HammingDistance(
            query_descriptors.ptr<uchar>(q), all.ptr<uchar>(points_[static_cast<size_t>(c)]), all.cols));
      }
    }
  }
  nearest_query_.assign(static_cast<size_t>(cols), -1);
  for (int c = 0; c < cols && rows > 0; ++c) {
    Eigen::Index best = 0;
    distances_.col(c).minCoeff(&best);
    nearest_query_[static_cast<size_t>(c)] = static_cast<int>(best);
  }
}

std::vector<Match> PlaceMatcher::MatchPlace(const std::vector<int>& place_points) const {
  std::vector<int> columns;
  columns.reserve(place_points.size());
  for (int p : place_points) {
    const auto it = std::lower_bound(points_.begin(), points_.end(), p);
    VLOC_CHECK(it != points_.end() && *it == p) << "point " << p << " is not in the matcher's union";
    columns.push_back(static_cast<int>(it - points_.begin()));
  }
  std::vector<Match> matches;
  for (Eigen::Index q = 0; q < distances_.rows(); ++q) {
    float best = std::numeric_limits<float>::infinity(), second = best;
    int best_column = -1;
    for (int c : columns) {
      const float d = distances_(q, c);
      if (d < best) {
        second = best;
        best = d;
        best_column = c;
      } else if (d < second) {
        second = d;
      }
    }
    if (best_column < 0 || best > max_distance_ || best >= ratio_ * second) continue;
    if (nearest_query_[static_cast<size_t>(best_column)] != q) continue;
    matches.push_back({static_cast<int>(q), points_[static_cast<size_t>(best_column)], best});
  }
  return matches;
}

}  // namespace vloc
