#include "vloc/features/orb_extractor.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <queue>
#include <string>

#include "vloc/util/timer.h"

namespace vloc {
namespace {

constexpr int kPatchRadius = 15;  // orientation patch: the 31x31 disc of the rBRIEF pattern
constexpr int kPatchSize = 2 * kPatchRadius + 1;
constexpr int kFastRadius = 3;    // FAST-9 reads a circle of radius 3
constexpr int kDescriptorBytes = 32;

// A FAST corner at integer level pixel (x, y).
struct Corner {
  int x = 0;
  int y = 0;
  float score = 0.0F;
};

// One level of the pyramid and the window where its corners may lie, [x0, x1) x [y0, y1).
struct Level {
  cv::Mat image;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  std::vector<Corner> corners;
};

// FAST-9 corners with non-maximum suppression whose pixel lies in `window` of `image`, in image
// coordinates. The detector reads 3 pixels around the window, which must lie inside the image.
void Fast(const cv::Mat& image, const cv::Rect& window, int threshold, std::vector<Corner>& out,
          std::vector<cv::KeyPoint>& buffer) {
  const cv::Rect roi(window.x - kFastRadius, window.y - kFastRadius,
                     window.width + 2 * kFastRadius, window.height + 2 * kFastRadius);
  buffer.clear();
  cv::FAST(image(roi), buffer, threshold, /*nonmaxSuppression=*/true,
           cv::FastFeatureDetector::TYPE_9_16);
  for (const cv::KeyPoint& kp : buffer) {
    Corner c;
    c.x = cvRound(kp.pt.x) + roi.x;
    c.y = cvRound(kp.pt.y) + roi.y;
    c.score = kp.response;  // the largest threshold at which the pixel is still a corner
    if (window.contains(cv::Point(c.x, c.y))) out.push_back(c);
  }
}

// Corners of `level` under the per-cell threshold rule (see the header): one pass over the level
// at the initial threshold, then a pass at the lower threshold over the cells left empty. Adds
// the number of cells and of cells that fell back to the lower threshold to the counters.
std::vector<Corner> DetectCorners(const Level& level, const OrbExtractorOptions& options,
                                  int* num_cells, int* num_retry_cells) {
  const cv::Rect window(level.x0, level.y0, level.x1 - level.x0, level.y1 - level.y0);
  std::vector<Corner> corners;
  std::vector<cv::KeyPoint> buffer;
  Fast(level.image, window, options.ini_fast_threshold, corners, buffer);

  const int cols = std::max(1, static_cast<int>(std::lround(window.width /
                                                            double(options.cell_size_px))));
  const int rows = std::max(1, static_cast<int>(std::lround(window.height /
                                                            double(options.cell_size_px))));
  // Cell c spans [edge(c), edge(c + 1)) in x with edge(c) = x0 + ceil(c * width / cols), so that
  // pixel x lies in cell floor((x - x0) * cols / width); likewise in y.
  const auto col_edge = [&](int c) { return window.x + (c * window.width + cols - 1) / cols; };
  const auto row_edge = [&](int r) { return window.y + (r * window.height + rows - 1) / rows; };
  std::vector<bool> occupied(static_cast<size_t>(cols) * rows, false);
  for (const Corner& c : corners) {
    const int cx = std::min(cols - 1, (c.x - window.x) * cols / window.width);
    const int cy = std::min(rows - 1, (c.y - window.y) * rows / window.height);
    occupied[static_cast<size_t>(cy) * cols + cx] = true;
  }
  *num_cells += cols * rows;
  if (options.min_fast_threshold == options.ini_fast_threshold) return corners;
  // Runs of empty cells along a cell row share one detector call (the per-call cost of
  // cv::FAST is comparable to scanning a cell).
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols;) {
      if (occupied[static_cast<size_t>(r) * cols + c]) {
        ++c;
        continue;
      }
      int end = c + 1;
      while (end < cols && !occupied[static_cast<size_t>(r) * cols + end]) ++end;
      const cv::Rect run(col_edge(c), row_edge(r), col_edge(end) - col_edge(c),
                         row_edge(r + 1) - row_edge(r));
      const size_t before = corners.size();
      Fast(level.image, run, options.min_fast_threshold, corners, buffer);
      std::vector<bool> filled(end - c, false);
      for (size_t k = before; k < corners.size(); ++k) {
        filled[std::min(cols - 1, (corners[k].x - window.x) * cols / window.width) - c] = true;
      }
      *num_retry_cells += static_cast<int>(std::count(filled.begin(), filled.end(), true));
      c = end;
    }
  }
  return corners;
}

