#include "vloc/matching/keypoint_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vloc/util/check.h"

namespace vloc {
namespace {
constexpr int kMaxCellsPerSide = 512;
}  // namespace

KeypointGrid::KeypointGrid(const std::vector<Keypoint>& keypoints, float cell_size_px) {
  VLOC_CHECK(cell_size_px > 0.0F) << "cell size " << cell_size_px;
  const size_t n = keypoints.size();
  xs_.resize(n);
  ys_.resize(n);
  octaves_.resize(n);
  float max_x = -std::numeric_limits<float>::infinity();
  float max_y = max_x;
  min_x_ = std::numeric_limits<float>::infinity();
  min_y_ = min_x_;
  for (size_t i = 0; i < n; ++i) {
    xs_[i] = keypoints[i].x;
    ys_[i] = keypoints[i].y;
    octaves_[i] = keypoints[i].octave;
    if (!std::isfinite(xs_[i]) || !std::isfinite(ys_[i])) continue;
    min_x_ = std::min(min_x_, xs_[i]);
    min_y_ = std::min(min_y_, ys_[i]);
    max_x = std::max(max_x, xs_[i]);
    max_y = std::max(max_y, ys_[i]);
  }
  if (!(max_x >= min_x_)) {  // no finite keypoint
    min_x_ = min_y_ = 0.0F;
    max_x = max_y = 0.0F;
  }
  const float span = std::max(max_x - min_x_, max_y - min_y_);
  cell_size_ = std::max(cell_size_px, span / (kMaxCellsPerSide - 1));
  cols_ = static_cast<int>((max_x - min_x_) / cell_size_) + 1;
  rows_ = static_cast<int>((max_y - min_y_) / cell_size_) + 1;

  // Counting sort of the keypoints by cell, ascending index inside each cell.
  std::vector<int> cell_of(n, -1);
  cell_begin_.assign(static_cast<size_t>(cols_) * rows_ + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(xs_[i]) || !std::isfinite(ys_[i])) continue;
    const int cx = std::min(cols_ - 1, static_cast<int>((xs_[i] - min_x_) / cell_size_));
    const int cy = std::min(rows_ - 1, static_cast<int>((ys_[i] - min_y_) / cell_size_));
    cell_of[i] = cy * cols_ + cx;
    ++cell_begin_[cell_of[i] + 1];
  }
  for (size_t c = 1; c < cell_begin_.size(); ++c) cell_begin_[c] += cell_begin_[c - 1];
  indices_.resize(cell_begin_.back());
  std::vector<int> fill(cell_begin_.begin(), cell_begin_.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    if (cell_of[i] >= 0) indices_[fill[cell_of[i]]++] = static_cast<int>(i);
  }
}

void KeypointGrid::Query(float x, float y, float radius_px, int min_octave, int max_octave,
                         std::vector<int>* out) const {
  out->clear();
  if (indices_.empty() || !(radius_px >= 0.0F) || !std::isfinite(x) || !std::isfinite(y)) return;
  const auto clamp_col = [&](float v) {
    return static_cast<int>(std::clamp(std::floor((v - min_x_) / cell_size_), -1.0F,
                                       static_cast<float>(cols_)));
  };
  const auto clamp_row = [&](float v) {
    return static_cast<int>(std::clamp(std::floor((v - min_y_) / cell_size_), -1.0F,
                                       static_cast<float>(rows_)));
  };
  const int c0 = std::max(0, clamp_col(x - radius_px));
  const int c1 = std::min(cols_ - 1, clamp_col(x + radius_px));
  const int r0 = std::max(0, clamp_row(y - radius_px));
  const int r1 = std::min(rows_ - 1, clamp_row(y + radius_px));
  const float radius_sq = radius_px * radius_px;
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const int cell = r * cols_ + c;
      for (int k = cell_begin_[cell]; k < cell_begin_[cell + 1]; ++k) {
        const int i = indices_[k];
        if (octaves_[i] < min_octave || octaves_[i] > max_octave) continue;
        const float dx = xs_[i] - x;
        const float dy = ys_[i] - y;
        if (dx * dx + dy * dy <= radius_sq) out->push_back(i);
      }
    }
  }
  std::sort(out->begin(), out->end());
}

}  // namespace vloc
