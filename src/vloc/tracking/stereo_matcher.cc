#include "vloc/tracking/stereo_matcher.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "vloc/matching/descriptor_matcher.h"
#include "vloc/matching/row_correlation.h"

namespace vloc::tracking {

Status StereoMatchOptions::Validate() const {
  if (!(row_tolerance_sigmas > 0.0F)) {
    return InvalidArgument("stereo: row_tolerance_sigmas must be > 0");
  }
  if (!(max_scale_ratio >= 1.0F)) return InvalidArgument("stereo: max_scale_ratio must be >= 1");
  if (!(min_depth_m > 0.0)) return InvalidArgument("stereo: min_depth_m must be > 0");
  if (max_hamming_bits <= 0 || max_hamming_bits > 256) {
    return InvalidArgument("stereo: max_hamming_bits must be in (0, 256], got " +
                           std::to_string(max_hamming_bits));
  }
  if (!(ratio > 0.0F && ratio <= 1.0F)) return InvalidArgument("stereo: ratio must be in (0, 1]");
  if (half_window_px < 1 || search_px < 1) {
    return InvalidArgument("stereo: half_window_px and search_px must be >= 1");
  }
  if (!(min_zncc > -1.0F && min_zncc <= 1.0F)) {
    return InvalidArgument("stereo: min_zncc must be in (-1, 1]");
  }
  if (!(zncc_margin >= 0.0F)) return InvalidArgument("stereo: zncc_margin must be >= 0");
  if (!(min_patch_stddev >= 0.0F)) return InvalidArgument("stereo: min_patch_stddev must be >= 0");
  if (!(min_disparity_px >= 0.0F)) return InvalidArgument("stereo: min_disparity_px must be >= 0");
  return Status::Ok();
}

namespace {

// Two keypoints within this many scales of each other are one corner detected on two octaves.
constexpr float kSameCornerScales = 2.0F;

bool SameCorner(const Keypoint& a, const Keypoint& b) {
  const float reach = kSameCornerScales * std::max(a.scale, b.scale);
  return std::abs(a.x - b.x) <= reach && std::abs(a.y - b.y) <= reach;
}

// Right keypoint indices sorted by row, for the candidates of a row band.
class RowIndex {
 public:
  explicit RowIndex(const std::vector<Keypoint>& keypoints) {
    by_row_.reserve(keypoints.size());
    for (size_t j = 0; j < keypoints.size(); ++j) {
      by_row_.emplace_back(keypoints[j].y, static_cast<int>(j));
    }
    std::sort(by_row_.begin(), by_row_.end());
  }

  // The entries with y in [y_min, y_max], as a range of (y, index) pairs.
  std::pair<const std::pair<float, int>*, const std::pair<float, int>*> Band(float y_min,
                                                                             float y_max) const {
    const auto first = std::lower_bound(by_row_.begin(), by_row_.end(),
                                        std::make_pair(y_min, std::numeric_limits<int>::min()));
    const auto last = std::upper_bound(first, by_row_.end(),
                                       std::make_pair(y_max, std::numeric_limits<int>::max()));
    return {by_row_.data() + (first - by_row_.begin()), by_row_.data() + (last - by_row_.begin())};
  }