// Splits `budget` over levels in proportion to `weights`, never giving a level more than its
// `available` corners: what a level cannot use goes to the others (water filling).
std::vector<int> AllocateBudget(int budget, const std::vector<double>& weights,
                                const std::vector<int>& available) {
  const size_t n = weights.size();
  std::vector<int> target(n, 0);
  std::vector<bool> active(n);
  for (size_t l = 0; l < n; ++l) active[l] = available[l] > 0;
  int remaining = budget;
  while (remaining > 0) {
    double weight_sum = 0.0;
    for (size_t l = 0; l < n; ++l) weight_sum += active[l] ? weights[l] : 0.0;
    if (weight_sum <= 0.0) break;
    bool saturated = false;
    for (size_t l = 0; l < n; ++l) {
      if (!active[l]) continue;
      const double share = remaining * weights[l] / weight_sum;
      if (available[l] - target[l] <= share) {
        saturated = true;
        active[l] = false;
        remaining -= available[l] - target[l];
        target[l] = available[l];
      }
    }
    if (saturated) continue;
    // No level saturates: every share is below its spare count, so rounding up fits too.
    int given = 0;
    for (size_t l = 0; l < n; ++l) {
      if (!active[l]) continue;
      const int add = static_cast<int>(std::floor(remaining * weights[l] / weight_sum));
      target[l] += add;
      given += add;
    }
    for (size_t l = 0; l < n && given < remaining; ++l) {
      if (active[l] && target[l] < available[l]) {
        ++target[l];
        ++given;
      }
    }
    break;
  }
  return target;
}

// Quadtree node over corners order[begin, end) inside [x0, x1) x [y0, y1).
struct Node {
  float x0, y0, x1, y1;
  int begin, end;
  int size() const { return end - begin; }
  // Nodes of one corner, or too small to separate integer positions, are final.
  bool splittable() const { return size() > 1 && (x1 - x0 >= 1.0F || y1 - y0 >= 1.0F); }
};

// Splits `node` into its non-empty quadrants, reordering `order` inside the node's range.
void SplitNode(const Node& node, const std::vector<Corner>& corners, std::vector<int>& order,
               std::vector<Node>& out) {
  const float mx = 0.5F * (node.x0 + node.x1);
  const float my = 0.5F * (node.y0 + node.y1);
  const auto first = order.begin() + node.begin;
  const auto last = order.begin() + node.end;
  const auto mid_y = std::partition(first, last, [&](int i) { return corners[i].y < my; });
  const auto mid_top = std::partition(first, mid_y, [&](int i) { return corners[i].x < mx; });
  const auto mid_bottom = std::partition(mid_y, last, [&](int i) { return corners[i].x < mx; });
  const auto at = [&](std::vector<int>::const_iterator it) {
    return static_cast<int>(it - order.cbegin());
  };
  const Node children[4] = {{node.x0, node.y0, mx, my, node.begin, at(mid_top)},
                            {mx, node.y0, node.x1, my, at(mid_top), at(mid_y)},
                            {node.x0, my, mx, node.y1, at(mid_y), at(mid_bottom)},
                            {mx, my, node.x1, node.y1, at(mid_bottom), node.end}};
  for (const Node& child : children) {
    if (child.size() > 0) out.push_back(child);
  }
}

