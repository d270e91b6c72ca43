#include "vloc/tracking/stereo_matcher.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "vloc/matching/descriptor_matcher.h"

namespace vloc::tracking {

Status StereoMatchOptions::Validate() const {
  if (max_hamming_bits <= 0 || max_hamming_bits > 256) {
    return InvalidArgument("stereo: max_hamming_bits must be in (0, 256], got " +
                           std::to_string(max_hamming_bits));
  }
  if (sad_half_window_px < 1 || sad_search_px < 1) {
    return InvalidArgument("stereo: sad_half_window_px and sad_search_px must be >= 1");
  }
  if (!(row_band_scale > 0.0F) || !(sad_outlier_factor > 0.0F)) {
    return InvalidArgument("stereo: row_band_scale and sad_outlier_factor must be > 0");
  }
  return Status::Ok();
}

namespace {

// Level images built on demand, one per octave, as the ORB extractor sizes them.
class LevelImages {
 public:
  explicit LevelImages(const cv::Mat& level0) : level0_(level0) {}

  const cv::Mat& Get(int octave, float scale) {
    auto it = levels_.find(octave);
    if (it != levels_.end()) return it->second;
    cv::Mat level;
    if (octave == 0) {
      level = level0_;
    } else {
      const cv::Size size(cvRound(level0_.cols / scale), cvRound(level0_.rows / scale));
      cv::resize(level0_, level, size, 0, 0, cv::INTER_LINEAR);
    }
    return levels_.emplace(octave, level).first->second;
  }

