#include "vloc/features/keypoint_selection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>

namespace vloc {

Status KeypointSelectionOptions::Validate() const {
  if (max_keypoints < 1) {
    return InvalidArgument("max_keypoints must be positive, got " + std::to_string(max_keypoints));
  }
  if (!(min_distance_px >= 0.0F) || min_distance_px > 1000.0F) {
    return InvalidArgument("min_distance_px must be in [0, 1000], got " +
                           std::to_string(min_distance_px));
  }
  if (!std::isfinite(min_score)) return InvalidArgument("min_score must be finite");
  if (border_px < 0) {
    return InvalidArgument("border_px must be non-negative, got " + std::to_string(border_px));
  }
  return Status::Ok();
}

void KeypointSelector::CollectLocalMaxima(const cv::Mat& score_map, cv::Size valid,
                                          const cv::Mat& mask,
                                          const KeypointSelectionOptions& options) {
  candidates_.clear();
  // Neighbours outside `valid` are ignored, so the first and last valid rows and columns can
  // hold maxima when the border is 0.
  const int x0 = options.border_px;
  const int y0 = options.border_px;
  const int x1 = valid.width - options.border_px;
  const int y1 = valid.height - options.border_px;
  const float threshold = options.min_score;
  if (x1 <= x0 || y1 <= y0) return;
  // A vectorised 3x3 max filter finds the few pixels that can be maxima; only those run the
  // exact test below. BORDER_ISOLATED keeps the padding beyond `valid` out of the filter.
  const cv::Mat region = score_map(cv::Rect(0, 0, valid.width, valid.height));
  cv::dilate(region, dilated_, cv::Mat(), cv::Point(-1, -1), 1,
             cv::BORDER_CONSTANT | cv::BORDER_ISOLATED,
             cv::Scalar::all(-std::numeric_limits<float>::max()));
  for (int y = y0; y < y1; ++y) {
    const float* row = score_map.ptr<float>(y);
    const float* max_row = dilated_.ptr<float>(y);
    const float* up = y > 0 ? score_map.ptr<float>(y - 1) : nullptr;
    const uint8_t* mask_row = mask.empty() ? nullptr : mask.ptr<uint8_t>(y);
    for (int x = x0; x < x1; ++x) {
      const float s = row[x];
      if (s < max_row[x] || !(s > threshold)) continue;
      if (mask_row != nullptr && mask_row[x] == 0) continue;
      const bool has_left = x > 0;
      const bool has_right = x + 1 < valid.width;
      // Ties: a pixel must beat its earlier (left/up) neighbours strictly, so a plateau yields one.
      if (has_left && row[x - 1] >= s) continue;
      if (up != nullptr) {
        if (up[x] >= s || (has_left && up[x - 1] >= s) || (has_right && up[x + 1] >= s)) continue;
      }
      candidates_.push_back({x, y, s});
    }
  }
}

bool KeypointSelector::AcceptSpaced(size_t begin, size_t end,
                                    const KeypointSelectionOptions& options) {
  const float min_d2 = options.min_distance_px * options.min_distance_px;
  const size_t limit = static_cast<size_t>(options.max_keypoints);
  for (size_t i = begin; i < end; ++i) {
    if (selected_.size() >= limit) return false;
    const ScoredPixel& p = candidates_[i];
    const int gx = static_cast<int>(static_cast<float>(p.x) / cell_size_);
    const int gy = static_cast<int>(static_cast<float>(p.y) / cell_size_);
    bool too_close = false;
    if (min_d2 > 0.0F) {
      for (int cy = std::max(gy - 1, 0); cy <= std::min(gy + 1, grid_rows_ - 1) && !too_close;
           ++cy) {
        for (int cx = std::max(gx - 1, 0); cx <= std::min(gx + 1, grid_cols_ - 1); ++cx) {
          for (int j = grid_head_[cy * grid_cols_ + cx]; j >= 0; j = next_[j]) {
            const float dx = static_cast<float>(selected_[j].x - p.x);
            const float dy = static_cast<float>(selected_[j].y - p.y);
            if (dx * dx + dy * dy < min_d2) {
              too_close = true;
              break;
            }
          }
          if (too_close) break;
        }
      }
    }
    if (too_close) continue;
    const int cell = gy * grid_cols_ + gx;
    next_.push_back(grid_head_[cell]);
    grid_head_[cell] = static_cast<int>(selected_.size());
    selected_.push_back(p);
  }
  return selected_.size() < limit;
}

const std::vector<ScoredPixel>& KeypointSelector::Select(const cv::Mat& score_map, cv::Size valid,
                                                         const cv::Mat& mask,
                                                         const KeypointSelectionOptions& options) {
  VLOC_CHECK(score_map.type() == CV_32F && valid.width <= score_map.cols &&
             valid.height <= score_map.rows)
      << "Select: score map must be CV_32F and cover the valid region";
  VLOC_CHECK(mask.empty() || (mask.type() == CV_8U && mask.size() == valid))
      << "Select: mask must be CV_8U of the image size";
  CollectLocalMaxima(score_map, valid, mask, options);
  selected_.clear();
  next_.clear();
  cell_size_ = std::max(options.min_distance_px, 1.0F);
  grid_cols_ = static_cast<int>(std::ceil(static_cast<float>(valid.width) / cell_size_)) + 1;
  grid_rows_ = static_cast<int>(std::ceil(static_cast<float>(valid.height) / cell_size_)) + 1;
  grid_head_.assign(static_cast<size_t>(grid_cols_) * grid_rows_, -1);

  const auto stronger = [](const ScoredPixel& a, const ScoredPixel& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.y != b.y ? a.y < b.y : a.x < b.x;  // deterministic order on ties
  };
  // Sort only as many candidates as the spacing test is likely to need, then more if it was not.
  size_t begin = 0;
  size_t chunk = static_cast<size_t>(options.max_keypoints) * 4;
  while (begin < candidates_.size()) {
    const size_t end = std::min(candidates_.size(), begin + chunk);
    if (end < candidates_.size()) {
      std::nth_element(candidates_.begin() + begin, candidates_.begin() + end,
                       candidates_.end(), stronger);
    }
    std::sort(candidates_.begin() + begin, candidates_.begin() + end, stronger);
    if (!AcceptSpaced(begin, end, options)) break;
    begin = end;
    chunk *= 2;
  }
  return selected_;
}

}  // namespace vloc