// Keeps `target` corners spread over the window (ORB-SLAM's DistributeOctTree): all nodes are
// split in rounds, so node sizes follow the area, not the corner density, until one more round
// would overshoot; then the most populated nodes are split first until there are `target`
// nodes. Each node keeps its strongest corner.
std::vector<Corner> DistributeQuadtree(const std::vector<Corner>& corners, const Level& level,
                                       int target) {
  if (target <= 0) return {};
  if (static_cast<int>(corners.size()) <= target) return corners;

  std::vector<int> order(corners.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::vector<Node> nodes;

  // Initial nodes: about square columns over the window, as ORB-SLAM starts its quadtree.
  const float width = static_cast<float>(level.x1 - level.x0);
  const float height = static_cast<float>(level.y1 - level.y0);
  const int columns = std::max(1, static_cast<int>(std::lround(width / height)));
  const float column_w = width / columns;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return corners[a].x < corners[b].x; });
  int begin = 0;
  for (int c = 0; c < columns; ++c) {
    const float x1 = c + 1 == columns ? static_cast<float>(level.x1) : level.x0 + (c + 1) * column_w;
    int end = begin;
    while (end < static_cast<int>(order.size()) && corners[order[end]].x < x1) ++end;
    const Node node{level.x0 + c * column_w, static_cast<float>(level.y0), x1,
                    static_cast<float>(level.y1), begin, end};
    begin = end;
    if (node.size() > 0) nodes.push_back(node);
  }

  std::vector<Node> next;
  while (static_cast<int>(nodes.size()) < target) {
    int splittable = 0;
    for (const Node& node : nodes) splittable += node.splittable() ? 1 : 0;
    if (splittable == 0) break;
    if (static_cast<int>(nodes.size()) + 3 * splittable < target) {
      next.clear();
      for (const Node& node : nodes) {
        if (node.splittable()) {
          SplitNode(node, corners, order, next);
        } else {
          next.push_back(node);
        }
      }
      nodes.swap(next);
      continue;
    }
    // Final phase: largest first, children included, until the count is reached.
    auto by_size = [](const Node& a, const Node& b) { return a.size() < b.size(); };
    std::priority_queue<Node, std::vector<Node>, decltype(by_size)> open(by_size);
    next.clear();
    for (const Node& node : nodes) {
      (node.splittable() ? open.push(node) : next.push_back(node));
    }
    int num_nodes = static_cast<int>(nodes.size());
    std::vector<Node> children;
    while (num_nodes < target && !open.empty()) {
      const Node node = open.top();
      open.pop();
      children.clear();
      SplitNode(node, corners, order, children);
      num_nodes += static_cast<int>(children.size()) - 1;
      for (const Node& child : children) {
        (child.splittable() ? open.push(child) : next.push_back(child));
      }
    }
    for (; !open.empty(); open.pop()) next.push_back(open.top());
    nodes.swap(next);
    break;
  }

  std::vector<Corner> kept;
  kept.reserve(nodes.size());
  for (const Node& node : nodes) {
    int best = order[node.begin];
    for (int i = node.begin + 1; i < node.end; ++i) {
      if (corners[order[i]].score > corners[best].score) best = order[i];
    }
    kept.push_back(corners[best]);
  }
  // The last split may overshoot by up to three nodes: drop the weakest.
  if (static_cast<int>(kept.size()) > target) {
    std::nth_element(kept.begin(), kept.begin() + target, kept.end(),
                     [](const Corner& a, const Corner& b) { return a.score > b.score; });
    kept.resize(target);
  }
  return kept;
}

// Half-width of the orientation disc (radius kPatchRadius) on each row offset |v| from its
// centre: the disc holds the pixels (u, v) with |u| <= half_width[|v|].
std::vector<int> DiscHalfWidths() {
  std::vector<int> half_width(kPatchRadius + 1);
  for (int v = 0; v <= kPatchRadius; ++v) {
    const double extent = std::sqrt(static_cast<double>(kPatchRadius * kPatchRadius - v * v));
    half_width[v] = static_cast<int>(std::lround(extent));
  }
  return half_width;
}

