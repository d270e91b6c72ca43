#include "vloc/matching/row_correlation.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "vloc/util/check.h"

namespace vloc {
namespace {

// The left patch is copied once, zero-mean, in float; the sums are in double so that 8-bit and
// float images of equal values give equal scores.
template <typename Pixel>
bool Scan(const cv::Mat& left, const cv::Mat& right, int u, int v, int h, int min_disparity,
          int max_disparity, RowZnccScan* scan) {
  scan->scores.clear();
  scan->left_stddev = 0.0F;
  scan->first_disparity = min_disparity;
  if (v - h < 0 || v + h >= left.rows || u - h < 0 || u + h >= left.cols) return false;
  const int size = 2 * h + 1;
  const int n = size * size;
  std::vector<float>& patch = scan->left_patch;
  patch.resize(static_cast<size_t>(n));
  double mean = 0.0;
  for (int dy = -h, i = 0; dy <= h; ++dy) {
    const Pixel* row = left.ptr<Pixel>(v + dy) + u;
    for (int dx = -h; dx <= h; ++dx, ++i) mean += patch[i] = static_cast<float>(row[dx]);
  }
  mean /= n;
  double norm = 0.0;  // sum of squared deviations of the left patch
  for (float& p : patch) {
    p = static_cast<float>(p - mean);
    norm += static_cast<double>(p) * p;
  }
  scan->left_stddev = static_cast<float>(std::sqrt(norm / n));
  // Right patches centred on u - d must fit: h <= u - d <= cols - 1 - h.
  const int first = std::max(min_disparity, u + h - (right.cols - 1));
  const int last = std::min(max_disparity, u - h);
  scan->first_disparity = first;
  if (first > last) return true;
  scan->scores.assign(static_cast<size_t>(last - first + 1), -1.0F);
  for (int d = first; d <= last; ++d) {
    double sum = 0.0;
    double sum_sq = 0.0;
    double cross = 0.0;
    for (int dy = -h, i = 0; dy <= h; ++dy) {
      const Pixel* row = right.ptr<Pixel>(v + dy) + (u - d);
      for (int dx = -h; dx <= h; ++dx, ++i) {
        const double q = row[dx];
        sum += q;
        sum_sq += q * q;
        cross += patch[i] * q;
      }
    }
    const double var = sum_sq - sum * sum / n;
    if (var > 1e-6) scan->scores[d - first] = static_cast<float>(cross / std::sqrt(norm * var));
  }
  return true;
}

}  // namespace

int RowZnccScan::BestIndex() const {
  if (scores.empty()) return -1;
  return static_cast<int>(std::max_element(scores.begin(), scores.end()) - scores.begin());
}

bool ScanRowZncc(const cv::Mat& left, const cv::Mat& right, int u, int v, int half_window,
                 int min_disparity, int max_disparity, RowZnccScan* scan) {
  VLOC_CHECK(scan != nullptr);
  VLOC_CHECK(half_window >= 1) << "ScanRowZncc: half_window must be >= 1";
  VLOC_CHECK(left.type() == right.type() && left.size() == right.size())
      << "ScanRowZncc: the images must have one type and size";
  if (left.type() == CV_8UC1) {
    return Scan<uchar>(left, right, u, v, half_window, min_disparity, max_disparity, scan);
  }
  VLOC_CHECK(left.type() == CV_32FC1) << "ScanRowZncc: images must be CV_8UC1 or CV_32FC1";
  return Scan<float>(left, right, u, v, half_window, min_disparity, max_disparity, scan);
}

double ParabolaPeakOffset(double before, double at, double after) {
  // y(x) = a x^2 + b x + c through the three samples: a = (before + after) / 2 - at,
  // b = (after - before) / 2; the vertex is at -b / (2a), a maximum for a < 0.
  const double curvature = before - 2.0 * at + after;  // 2a
  if (!(curvature < 0.0)) return 0.0;
  return std::clamp(0.5 * (before - after) / curvature, -0.5, 0.5);
}

bool IsUniquePeak(const std::vector<float>& scores, int best, int exclusion, float margin) {
  const float limit = scores[static_cast<size_t>(best)] - margin;
  for (int k = 0; k < static_cast<int>(scores.size()); ++k) {
    if (std::abs(k - best) > exclusion && scores[static_cast<size_t>(k)] >= limit) return false;
  }
  return true;
}

}  // namespace vloc
