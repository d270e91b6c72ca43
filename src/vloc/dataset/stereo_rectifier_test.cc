// Stereo rectification: frame conventions and baseline on a synthetic rig (exact), input checks,
// and the row alignment of tracked corners on real EuRoC images.

#include "vloc/dataset/stereo_rectifier.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <vector>

#include "vloc/geometry/rigid3d.h"
#include "vloc/testing/random.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

Camera EurocLeft() {
  return *Camera::Create(
      CameraModelId::kRadTan, 752, 480,
      {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
}
Camera EurocRight() {
  return *Camera::Create(
      CameraModelId::kRadTan, 752, 480,
      {457.587, 456.134, 379.999, 255.238, -0.28368365, 0.07451284, -0.00010473, -3.55590700e-05});
}

Camera Fisheye(double cx_offset) {
  return *Camera::Create(CameraModelId::kKannalaBrandt, 512, 512,
                         {190.978, 190.973, 254.932 + cx_offset, 256.897, 0.0034823, 0.000715,
                          -0.0020532, 0.00020293});
}

// A rig with a 0.11 m baseline and a small relative rotation, like EuRoC's: the EuRoC radtan
// cameras, or two fisheye cameras.
StereoRig SyntheticRig(CameraModelId model = CameraModelId::kRadTan) {
  const Eigen::Vector3d left_in_right(-0.11, 0.002, -0.001);
  const Rigid3d right_from_left(ExpSO3(Eigen::Vector3d(0.004, -0.006, 0.002)), left_in_right);
  if (model == CameraModelId::kKannalaBrandt) return {Fisheye(0), Fisheye(3), right_from_left};
  return {EurocLeft(), EurocRight(), right_from_left};
}

class StereoRectifierRigTest : public ::testing::TestWithParam<CameraModelId> {};

// Rectified pixel of a raw pixel: undistort, rotate into the rectified frame, project.
Eigen::Vector2d RectifiedPixel(const Camera& raw, const Rigid3d& rectified_from_raw,
                               const Camera& rectified, const Eigen::Vector2d& raw_pixel) {
  Eigen::Vector2d pixel;
  rectified.Project(rectified_from_raw.rotation * raw.Unproject(raw_pixel), &pixel);
  return pixel;
}

TEST_P(StereoRectifierRigTest, SyntheticRigHasEqualRowsAndDisparityFromBaseline) {
  const StereoRig rig = SyntheticRig(GetParam());
  const auto rectifier = StereoRectifier::Create(rig);
  ASSERT_TRUE(rectifier.ok()) << rectifier.status().ToString();
  EXPECT_NEAR(rectifier->baseline_m(), rig.right_from_left.translation.norm(), 1e-9);
  const Camera& rectified = rectifier->rectified_camera();
  EXPECT_EQ(rectified.model(), CameraModelId::kPinhole);
  EXPECT_EQ(rectified.width(), rig.left.width());
  EXPECT_TRUE(rectified.Validate().ok());
  // The rectified right frame is the rectified left frame shifted by the baseline along +x.
  const Rigid3d right_rect_from_left_rect = rectifier->rectified_from_right() *
                                            rig.right_from_left *
                                            rectifier->rectified_from_left().Inverse();
  EXPECT_LT(right_rect_from_left_rect.RotationAngle(), 1e-9);
  EXPECT_LT(
      (right_rect_from_left_rect.translation - Eigen::Vector3d(-rectifier->baseline_m(), 0, 0))
          .norm(),
      1e-9);

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> lateral(-1.5, 1.5);
  std::uniform_real_distribution<double> depth(1.0, 10.0);
  int checked = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d xy = testing::DrawVector<2>(lateral, rng);
    const Eigen::Vector3d point_in_left(xy.x(), xy.y(), depth(rng));
    Eigen::Vector2d raw_left, raw_right;
    if (rig.left.Project(point_in_left, &raw_left) != ProjectionStatus::kSuccessful ||
        rig.right.Project(rig.right_from_left * point_in_left, &raw_right) !=
            ProjectionStatus::kSuccessful) {
      continue;
    }
    const Eigen::Vector2d left =
        RectifiedPixel(rig.left, rectifier->rectified_from_left(), rectified, raw_left);
    const Eigen::Vector2d right =
        RectifiedPixel(rig.right, rectifier->rectified_from_right(), rectified, raw_right);
    const double depth_rect = (rectifier->rectified_from_left() * point_in_left).z();
    EXPECT_NEAR(left.y(), right.y(), 1e-6);
    EXPECT_NEAR(left.x() - right.x(), rectified.fx() * rectifier->baseline_m() / depth_rect, 1e-6);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// The remap tables agree with the geometry: a bright dot at a raw pixel lands at its rectified
// pixel.
TEST_P(StereoRectifierRigTest, RectifiedImageMovesPixelsWhereTheGeometrySays) {
  const StereoRig rig = SyntheticRig(GetParam());
  const auto rectifier = StereoRectifier::Create(rig);
  ASSERT_TRUE(rectifier.ok());
  const double w = rig.left.width();
  const double h = rig.left.height();
  for (const Eigen::Vector2d& raw_pixel :
       {Eigen::Vector2d(std::round(0.4 * w), std::round(0.35 * h)),
        Eigen::Vector2d(std::round(0.6 * w), std::round(0.7 * h))}) {
    cv::Mat left_raw = cv::Mat::zeros(rig.left.height(), rig.left.width(), CV_32F);
    cv::circle(left_raw,
               cv::Point(static_cast<int>(raw_pixel.x()), static_cast<int>(raw_pixel.y())), 3,
               cv::Scalar(1.0), cv::FILLED);
    cv::Mat left, right;
    rectifier->Rectify(left_raw, left_raw, &left, &right);
    ASSERT_EQ(left.size(), left_raw.size());
    const cv::Moments moments = cv::moments(left);
    ASSERT_GT(moments.m00, 0);
    const Eigen::Vector2d centroid(moments.m10 / moments.m00, moments.m01 / moments.m00);
    const Eigen::Vector2d expected = RectifiedPixel(rig.left, rectifier->rectified_from_left(),
                                                    rectifier->rectified_camera(), raw_pixel);
    EXPECT_LT((centroid - expected).norm(), 0.5)
        << centroid.transpose() << " vs " << expected.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Models, StereoRectifierRigTest,
                         ::testing::Values(CameraModelId::kRadTan, CameraModelId::kKannalaBrandt),
                         [](const auto& info) { return std::string(CameraModelName(info.param)); });

TEST(StereoRectifierTest, RejectsUnsupportedOrInconsistentRigs) {
  StereoRig fisheye = SyntheticRig();
  fisheye.left =
      *Camera::Create(CameraModelId::kKannalaBrandt, 752, 480, {300, 300, 376, 240, 0.01, 0, 0, 0});
  EXPECT_EQ(StereoRectifier::Create(fisheye).status().code(), StatusCode::kUnimplemented);

  StereoRig sizes = SyntheticRig();
  sizes.right = Camera::Pinhole(640, 480, 450, 450, 320, 240);
  EXPECT_NE(StereoRectifier::Create(sizes).status().message().find("image sizes differ"),
            std::string::npos);

  StereoRig no_baseline = SyntheticRig();
  no_baseline.right_from_left.translation.setZero();
  EXPECT_NE(StereoRectifier::Create(no_baseline).status().message().find("baseline"),
            std::string::npos);

  StereoRig swapped = SyntheticRig();
  swapped.right_from_left = swapped.right_from_left.Inverse();
  EXPECT_NE(StereoRectifier::Create(swapped).status().message().find("not to the right"),
            std::string::npos);

  StereoRig invalid = SyntheticRig();
  invalid.right = Camera::Pinhole(752, 480, -1, 450, 376, 240);
  const Status status = StereoRectifier::Create(invalid).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("right"), std::string::npos) << status.message();
}

// --- Real EuRoC data ----------------------------------------------------------------------------

struct EurocCamera {
  Camera camera;
  Rigid3d body_from_cam;
};

// Reads an ASL sensor.yaml (OpenCV-style "%YAML:1.0" first line, which yaml-cpp rejects).
EurocCamera ReadEurocCamera(const std::string& path) {
  std::ifstream file(path);
  EXPECT_TRUE(file.good()) << path;
  std::stringstream text;
  std::string line;
  while (std::getline(file, line)) {
    if (line.rfind("%YAML", 0) != 0) text << line << "\n";
  }
  const YAML::Node node = YAML::Load(text.str());
  const auto intrinsics = node["intrinsics"].as<std::vector<double>>();
  const auto distortion = node["distortion_coefficients"].as<std::vector<double>>();
  const auto resolution = node["resolution"].as<std::vector<int>>();
  const auto t_bs = node["T_BS"]["data"].as<std::vector<double>>();
  EXPECT_EQ(intrinsics.size(), 4u);
  EXPECT_EQ(distortion.size(), 4u);
  EXPECT_EQ(t_bs.size(), 16u);
  std::vector<double> params = intrinsics;
  params.insert(params.end(), distortion.begin(), distortion.end());
  const auto camera = Camera::Create(CameraModelId::kRadTan, resolution[0], resolution[1], params);
  EXPECT_TRUE(camera.ok()) << path << ": " << camera.status().ToString();
  Matrix3x4d body_from_cam;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) body_from_cam(i, j) = t_bs[4 * i + j];
  }
  return {camera.ok() ? *camera : Camera(), Rigid3d::FromMatrix(body_from_cam)};
}

// Offset in (-1, 1) of the vertex of the parabola through three scores, for sub-pixel peaks.
double ParabolaPeak(float before, float at, float after) {
  const double curvature = before - 2.0 * at + after;
  return curvature < 0 ? 0.5 * (before - after) / curvature : 0.0;
}

// |dy| of left corners found in the right image by normalized cross-correlation over a window
// free to move +-20 rows (so it measures the row error instead of assuming it), refined to
// sub-pixel by parabolas; kept when the correlation is high and the disparity plausible.
std::vector<double> RowErrors(const cv::Mat& left, const cv::Mat& right) {
  constexpr int kHalfPatch = 8;
  constexpr int kMaxRowOffset = 20;
  constexpr int kMaxDisparity = 120;
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(left, corners, 400, 0.01, 8);
  if (corners.empty()) return {};
  cv::cornerSubPix(left, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
  std::vector<double> row_errors;
  const cv::Rect image(0, 0, right.cols, right.rows);
  for (const cv::Point2f& corner : corners) {
    cv::Mat patch;
    cv::getRectSubPix(left, cv::Size(2 * kHalfPatch + 1, 2 * kHalfPatch + 1), corner, patch);
    // Result cell (i, j) of the search is the patch centred at (x0 + h + j, y0 + h + i).
    const int x0 = cvRound(corner.x) - kMaxDisparity - 1 - kHalfPatch;
    const int y0 = cvRound(corner.y) - kMaxRowOffset - kHalfPatch;
    const cv::Rect window(x0, y0, kMaxDisparity + 4 + 2 * kHalfPatch,
                          2 * kMaxRowOffset + 1 + 2 * kHalfPatch);
    if ((window & image) != window) continue;
    cv::Mat scores;
    cv::matchTemplate(right(window), patch, scores, cv::TM_CCOEFF_NORMED);
    double best = 0;
    cv::Point peak;
    cv::minMaxLoc(scores, nullptr, &best, nullptr, &peak);
    if (best < 0.9 || peak.x <= 0 || peak.y <= 0 || peak.x >= scores.cols - 1 ||
        peak.y >= scores.rows - 1) {
      continue;
    }
    // Unambiguous: no other peak (outside the best one's 7x7 neighbourhood) nearly as good.
    cv::Mat others = scores.clone();
    cv::rectangle(others, cv::Rect(peak.x - 3, peak.y - 3, 7, 7), cv::Scalar(-1), cv::FILLED);
    double second = 0;
    cv::minMaxLoc(others, nullptr, &second);
    if (second > best - 0.1) continue;
    const double y = y0 + kHalfPatch + peak.y +
                     ParabolaPeak(scores.at<float>(peak.y - 1, peak.x), best,
                                  scores.at<float>(peak.y + 1, peak.x));
    // getRectSubPix centres the patch on the sub-pixel corner: row y of the right image matches
    // row corner.y of the left one.
    row_errors.push_back(std::abs(y - corner.y));
  }
  return row_errors;
}

double Median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

TEST(StereoRectifierTest, EurocCornersLieOnTheSameRowAfterRectification) {
  VLOC_DATA_OR_SKIP(dir, "euroc_v1_01_micro/mav0");
  const EurocCamera cam0 = ReadEurocCamera(dir + "/cam0/sensor.yaml");
  const EurocCamera cam1 = ReadEurocCamera(dir + "/cam1/sensor.yaml");
  ASSERT_FALSE(HasFailure());
  const StereoRig rig{cam0.camera, cam1.camera, cam1.body_from_cam.Inverse() * cam0.body_from_cam};
  const auto rectifier = StereoRectifier::Create(rig);
  ASSERT_TRUE(rectifier.ok()) << rectifier.status().ToString();
  EXPECT_NEAR(rectifier->baseline_m(), 0.110, 0.005);

  std::vector<double> rectified_errors, raw_errors;
  for (const char* name :
       {"1403715273262142976.png", "1403715274262142976.png", "1403715275212143104.png"}) {
    const cv::Mat left_raw = cv::imread(dir + "/cam0/data/" + name, cv::IMREAD_GRAYSCALE);
    const cv::Mat right_raw = cv::imread(dir + "/cam1/data/" + name, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(left_raw.empty() || right_raw.empty()) << name;
    cv::Mat left, right;
    rectifier->Rectify(left_raw, right_raw, &left, &right);
    const auto errors = RowErrors(left, right);
    rectified_errors.insert(rectified_errors.end(), errors.begin(), errors.end());
    const auto raw = RowErrors(left_raw, right_raw);
    raw_errors.insert(raw_errors.end(), raw.begin(), raw.end());
  }
  ASSERT_GT(rectified_errors.size(), 200u);
  ASSERT_GT(raw_errors.size(), 100u);
  const double median = Median(rectified_errors);
  const double within_1px =
      static_cast<double>(std::count_if(rectified_errors.begin(), rectified_errors.end(),
                                        [](double e) { return e < 1.0; })) /
      rectified_errors.size();
  RecordProperty("median_abs_dy_px", std::to_string(median));
  RecordProperty("fraction_within_1px", std::to_string(within_1px));
  std::printf(
      "rectified: %zu matches, median |dy| %.3f px, max %.3f px, %.1f%% within 1 px; "
      "raw: median |dy| %.3f px\n",
      rectified_errors.size(), median,
      *std::max_element(rectified_errors.begin(), rectified_errors.end()), 100 * within_1px,
      Median(raw_errors));
  EXPECT_LT(median, 1.0);
  EXPECT_GT(within_1px, 0.9);
  // The raw pair is visibly misaligned, so this test would notice a no-op rectification.
  EXPECT_GT(Median(raw_errors), 2 * median);
}

}  // namespace
}  // namespace vloc