// Orientation by the intensity centroid (Rosin 1999; Rublee et al., "ORB", ICCV 2011, section
// 3.2). With the disc's moments m_pq = sum over (u, v) in the disc of u^p v^q I(x + u, y + v), the
// centroid lies in the direction (m10, m01) from the corner and the angle is atan2(m01, m10), in
// degrees in [0, 360). Precondition: the disc lies inside the image.
float IntensityCentroidAngle(const cv::Mat& image, int x, int y,
                             const std::vector<int>& half_width) {
  int m10 = 0;
  int m01 = 0;
  for (int v = -kPatchRadius; v <= kPatchRadius; ++v) {
    const uchar* row = image.ptr<uchar>(y + v) + x;
    const int w = half_width[static_cast<size_t>(std::abs(v))];
    int row_mass = 0;
    int row_moment = 0;
    for (int u = -w; u <= w; ++u) {
      row_mass += row[u];
      row_moment += u * row[u];
    }
    m10 += row_moment;
    m01 += v * row_mass;
  }
  float angle = cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
  if (angle >= 360.0F) angle -= 360.0F;
  return angle;
}

}  // namespace

Status OrbExtractorOptions::Validate() const {
  if (num_features < 0) {
    return InvalidArgument("orb: num_features must be >= 0, got " + std::to_string(num_features));
  }
  if (!(scale_factor > 1.0) || scale_factor > 4.0) {
    return InvalidArgument("orb: scale_factor must be in (1, 4], got " +
                           std::to_string(scale_factor));
  }
  if (num_levels < 1 || num_levels > 32) {
    return InvalidArgument("orb: num_levels must be in [1, 32], got " + std::to_string(num_levels));
  }
  if (min_fast_threshold < 1 || min_fast_threshold > ini_fast_threshold ||
      ini_fast_threshold > 254) {
    return InvalidArgument("orb: need 1 <= min_fast_threshold <= ini_fast_threshold <= 254, got " +
                           std::to_string(min_fast_threshold) + " and " +
                           std::to_string(ini_fast_threshold));
  }
  if (edge_threshold_px < kPatchRadius + 1) {
    return InvalidArgument("orb: edge_threshold_px must be >= " +
                           std::to_string(kPatchRadius + 1) + ", got " +
                           std::to_string(edge_threshold_px));
  }
  if (cell_size_px < 8) {
    return InvalidArgument("orb: cell_size_px must be >= 8, got " + std::to_string(cell_size_px));
  }
  return Status::Ok();
}

Result<OrbExtractor> OrbExtractor::Create(const OrbExtractorOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  return OrbExtractor(options);
}

OrbExtractor::OrbExtractor(const OrbExtractorOptions& options) : options_(options) {
  level_scales_.resize(options_.num_levels);
  level_weights_.resize(options_.num_levels);
  double weight_sum = 0.0;
  for (int l = 0; l < options_.num_levels; ++l) {
    level_scales_[l] = static_cast<float>(std::pow(options_.scale_factor, l));
    // Budget proportional to the level's area.
    level_weights_[l] = 1.0 / (double(level_scales_[l]) * level_scales_[l]);
    weight_sum += level_weights_[l];
  }
  for (double& w : level_weights_) w /= weight_sum;
  disc_half_width_ = DiscHalfWidths();
}

float OrbExtractor::LevelScale(int octave) const {
  VLOC_CHECK(octave >= 0 && octave < options_.num_levels) << "octave " << octave;
  return level_scales_[octave];
}