 private:
  std::vector<std::pair<float, int>> by_row_;
};

// The result of descriptor matching for one left keypoint.
struct RowMatch {
  int right = -1;
  int bits = std::numeric_limits<int>::max();
  int bits_elsewhere = std::numeric_limits<int>::max();  // best candidate not on the same corner
};

struct DescriptorMatching {
  std::vector<RowMatch> left;     // per left keypoint
  std::vector<int> right_nearest;  // per right keypoint: its nearest left candidate, -1 if none
  // Per left keypoint i, competitors[competitor_begin[i] .. competitor_begin[i + 1]) are the
  // right keypoints within max_hamming_bits that are not the best's corner.
  std::vector<int> competitor_begin;
  std::vector<int> competitors;
};

// Every pair allowed by the epipolar, scale and disparity constraints is compared once; the
// constraints are symmetric, so the same pass gives each right keypoint its nearest left one.
DescriptorMatching MatchAlongRows(const FeatureSet& left, const FeatureSet& right,
                                  float max_disparity_px, const StereoMatchOptions& options) {
  DescriptorMatching out;
  out.left.resize(left.size());
  out.right_nearest.assign(right.size(), -1);
  std::vector<int> right_nearest_bits(right.size(), std::numeric_limits<int>::max());
  const RowIndex index(right.keypoints);
  const int bytes = left.descriptors.cols;
  const float sigmas = options.row_tolerance_sigmas;
  std::vector<std::pair<int, int>> candidates;  // (bits, right index)
  out.competitor_begin.assign(left.size() + 1, 0);
  for (size_t i = 0; i < left.size(); ++i) {
    out.competitor_begin[i] = static_cast<int>(out.competitors.size());
    const Keypoint& kl = left.keypoints[i];
    const float max_scale = kl.scale * options.max_scale_ratio;
    const float min_scale = kl.scale / options.max_scale_ratio;
    const float reach = sigmas * std::hypot(kl.scale, max_scale);
    // Jitter of one left-level pixel may put a point at infinity at a small negative disparity.
    const float min_u = kl.x - max_disparity_px;
    const float max_u = kl.x + kl.scale;
    const uchar* dl = left.descriptors.ptr<uchar>(static_cast<int>(i));
    candidates.clear();
    const auto [first, last] = index.Band(kl.y - reach, kl.y + reach);
    for (auto it = first; it != last; ++it) {
      const int j = it->second;
      const Keypoint& kr = right.keypoints[j];
      if (kr.scale > max_scale * 1.0001F || kr.scale < min_scale * 0.9999F) continue;
      if (kr.x < min_u || kr.x > max_u) continue;
      if (std::abs(kr.y - kl.y) > sigmas * std::hypot(kl.scale, kr.scale)) continue;
      const int bits = HammingDistance(dl, right.descriptors.ptr<uchar>(j), bytes);
      candidates.emplace_back(bits, j);
      if (bits < right_nearest_bits[j]) {
        right_nearest_bits[j] = bits;
        out.right_nearest[j] = static_cast<int>(i);
      }
    }
    if (candidates.empty()) continue;
    RowMatch& match = out.left[i];
    for (const auto& [bits, j] : candidates) {
      if (bits < match.bits) {
        match.bits = bits;
        match.right = j;
      }
    }
    const Keypoint& best = right.keypoints[match.right];
    for (const auto& [bits, j] : candidates) {
      if (SameCorner(right.keypoints[j], best)) continue;
      match.bits_elsewhere = std::min(match.bits_elsewhere, bits);
      if (bits <= options.max_hamming_bits) out.competitors.push_back(j);
    }
  }
  out.competitor_begin[left.size()] = static_cast<int>(out.competitors.size());
  return out;
}

// Pyramid levels of one image, built when first asked for.
class LevelImages {
 public:
  explicit LevelImages(const cv::Mat& level0) : level0_(level0) {}

  const cv::Mat& Level(const Keypoint& kp) {
    const size_t octave = static_cast<size_t>(std::max(kp.octave, 0));
    if (octave >= levels_.size()) levels_.resize(octave + 1);
    cv::Mat& level = levels_[octave];
    if (level.empty()) {
      if (octave == 0) {
        level = level0_;
      } else {
        const cv::Size size(cvRound(level0_.cols / kp.scale), cvRound(level0_.rows / kp.scale));
        cv::resize(level0_, level, size, 0, 0, cv::INTER_LINEAR);
      }
    }
    return level;
  }

