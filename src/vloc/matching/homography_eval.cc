#include "vloc/matching/homography_eval.h"

#include <opencv2/core.hpp>

#include <cmath>

#include "vloc/util/check.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

cv::Point2d Warp(const cv::Matx33d& h, double x, double y) {
  const cv::Vec3d p = h * cv::Vec3d(x, y, 1.0);
  return {p[0] / p[2], p[1] / p[2]};
}

bool Inside(const cv::Point2d& p, cv::Size size) {
  return p.x >= 0.0 && p.y >= 0.0 && p.x <= size.width - 1.0 && p.y <= size.height - 1.0;
}

// Counts the keypoints of `from` that land inside `to_size` and how many of them have a keypoint
// of `to` within eps (brute force; sets are ~1000 points).
std::pair<int, int> CountRepeated(const FeatureSet& from, const FeatureSet& to,
                                  const cv::Matx33d& to_from_from, cv::Size to_size, double eps) {
  int visible = 0;
  int repeated = 0;
  const double eps2 = eps * eps;
  for (const Keypoint& k : from.keypoints) {
    const cv::Point2d w = Warp(to_from_from, k.x, k.y);
    if (!Inside(w, to_size)) continue;
    ++visible;
    for (const Keypoint& q : to.keypoints) {
      const double dx = q.x - w.x;
      const double dy = q.y - w.y;
      if (dx * dx + dy * dy <= eps2) {
        ++repeated;
        break;
      }
    }
  }
  return {visible, repeated};
}

}  // namespace

HomographyPairMetrics EvaluateHomographyPair(const FeatureSet& a, const FeatureSet& b,
                                             const cv::Matx33d& b_from_a, cv::Size size_a,
                                             cv::Size size_b,
                                             const std::vector<Match>& matches,
                                             const HomographyEvalOptions& options) {
  HomographyPairMetrics metrics;
  metrics.num_keypoints_a = static_cast<int>(a.size());
  metrics.num_keypoints_b = static_cast<int>(b.size());
  const cv::Matx33d a_from_b = b_from_a.inv();
  const auto [visible_a, repeated_a] =
      CountRepeated(a, b, b_from_a, size_b, options.repeatability_px);
  const auto [visible_b, repeated_b] =
      CountRepeated(b, a, a_from_b, size_a, options.repeatability_px);
  if (visible_a + visible_b > 0) {
    metrics.repeatability =
        static_cast<double>(repeated_a + repeated_b) / static_cast<double>(visible_a + visible_b);
  }
  metrics.num_matches = static_cast<int>(matches.size());
  metrics.thresholds_px = options.thresholds_px;
  metrics.mma.assign(options.thresholds_px.size(), 0.0);
  if (matches.empty()) return metrics;
  for (const Match& m : matches) {
    VLOC_CHECK(m.query >= 0 && m.query < static_cast<int>(a.size()) && m.train >= 0 &&
               m.train < static_cast<int>(b.size()))
        << "EvaluateHomographyPair: match (" << m.query << ", " << m.train << ") out of range";
    const Keypoint& ka = a.keypoints[m.query];
    const Keypoint& kb = b.keypoints[m.train];
    const cv::Point2d w = Warp(b_from_a, ka.x, ka.y);
    const double error = std::hypot(w.x - kb.x, w.y - kb.y);
    for (size_t t = 0; t < options.thresholds_px.size(); ++t) {
      if (error <= options.thresholds_px[t]) metrics.mma[t] += 1.0;
    }
  }
  for (double& v : metrics.mma) v /= static_cast<double>(matches.size());
  return metrics;
}

Result<cv::Matx33d> ReadHomography(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path));
  cv::Matx33d h;
  int row = 0;
  for (const TextLine& line : lines) {
    const std::vector<std::string> fields = SplitFields(line.text);
    const std::string where = path + ":" + std::to_string(line.number);
    if (row >= 3) return ParseError(where + ": more than 3 rows in a homography file");
    if (fields.size() != 3) {
      return ParseError(where + ": expected 3 numbers, found " + std::to_string(fields.size()));
    }
    for (int c = 0; c < 3; ++c) {
      if (!ParseDouble(fields[c], &h(row, c))) {
        return ParseError(where + ": not a number '" + fields[c] + "'");
      }
    }
    ++row;
  }
  if (row != 3) {
    return ParseError(path + ": expected 3 rows in a homography file, found " +
                      std::to_string(row));
  }
  if (std::abs(cv::determinant(h)) < 1e-12) return ParseError(path + ": singular homography");
  return h;
}

}  // namespace vloc