Result<FeatureSet> OrbExtractor::Extract(const cv::Mat& image, OrbExtractionStats* stats) const {
  if (image.empty()) return InvalidArgument("orb: empty image");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    return InvalidArgument("orb: image must be 8-bit gray or BGR, got type " +
                           std::to_string(image.type()));
  }
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = image;
  }

  const int edge = options_.edge_threshold_px;
  Stopwatch watch;
  std::vector<Level> levels;
  levels.reserve(options_.num_levels);
  for (int l = 0; l < options_.num_levels; ++l) {
    Level level;
    if (l == 0) {
      level.image = gray;
    } else {
      const cv::Size size(cvRound(gray.cols / level_scales_[l]), cvRound(gray.rows / level_scales_[l]));
      if (size.width <= 2 * edge || size.height <= 2 * edge) break;
      cv::resize(levels.back().image, level.image, size, 0, 0, cv::INTER_LINEAR);
    }
    if (level.image.cols <= 2 * edge || level.image.rows <= 2 * edge) break;
    level.x0 = edge;
    level.y0 = edge;
    level.x1 = level.image.cols - edge;
    level.y1 = level.image.rows - edge;
    levels.push_back(std::move(level));
  }
  const int num_levels = static_cast<int>(levels.size());

  OrbExtractionStats local_stats;
  OrbExtractionStats& st = stats != nullptr ? *stats : local_stats;
  st = OrbExtractionStats();
  st.pyramid_ms = watch.ElapsedMs();
  watch.Restart();
  st.candidates_per_level.assign(num_levels, 0);
  st.kept_per_level.assign(num_levels, 0);
  for (int l = 0; l < num_levels; ++l) {
    levels[l].corners = DetectCorners(levels[l], options_, &st.num_cells, &st.num_retry_cells);
    st.candidates_per_level[l] = static_cast<int>(levels[l].corners.size());
  }
  std::vector<double> weights(level_weights_.begin(), level_weights_.begin() + num_levels);
  st.target_per_level = AllocateBudget(options_.num_features, weights, st.candidates_per_level);
  st.detect_ms = watch.ElapsedMs();

  FeatureSet features;
  features.model = "orb";
  features.descriptor_type = DescriptorType::kBinary;
  std::vector<cv::Mat> level_descriptors;
  for (int l = 0; l < num_levels; ++l) {
    const Level& level = levels[l];
    watch.Restart();
    const std::vector<Corner> kept = DistributeQuadtree(level.corners, level, st.target_per_level[l]);
    if (kept.empty()) continue;
    std::vector<cv::KeyPoint> cv_keypoints;
    cv_keypoints.reserve(kept.size());
    for (size_t i = 0; i < kept.size(); ++i) {
      const float angle =
          IntensityCentroidAngle(level.image, kept[i].x, kept[i].y, disc_half_width_);
      cv_keypoints.emplace_back(static_cast<float>(kept[i].x), static_cast<float>(kept[i].y),
                                static_cast<float>(kPatchSize), angle, kept[i].score, 0,
                                static_cast<int>(i));
    }
    st.distribute_ms += watch.ElapsedMs();
    watch.Restart();
    // rBRIEF on the level image (ORB smooths it with a 7x7 Gaussian, sigma 2, first). ORB drops
    // keypoints within edge_threshold_px of the border (ours lie inside); descriptor row i belongs
    // to the returned cv_keypoints[i] either way.
    cv::Ptr<cv::ORB> orb = cv::ORB::create(static_cast<int>(kept.size()), 1.2F, 1, edge, 0, 2,
                                           cv::ORB::HARRIS_SCORE, kPatchSize,
                                           options_.ini_fast_threshold);
    cv::Mat descriptors;
    orb->compute(level.image, cv_keypoints, descriptors);
    if (cv_keypoints.empty()) continue;
    VLOC_CHECK_EQ(descriptors.cols, kDescriptorBytes);
    // Coordinates in level 0: a pixel centre u of a level maps to (u + 0.5) * ratio - 0.5.
    const float ratio_x = static_cast<float>(gray.cols) / level.image.cols;
    const float ratio_y = static_cast<float>(gray.rows) / level.image.rows;
    for (const cv::KeyPoint& kp : cv_keypoints) {
      Keypoint out;
      out.x = (kp.pt.x + 0.5F) * ratio_x - 0.5F;
      out.y = (kp.pt.y + 0.5F) * ratio_y - 0.5F;
      out.score = kp.response;
      out.octave = l;
      out.scale = level_scales_[l];
      out.angle_deg = kp.angle;
      features.keypoints.push_back(out);
    }
    level_descriptors.push_back(descriptors);
    st.kept_per_level[l] = static_cast<int>(cv_keypoints.size());
    st.describe_ms += watch.ElapsedMs();
  }
  if (level_descriptors.empty()) {
    features.descriptors = cv::Mat(0, kDescriptorBytes, CV_8U);
  } else {
    cv::vconcat(level_descriptors, features.descriptors);
  }
  return features;
}

}  // namespace vloc