 private:
  cv::Mat level0_;
  std::vector<cv::Mat> levels_;
};

// Level-0 pixel coordinate -> coordinate on a level `ratio` = level size / level-0 size (pixel
// centres at integers on both).
float ToLevel(float x0, float ratio) { return (x0 + 0.5F) * ratio - 0.5F; }

struct Refined {
  float disparity_px = 0.0F;  // level 0
  float zncc = -1.0F;
};

// Sub-pixel level-0 disparity of a descriptor match by ZNCC on the left keypoint's level;
// nullopt when the patch does not fit, is flat, or has no acceptable correlation peak.
std::optional<Refined> RefineDisparity(const cv::Mat& left_level, const cv::Mat& right_level,
                                     const Keypoint& kl, const Keypoint& kr, int cols0,
                                     const StereoMatchOptions& options, RowZnccScan* scan) {
  const float ratio = static_cast<float>(left_level.cols) / static_cast<float>(cols0);
  const int u = static_cast<int>(std::lround(ToLevel(kl.x, ratio)));
  const int v = static_cast<int>(std::lround(ToLevel(kl.y, ratio)));
  const int guess = static_cast<int>(std::lround(static_cast<float>(u) - ToLevel(kr.x, ratio)));
  const int s = options.search_px;
  // One disparity more on each side, so that every candidate of the search has both neighbours.
  if (!ScanRowZncc(left_level, right_level, u, v, options.half_window_px, guess - s - 1,
                   guess + s + 1, scan)) {
    return std::nullopt;
  }
  if (scan->left_stddev < options.min_patch_stddev) return std::nullopt;
  const std::vector<float>& scores = scan->scores;
  const int size = static_cast<int>(scores.size());
  const int first = std::max(1, guess - s - scan->first_disparity);
  const int last = std::min(size - 2, guess + s - scan->first_disparity);
  if (first > last) return std::nullopt;
  int best = first;
  for (int k = first + 1; k <= last; ++k) {
    if (scores[k] > scores[best]) best = k;
  }
  // A higher score just outside the search means the peak lies beyond it.
  if (scores[best] < options.min_zncc || scores[best - 1] > scores[best] ||
      scores[best + 1] > scores[best]) {
    return std::nullopt;
  }
  const double offset = ParabolaPeakOffset(scores[best - 1], scores[best], scores[best + 1]);
  const double level_disparity = scan->first_disparity + best + offset;
  return Refined{static_cast<float>(level_disparity / ratio), scores[best]};
}

// Highest ZNCC of the left keypoint's patch within one level pixel of the disparity that the
// right keypoint `kc` would give it; -1 where it cannot be evaluated.
float CompetitorZncc(const cv::Mat& left_level, const cv::Mat& right_level, const Keypoint& kl,
                     const Keypoint& kc, int cols0, int half_window, RowZnccScan* scan) {
  const float ratio = static_cast<float>(left_level.cols) / static_cast<float>(cols0);
  const int u = static_cast<int>(std::lround(ToLevel(kl.x, ratio)));
  const int v = static_cast<int>(std::lround(ToLevel(kl.y, ratio)));
  const int d = static_cast<int>(std::lround(static_cast<float>(u) - ToLevel(kc.x, ratio)));
  if (!ScanRowZncc(left_level, right_level, u, v, half_window, d - 1, d + 1, scan) ||
      scan->scores.empty()) {
    return -1.0F;
  }
  return scan->scores[static_cast<size_t>(scan->BestIndex())];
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
  if (!left.empty() && !right.empty() && left.descriptors.cols != right.descriptors.cols) {
    return InvalidArgument("stereo: left and right descriptors differ in length");
  }
  if (!(fx > 0.0) || !(baseline_m > 0.0)) {
    return InvalidArgument("stereo: fx and baseline_m must be > 0");
  }
  StereoMatchResult result;
  const size_t n = left.size();
  result.right_u.assign(n, -1.0F);
  result.depth_m.assign(n, 0.0F);
  if (n == 0 || right.empty()) return result;

  const double bf = fx * baseline_m;
  const float max_disparity = static_cast<float>(
      std::min(bf / options.min_depth_m, static_cast<double>(left_gray.cols)));
  const DescriptorMatching matching = MatchAlongRows(left, right, max_disparity, options);
  LevelImages left_levels(left_gray);
  LevelImages right_levels(right_gray);
  RowZnccScan scan;
  StereoMatchStats& stats = result.stats;
  for (size_t i = 0; i < n; ++i) {
    const RowMatch& match = matching.left[i];
    if (match.right < 0 || match.bits > options.max_hamming_bits) continue;
    ++stats.descriptor_matches;
    if (options.ratio < 1.0F && static_cast<float>(match.bits) >=
                                    options.ratio * static_cast<float>(match.bits_elsewhere)) {
      ++stats.ambiguous;
      continue;
    }
    const Keypoint& kl = left.keypoints[i];
    const Keypoint& kr = right.keypoints[match.right];
    if (options.mutual) {
      const int nearest = matching.right_nearest[match.right];
      if (nearest != static_cast<int>(i) && !SameCorner(left.keypoints[nearest], kl)) {
        ++stats.not_mutual;
        continue;
      }
    }
    const cv::Mat& left_level = left_levels.Level(kl);
    const cv::Mat& right_level = right_levels.Level(kl);
    const std::optional<Refined> refined =
        RefineDisparity(left_level, right_level, kl, kr, left_gray.cols, options, &scan);
    if (!refined || refined->disparity_px < options.min_disparity_px ||
        refined->disparity_px > max_disparity) {
      ++stats.refinement_failed;
      continue;
    }
    // Repeated texture whose true match was not detected leaves only wrong candidates, of which
    // the descriptors may differ enough to pass the ratio test: the patch must correlate clearly
    // better at the match than at every competitor.
    bool unique = true;
    for (int c = matching.competitor_begin[i]; c < matching.competitor_begin[i + 1] && unique;
         ++c) {
      const float zncc = CompetitorZncc(left_level, right_level, kl,
                                        right.keypoints[matching.competitors[c]], left_gray.cols,
                                        options.half_window_px, &scan);
      unique = zncc < refined->zncc - options.zncc_margin;
    }
    if (!unique) {
      ++stats.ambiguous;
      continue;
    }
    result.right_u[i] = kl.x - refined->disparity_px;
    result.depth_m[i] = static_cast<float>(bf / refined->disparity_px);
    ++result.num_matches;
  }
  return result;
}

}  // namespace vloc::tracking
