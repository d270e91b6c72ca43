#include "vloc/mapping/patch_stereo.h"

#include "vloc/mapping/subpixel_refine.h"
#include "vloc/matching/row_correlation.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace vloc {
namespace {

cv::Mat ToGrayFloat(const cv::Mat& image) {
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = image;
  }
  cv::Mat out;
  gray.convertTo(out, CV_32F);
  return out;
}

}  // namespace

Status PatchStereoOptions::Validate() const {
  if (half_window < 1) return InvalidArgument("patch stereo: half_window must be >= 1");
  if (!(min_disparity_px > 0)) return InvalidArgument("patch stereo: min_disparity_px must be > 0");
  if (!(min_depth_m > 0)) return InvalidArgument("patch stereo: min_depth_m must be > 0");
  if (!(min_score > -1 && min_score <= 1)) return InvalidArgument("patch stereo: min_score must be in (-1, 1]");
  if (!(uniqueness_margin >= 0)) return InvalidArgument("patch stereo: uniqueness_margin must be >= 0");
  if (!(min_stddev >= 0)) return InvalidArgument("patch stereo: min_stddev must be >= 0");
  return Status::Ok();
}

Result<std::vector<float>> PatchStereoDepth(const cv::Mat& left, const cv::Mat& right,
                                            const std::vector<Keypoint>& keypoints, double fx,
                                            double baseline_m, const PatchStereoOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  if (left.depth() != CV_8U || right.depth() != CV_8U || left.size() != right.size() ||
      (left.channels() != 1 && left.channels() != 3) || left.channels() != right.channels()) {
    return InvalidArgument("patch stereo: needs two 8-bit images of one size and channel count");
  }
  if (!(fx > 0 && baseline_m > 0)) return InvalidArgument("patch stereo: fx and baseline must be > 0");
  const cv::Mat l = ToGrayFloat(left), r = ToGrayFloat(right);
  cv::Mat l8, r8;
  if (options.refine) {
    l.convertTo(l8, CV_8U);
    r.convertTo(r8, CV_8U);
  }
  SubpixelOptions align;
  align.half_window = options.half_window;
  align.search_px = 1;
  align.min_score = options.min_score;
  align.min_stddev = options.min_stddev;
  const int w = options.half_window;
  const int d_min = std::max(1, static_cast<int>(std::ceil(options.min_disparity_px)));
  const int d_max_range = static_cast<int>(fx * baseline_m / options.min_depth_m);
  std::vector<float> depth(keypoints.size(), 0.0F);
  RowZnccScan scan;
  for (size_t k = 0; k < keypoints.size(); ++k) {
    const int u = static_cast<int>(std::lround(keypoints[k].x));
    const int v = static_cast<int>(std::lround(keypoints[k].y));
    if (!ScanRowZncc(l, r, u, v, w, d_min, d_max_range, &scan)) continue;
    if (scan.left_stddev < options.min_stddev) continue;
    if (scan.last_disparity() - d_min < 2) continue;
    const std::vector<float>& scores = scan.scores;
    const int best = scan.BestIndex();
    if (scores[best] < options.min_score || best == 0 ||
        best == static_cast<int>(scores.size()) - 1) {
      continue;
    }
    if (!IsUniquePeak(scores, best, 2, options.uniqueness_margin)) continue;
    const double offset = ParabolaPeakOffset(scores[best - 1], scores[best], scores[best + 1]);
    // The patch sits at the rounded pixel; the keypoint's own sub-pixel offset moves both images.
    double disparity = scan.first_disparity + best + offset;
    if (options.refine) {
      const SubpixelAlignment a = AlignPatch(l8, cv::Point2d(u, v), r8, cv::Point2d(u - std::lround(disparity), v), align);
      if (!a.ok || std::abs(a.position_px.y - v) > 0.5 || std::abs(u - a.position_px.x - disparity) > 1.0) continue;
      disparity = u - a.position_px.x;
      if (!(disparity >= d_min)) continue;
    }
    depth[k] = static_cast<float>(fx * baseline_m / disparity);
  }
  return depth;
}

}  // namespace vloc
