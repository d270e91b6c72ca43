#include "vloc/dataset/stereo_rectifier.h"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

namespace vloc {
namespace {

// OpenCV's K and distortion vector: (k1, k2, p1, p2) for pinhole/radtan (cv::), (k1, k2, k3, k4)
// for kannala_brandt (cv::fisheye::, the same equidistant model).
void ToOpenCv(const Camera& camera, cv::Mat* k, cv::Mat* distortion) {
  *k =
      (cv::Mat_<double>(3, 3) << camera.fx(), 0, camera.cx(), 0, camera.fy(), camera.cy(), 0, 0, 1);
  *distortion = cv::Mat::zeros(1, 4, CV_64F);
  if (camera.model() != CameraModelId::kPinhole) {
    for (int i = 0; i < 4; ++i) distortion->at<double>(0, i) = camera.params()[4 + i];
  }
}

Rigid3d RotationFromCv(const cv::Mat& r) {
  Eigen::Matrix3d rotation;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rotation(i, j) = r.at<double>(i, j);
  }
  return Rigid3d(Eigen::Quaterniond(rotation), Eigen::Vector3d::Zero());
}

Status CheckCamera(const Camera& camera, const char* side) {
  return camera.Validate().WithContext(std::string("stereo rectification: ") + side);
}

}  // namespace

Result<StereoRectifier> StereoRectifier::Create(const StereoRig& rig) {
  VLOC_RETURN_IF_ERROR(CheckCamera(rig.left, "left"));
  VLOC_RETURN_IF_ERROR(CheckCamera(rig.right, "right"));
  const bool fisheye = rig.left.model() == CameraModelId::kKannalaBrandt;
  if (fisheye != (rig.right.model() == CameraModelId::kKannalaBrandt)) {
    return Status(StatusCode::kUnimplemented,
                  std::string("stereo rectification: a kannala_brandt camera paired with a ") +
                      (fisheye ? rig.right.model_name() : rig.left.model_name()) +
                      " one is not supported");
  }
  if (rig.left.width() != rig.right.width() || rig.left.height() != rig.right.height()) {
    return InvalidArgument(
        "stereo rectification: image sizes differ (" + std::to_string(rig.left.width()) + "x" +
        std::to_string(rig.left.height()) + " vs " + std::to_string(rig.right.width()) + "x" +
        std::to_string(rig.right.height()) + ")");
  }
  const Eigen::Vector3d& t = rig.right_from_left.translation;
  if (!t.allFinite() || t.norm() < 1e-6) {
    return InvalidArgument("stereo rectification: baseline is ~0 or not finite");
  }
  // The left camera centre seen from the right camera is t; the right camera lies along +x of the
  // left one when t.x() < 0 (and the x offset dominates), which is what a horizontal rectification
  // with the right image second requires.
  if (!(-t.x() > std::max(std::abs(t.y()), std::abs(t.z())))) {
    return InvalidArgument(
        "stereo rectification: the right camera is not to the right of the left one "
        "(right_from_left translation must be mostly along -x)");
  }

  cv::Mat k_left, d_left, k_right, d_right;
  ToOpenCv(rig.left, &k_left, &d_left);
  ToOpenCv(rig.right, &k_right, &d_right);
  const Eigen::Matrix3d rotation = rig.right_from_left.rotation.toRotationMatrix();
  cv::Mat r(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.at<double>(i, j) = rotation(i, j);
  }
  const cv::Mat translation = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());

  StereoRectifier rectifier;
  rectifier.raw_size_ = cv::Size(rig.left.width(), rig.left.height());
  cv::Mat r_left, r_right, p_left, p_right, q;
  if (fisheye) {
    // balance 0: the rectified image holds only valid pixels, like alpha 0 below.
    cv::fisheye::stereoRectify(k_left, d_left, k_right, d_right, rectifier.raw_size_, r,
                               translation, r_left, r_right, p_left, p_right, q,
                               cv::CALIB_ZERO_DISPARITY, rectifier.raw_size_, /*balance=*/0.0);
  } else {
    cv::stereoRectify(k_left, d_left, k_right, d_right, rectifier.raw_size_, r, translation, r_left,
                      r_right, p_left, p_right, q, cv::CALIB_ZERO_DISPARITY,
                      /*alpha=*/0, rectifier.raw_size_);
  }
  // P_right = [K | K (-baseline, 0, 0)^T] for a horizontal rectification.
  const double fx = p_left.at<double>(0, 0);
  rectifier.baseline_m_ = -p_right.at<double>(0, 3) / fx;
  if (!(rectifier.baseline_m_ > 0) || std::abs(p_right.at<double>(1, 3)) > 1e-9 * fx) {
    return Internal("stereo rectification: cv::stereoRectify returned a non-horizontal rig");
  }
  rectifier.rectified_camera_ =
      Camera::Pinhole(rig.left.width(), rig.left.height(), fx, p_left.at<double>(1, 1),
                      p_left.at<double>(0, 2), p_left.at<double>(1, 2));
  VLOC_RETURN_IF_ERROR(
      rectifier.rectified_camera_.Validate().WithContext("stereo rectification: rectified camera"));
  rectifier.rectified_from_left_ = RotationFromCv(r_left);
  rectifier.rectified_from_right_ = RotationFromCv(r_right);

  auto init_maps = [&](const cv::Mat& k, const cv::Mat& d, const cv::Mat& r_rect, const cv::Mat& p,
                       cv::Mat* map1, cv::Mat* map2) {
    if (fisheye) {
      cv::fisheye::initUndistortRectifyMap(k, d, r_rect, p, rectifier.raw_size_, CV_16SC2, *map1,
                                           *map2);
    } else {
      cv::initUndistortRectifyMap(k, d, r_rect, p, rectifier.raw_size_, CV_16SC2, *map1, *map2);
    }
  };
  init_maps(k_left, d_left, r_left, p_left, &rectifier.left_map1_, &rectifier.left_map2_);
  init_maps(k_right, d_right, r_right, p_right, &rectifier.right_map1_, &rectifier.right_map2_);
  return rectifier;
}

void StereoRectifier::Rectify(const cv::Mat& left_raw, const cv::Mat& right_raw, cv::Mat* left,
                              cv::Mat* right) const {
  VLOC_CHECK(left_raw.size() == raw_size_ && right_raw.size() == raw_size_)
      << "Rectify: raw images must be " << raw_size_.width << "x" << raw_size_.height << ", got "
      << left_raw.cols << "x" << left_raw.rows << " and " << right_raw.cols << "x"
      << right_raw.rows;
  VLOC_CHECK(left != nullptr && right != nullptr && left->data != left_raw.data &&
             right->data != right_raw.data)
      << "Rectify: outputs must be distinct from the inputs";
  cv::remap(left_raw, *left, left_map1_, left_map2_, cv::INTER_LINEAR);
  cv::remap(right_raw, *right, right_map1_, right_map2_, cv::INTER_LINEAR);
}

}  // namespace vloc
