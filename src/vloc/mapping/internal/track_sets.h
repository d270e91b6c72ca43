#pragma once

// Track building for BuildMap (map_builder.h), in a header of its own so that it can be tested.
//
// TrackSets: union-find over global keypoint indices (keyframe i's keypoints are
// [offsets[i], offsets[i + 1])) that keeps, per set, the sorted keyframes of its keypoints.
// TryUnion refuses a merge that would put two keypoints of one keyframe into one track: chained
// matches across a window otherwise grow giant components (on the test world the earlier plain
// union-find, which then dropped every keypoint of such a track, lost 58 % of all keypoints).
// Merging candidates best first makes the refused merges the worse ones.

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

namespace vloc::internal {

class TrackSets {
 public:
  // offsets: non-decreasing, offsets.front() == 0; offsets.back() keypoints in all.
  explicit TrackSets(const std::vector<size_t>& offsets)
      : parent_(offsets.empty() ? 0 : offsets.back()), keyframes_(parent_.size()) {
    std::iota(parent_.begin(), parent_.end(), 0);
    for (size_t i = 0; i + 1 < offsets.size(); ++i) {
      for (size_t g = offsets[i]; g < offsets[i + 1]; ++g) keyframes_[g] = {static_cast<int>(i)};
    }
  }

  size_t Find(size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }

  // False (and no change) when the two sets hold keypoints of a common keyframe; true when
  // merged or already one set. Preconditions: a, b < offsets.back().
  bool TryUnion(size_t a, size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return true;
    const std::vector<int>& ka = keyframes_[a];
    const std::vector<int>& kb = keyframes_[b];
    std::vector<int> merged;
    merged.reserve(ka.size() + kb.size());
    size_t x = 0, y = 0;
    while (x < ka.size() || y < kb.size()) {
      if (y == kb.size() || (x < ka.size() && ka[x] < kb[y])) {
        merged.push_back(ka[x++]);
      } else if (x == ka.size() || kb[y] < ka[x]) {
        merged.push_back(kb[y++]);
      } else {
        return false;  // both hold a keypoint of keyframe ka[x]
      }
    }
    const size_t root = std::min(a, b), child = std::max(a, b);
    parent_[child] = root;
    keyframes_[root] = std::move(merged);
    std::vector<int>().swap(keyframes_[child]);
    return true;
  }

 private:
  std::vector<size_t> parent_;
  std::vector<std::vector<int>> keyframes_;  // valid at roots
};

}  // namespace vloc::internal
