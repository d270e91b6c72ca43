#include "vloc/localization/pnp_ransac.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>

namespace vloc {

Status PnpRansacOptions::Validate() const {
  if (!(max_error_px > 0)) return InvalidArgument("ransac.max_error_px must be > 0");
  if (!(confidence > 0 && confidence < 1)) return InvalidArgument("ransac.confidence must be in (0, 1)");
  if (max_iterations < 1) return InvalidArgument("ransac.max_iterations must be >= 1");
  if (min_inliers < 4) return InvalidArgument("ransac.min_inliers must be >= 4");
  return Status::Ok();
}

std::optional<PnpRansacResult> EstimatePoseRansac(const std::vector<Eigen::Vector3d>& points_in_world,
                                                  const std::vector<Eigen::Vector2d>& pixels,
                                                  const optim::PinholeIntrinsics& intrinsics,
                                                  const PnpRansacOptions& options) {
  VLOC_CHECK(options.Validate().ok()) << options.Validate().ToString();
  VLOC_CHECK(points_in_world.size() == pixels.size()) << "points and pixels differ in count";
  const size_t count = points_in_world.size();
  if (count < static_cast<size_t>(std::max(4, options.min_inliers))) return std::nullopt;
  cv::Mat object(static_cast<int>(count), 3, CV_64F);
  cv::Mat image(static_cast<int>(count), 2, CV_64F);
  for (size_t i = 0; i < count; ++i) {
    const int row = static_cast<int>(i);
    for (int c = 0; c < 3; ++c) object.at<double>(row, c) = points_in_world[i][c];
    image.at<double>(row, 0) = pixels[i].x();
    image.at<double>(row, 1) = pixels[i].y();
  }
  cv::Mat camera_matrix = (cv::Mat_<double>(3, 3) << intrinsics.fx, 0, intrinsics.cx, 0,
                           intrinsics.fy, intrinsics.cy, 0, 0, 1);
  cv::UsacParams params;
  params.confidence = options.confidence;
  params.maxIterations = options.max_iterations;
  params.threshold = options.max_error_px;
  params.randomGeneratorState = options.seed;
  params.sampler = cv::SAMPLING_UNIFORM;
  params.score = cv::SCORE_METHOD_MSAC;
  params.loMethod = cv::LOCAL_OPTIM_INNER_LO;
  params.isParallel = false;
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  bool found = false;
  try {
    found = cv::solvePnPRansac(object, image, camera_matrix, cv::noArray(), rvec, tvec, inliers, params);
  } catch (const cv::Exception&) {
    // USAC throws on degenerate samples it cannot recover from; that is "no pose" here.
    return std::nullopt;
  }
  if (!found || static_cast<int>(inliers.size()) < options.min_inliers) return std::nullopt;
  cv::Mat rotation_cv;
  cv::Rodrigues(rvec, rotation_cv);
  Eigen::Matrix3d rotation;
  cv::cv2eigen(rotation_cv, rotation);
  Eigen::Vector3d translation;
  cv::cv2eigen(tvec, translation);
  if (!rotation.allFinite() || !translation.allFinite()) return std::nullopt;
  PnpRansacResult result;
  result.cam_from_world = Rigid3d(Eigen::Quaterniond(rotation), translation);
  result.inliers = std::move(inliers);
  std::sort(result.inliers.begin(), result.inliers.end());
  return result;
}

}  // namespace vloc
