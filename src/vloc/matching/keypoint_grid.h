#pragma once

// A uniform grid over keypoint positions for radius queries, as projection search needs them
// (ORB-SLAM's Frame::GetFeaturesInArea). Stored flat: one offset array over the cells and one
// index array, two allocations whatever the number of cells.

#include <vector>

#include "vloc/features/types.h"

namespace vloc {

class KeypointGrid {
 public:
  // Indexes `keypoints` (level-0 pixels) in square cells of `cell_size_px` (> 0, checked) over
  // their bounding box; at most 512 cells a side (cells grow past that). Keypoints with
  // non-finite coordinates are never returned.
  KeypointGrid(const std::vector<Keypoint>& keypoints, float cell_size_px);

  // Indices of the keypoints within `radius_px` (Euclidean, inclusive) of (x, y) whose octave is
  // in [min_octave, max_octave], in ascending order. Replaces the contents of `out`.
  void Query(float x, float y, float radius_px, int min_octave, int max_octave,
             std::vector<int>* out) const;

  size_t size() const { return xs_.size(); }
  float cell_size_px() const { return cell_size_; }  // as used (grown for large extents)

 private:
  float min_x_ = 0.0F;
  float min_y_ = 0.0F;
  float cell_size_ = 1.0F;
  int cols_ = 0;
  int rows_ = 0;
  std::vector<int> cell_begin_;  // cell c holds indices_[cell_begin_[c], cell_begin_[c + 1])
  std::vector<int> indices_;
  std::vector<float> xs_;
  std::vector<float> ys_;
  std::vector<int> octaves_;
};

}  // namespace vloc