 private:
  cv::Mat level0_;
  std::map<int, cv::Mat> levels_;
};

// Level-0 pixel coordinate -> level coordinate (pixel centres, see orb_extractor.cc).
float ToLevel(float x0, int size0, int size_level) {
  return (x0 + 0.5F) * static_cast<float>(size_level) / static_cast<float>(size0) - 0.5F;
}
float ToLevel0(float xl, int size0, int size_level) {
  return (xl + 0.5F) * static_cast<float>(size0) / static_cast<float>(size_level) - 0.5F;
}

// SAD between the left patch centred at (ul, vl) and the right one at (ur, vl), each minus its
// centre pixel. Caller guarantees the patches are inside.
float PatchSad(const cv::Mat& left, const cv::Mat& right, int ul, int ur, int v, int w) {
  const int left_centre = left.at<uchar>(v, ul);
  const int right_centre = right.at<uchar>(v, ur);
  int sum = 0;
  for (int dy = -w; dy <= w; ++dy) {
    const uchar* lrow = left.ptr<uchar>(v + dy);
    const uchar* rrow = right.ptr<uchar>(v + dy);
    for (int dx = -w; dx <= w; ++dx) {
      sum += std::abs((lrow[ul + dx] - left_centre) - (rrow[ur + dx] - right_centre));
    }
  }
  return static_cast<float>(sum);
}

}  // namespace

Result<StereoMatchResult> MatchStereo(const cv::Mat& left_gray, const cv::Mat& right_gray,
                                      const FeatureSet& left, const FeatureSet& right, double fx,
                                      double baseline_m, const StereoMatchOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  if (left_gray.type() != CV_8UC1 || right_gray.type() != CV_8UC1 ||
      left_gray.size() != right_gray.size() || left_gray.empty()) {
    return InvalidArgument("stereo: images must be non-empty CV_8UC1 of the same size");
  }
  if ((!left.empty() && left.descriptor_type != DescriptorType::kBinary) ||
      (!right.empty() && right.descriptor_type != DescriptorType::kBinary)) {
    return InvalidArgument("stereo: ORB (binary) descriptors required");
  }
  if (!(fx > 0.0) || !(baseline_m > 0.0)) {
    return InvalidArgument("stereo: fx and baseline_m must be > 0");
  }
  StereoMatchResult result;
  const size_t n = left.size();
  result.right_u.assign(n, -1.0F);
  result.depth_m.assign(n, 0.0F);
  if (n == 0 || right.empty()) return result;

  // Right keypoints by row band.
  const int rows = left_gray.rows;
  std::vector<std::vector<int>> by_row(rows);
  for (size_t j = 0; j < right.size(); ++j) {
    const Keypoint& kp = right.keypoints[j];
    const float band = options.row_band_scale * kp.scale;
    const int y0 = std::max(0, static_cast<int>(std::floor(kp.y - band)));
    const int y1 = std::min(rows - 1, static_cast<int>(std::ceil(kp.y + band)));
    for (int y = y0; y <= y1; ++y) by_row[y].push_back(static_cast<int>(j));
  }

  const double bf = fx * baseline_m;
  const float max_disparity = static_cast<float>(fx);  // depth >= baseline
  const int w = options.sad_half_window_px;
  const int search = options.sad_search_px;
  LevelImages left_levels(left_gray);
  LevelImages right_levels(right_gray);
  std::vector<std::pair<float, int>> sads;  // (sad, left index)
  sads.reserve(n);

  for (size_t i = 0; i < n; ++i) {
    const Keypoint& kl = left.keypoints[i];
    const int row = static_cast<int>(std::lround(kl.y));
    if (row < 0 || row >= rows) continue;
    const float min_u = kl.x - max_disparity;
    const float max_u = kl.x;
    int best_bits = options.max_hamming_bits + 1;
    int best_j = -1;
    const uchar* dl = left.descriptors.ptr<uchar>(static_cast<int>(i));
    for (const int j : by_row[row]) {
      const Keypoint& kr = right.keypoints[j];
      if (kr.octave < kl.octave - 1 || kr.octave > kl.octave + 1) continue;
      if (kr.x < min_u || kr.x > max_u) continue;
      const int bits = HammingDistance(dl, right.descriptors.ptr<uchar>(j), left.descriptors.cols);
      if (bits < best_bits) {
        best_bits = bits;
        best_j = j;
      }
    }
    if (best_j < 0) continue;

    // Sub-pixel refinement on the left keypoint's level.
    const cv::Mat& ll = left_levels.Get(kl.octave, kl.scale);
    const cv::Mat& rl = right_levels.Get(kl.octave, kl.scale);
    const int ul = static_cast<int>(std::lround(ToLevel(kl.x, left_gray.cols, ll.cols)));
    const int vl = static_cast<int>(std::lround(ToLevel(kl.y, left_gray.rows, ll.rows)));
    const int ur0 = static_cast<int>(
        std::lround(ToLevel(right.keypoints[best_j].x, right_gray.cols, rl.cols)));
    if (vl - w < 0 || vl + w >= ll.rows || ul - w < 0 || ul + w >= ll.cols) continue;
    if (ur0 - search - w < 0 || ur0 + search + w >= rl.cols) continue;
    std::vector<float> dist(2 * search + 1);
    float best_sad = std::numeric_limits<float>::max();
    int best_shift = 0;
    for (int s = -search; s <= search; ++s) {
      const float sad = PatchSad(ll, rl, ul, ur0 + s, vl, w);
      dist[s + search] = sad;
      if (sad < best_sad) {
        best_sad = sad;
        best_shift = s;
      }
    }
    if (best_shift == -search || best_shift == search) continue;
    const float d1 = dist[best_shift + search - 1];
    const float d2 = dist[best_shift + search];
    const float d3 = dist[best_shift + search + 1];
    const float denom = 2.0F * (d1 + d3 - 2.0F * d2);
    const float delta = denom > 0.0F ? (d1 - d3) / denom : 0.0F;
    if (delta < -1.0F || delta > 1.0F) continue;
    const float ur = ToLevel0(static_cast<float>(ur0 + best_shift) + delta, right_gray.cols,
                              rl.cols);
    float disparity = kl.x - ur;
    if (disparity >= max_disparity) continue;
    if (disparity <= 0.0F) disparity = 0.01F;
    result.right_u[i] = kl.x - disparity;
    result.depth_m[i] = static_cast<float>(bf / disparity);
    sads.emplace_back(best_sad, static_cast<int>(i));
  }

  if (!sads.empty()) {
    std::vector<float> values(sads.size());
    for (size_t k = 0; k < sads.size(); ++k) values[k] = sads[k].first;
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    const float threshold = options.sad_outlier_factor * values[values.size() / 2];
    for (const auto& [sad, i] : sads) {
      if (sad > threshold) {
        result.right_u[i] = -1.0F;
        result.depth_m[i] = 0.0F;
      } else {
        ++result.num_matches;
      }
    }
  }
  return result;
}

}  // namespace vloc::tracking
