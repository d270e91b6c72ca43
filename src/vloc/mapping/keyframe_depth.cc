#include "vloc/mapping/keyframe_depth.h"

#include <algorithm>
#include <cmath>

#include "vloc/matching/descriptor_matcher.h"
#include "vloc/matching/keypoint_grid.h"
#include "vloc/util/check.h"

namespace vloc {

std::vector<size_t> SelectKeyframes(const std::vector<std::optional<Rigid3d>>& world_from_cam,
                                    double min_distance_m, double min_angle_deg,
                                    size_t max_keyframes) {
  std::vector<size_t> selected;
  std::optional<Rigid3d> last;
  for (size_t i = 0; i < world_from_cam.size(); ++i) {
    if (!world_from_cam[i]) continue;
    const Rigid3d& pose = *world_from_cam[i];
    if (last) {
      const double distance = (pose.translation - last->translation).norm();
      const double angle_deg = pose.rotation.angularDistance(last->rotation) * 180.0 / M_PI;
      if (distance < min_distance_m && angle_deg < min_angle_deg) continue;
    }
    selected.push_back(i);
    last = pose;
  }
  if (max_keyframes > 0 && selected.size() > max_keyframes) {
    std::vector<size_t> thinned;
    for (size_t k = 0; k < max_keyframes; ++k) {
      thinned.push_back(selected[k * selected.size() / max_keyframes]);
    }
    selected = thinned;
  }
  return selected;
}

Status StereoDepthOptions::Validate() const {
  if (!(row_tolerance_px >= 0)) return InvalidArgument("stereo depth: row_tolerance_px must be >= 0");
  if (!(min_disparity_px > 0)) return InvalidArgument("stereo depth: min_disparity_px must be > 0");
  if (!(min_depth_m > 0)) return InvalidArgument("stereo depth: min_depth_m must be > 0");
  if (!(ratio > 0 && ratio <= 1)) return InvalidArgument("stereo depth: ratio must be in (0, 1]");
  return Status::Ok();
}

Result<std::vector<float>> StereoDepth(const FeatureSet& left, const FeatureSet& right, double fx,
                                       double baseline_m, const StereoDepthOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  std::vector<float> depth(left.size(), 0.0F);
  if (left.empty() || right.empty()) return depth;
  if (left.descriptor_type != right.descriptor_type || left.descriptors.cols != right.descriptors.cols ||
      left.descriptors.type() != right.descriptors.type()) {
    return InvalidArgument("stereo depth: left and right descriptors differ in type or width");
  }
  if (!(fx > 0 && baseline_m > 0)) return InvalidArgument("stereo depth: fx and baseline must be > 0");
  const bool binary = left.descriptor_type == DescriptorType::kBinary;
  const float max_distance = binary ? options.max_binary_distance : options.max_float_distance;
  const float max_disparity = static_cast<float>(fx * baseline_m / options.min_depth_m);
  // Right keypoints sorted by row for the row band query.
  std::vector<int> order(right.size());
  for (size_t k = 0; k < right.size(); ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return right.keypoints[a].y < right.keypoints[b].y; });
  std::vector<float> ys(order.size());
  for (size_t k = 0; k < order.size(); ++k) ys[k] = right.keypoints[order[k]].y;
  for (size_t l = 0; l < left.size(); ++l) {
    const Keypoint& kl = left.keypoints[l];
    const float tolerance = options.row_tolerance_px * (binary ? kl.scale : 1.0F);
    auto it = std::lower_bound(ys.begin(), ys.end(), kl.y - tolerance);
    float best = std::numeric_limits<float>::infinity(), second = best;
    int best_index = -1;
    for (; it != ys.end() && *it <= kl.y + tolerance; ++it) {
      const int r = order[it - ys.begin()];
      const Keypoint& kr = right.keypoints[r];
      const float disparity = kl.x - kr.x;
      if (disparity < options.min_disparity_px || disparity > max_disparity) continue;
      if (binary && std::abs(kr.octave - kl.octave) > 1) continue;
      const float d = binary ? static_cast<float>(HammingDistance(left.descriptors.ptr<uchar>(static_cast<int>(l)),
                                                                  right.descriptors.ptr<uchar>(r),
                                                                  left.descriptors.cols))
                             : static_cast<float>(cv::norm(left.descriptors.row(static_cast<int>(l)),
                                                           right.descriptors.row(r), cv::NORM_L2));
      if (d < best) {
        second = best;
        best = d;
        best_index = r;
      } else if (d < second) {
        second = d;
      }
    }
    if (best_index < 0 || best > max_distance) continue;
    if (std::isfinite(second) && !(best < options.ratio * second)) continue;
    const float disparity = kl.x - right.keypoints[best_index].x;
    depth[l] = static_cast<float>(fx * baseline_m / disparity);
  }
  return depth;
}

std::vector<float> DepthFromImage(const cv::Mat& depth, const std::vector<Keypoint>& keypoints) {
  VLOC_CHECK(depth.type() == CV_32FC1) << "DepthFromImage needs a CV_32FC1 depth image";
  std::vector<float> out(keypoints.size(), 0.0F);
  for (size_t k = 0; k < keypoints.size(); ++k) {
    const int x = static_cast<int>(std::lround(keypoints[k].x));
    const int y = static_cast<int>(std::lround(keypoints[k].y));
    if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) continue;
    const float z = depth.at<float>(y, x);
    if (std::isfinite(z) && z > 0) out[k] = z;
  }
  return out;
}

}  // namespace vloc
