#include "vloc/tracking/synthetic_scene.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

namespace vloc::tracking::testing {
namespace {

cv::Mat MakeTexture(int size, cv::RNG& rng) {
  cv::Mat texture(size, size, CV_8UC1, cv::Scalar(128));
  for (int i = 0; i < 900; ++i) {
    const int w = rng.uniform(6, 40);
    const int h = rng.uniform(6, 40);
    const int x = rng.uniform(0, size - w);
    const int y = rng.uniform(0, size - h);
    cv::rectangle(texture, cv::Rect(x, y, w, h), cv::Scalar(rng.uniform(0, 256)), cv::FILLED);
  }
  for (int i = 0; i < 300; ++i) {
    // Drawn last to first, the order gcc evaluated the former one-call form in: a call's
    // arguments have no fixed order, and every compiler must render the same scene.
    const int value = rng.uniform(0, 256);
    const int radius = rng.uniform(3, 15);
    const int y = rng.uniform(0, size);
    const int x = rng.uniform(0, size);
    cv::circle(texture, cv::Point(x, y), radius, cv::Scalar(value), cv::FILLED);
  }
  cv::GaussianBlur(texture, texture, cv::Size(3, 3), 0.8);
  return texture;
}

}  // namespace

SyntheticScene::SyntheticScene(const SyntheticCamera& camera, unsigned seed) : camera_(camera) {
  cv::RNG rng(seed);
  const int size = 1400;
  const double texel = 0.006;  // 8.4 m a side
  const double half = 0.5 * size * texel;
  // Back wall z = 3.
  planes_.push_back({Eigen::Vector3d(-half, -half, 3.0), Eigen::Vector3d::UnitX(),
                     Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ(), texel,
                     MakeTexture(size, rng)});
  // Floor y = 1.2.
  planes_.push_back({Eigen::Vector3d(-half, 1.2, -1.0), Eigen::Vector3d::UnitX(),
                     Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY(), texel,
                     MakeTexture(size, rng)});
  // Side wall x = 2.5.
  planes_.push_back({Eigen::Vector3d(2.5, -half, -1.0), Eigen::Vector3d::UnitZ(),
                     Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitX(), texel,
                     MakeTexture(size, rng)});
}

void SyntheticScene::Render(const Rigid3d& world_from_cam, cv::Mat* gray, cv::Mat* depth,
                            const Eigen::Vector3d& angular_velocity) const {
  gray->create(camera_.height, camera_.width, CV_8UC1);
  depth->create(camera_.height, camera_.width, CV_32FC1);
  const Eigen::Vector3d centre = world_from_cam.translation;
  for (int v = 0; v < camera_.height; ++v) {
    // cam(t + tau) = Exp(w tau) * cam(t): world_from_cam(t + tau) = world_from_cam * Exp(-w tau)
    // (a rotation about the centre).
    const double tau = (v - camera_.cy) * camera_.rolling_shutter_readout_s / camera_.height;
    const Eigen::Matrix3d rotation =
        (world_from_cam.rotation * ExpSO3(-tau * angular_velocity)).toRotationMatrix();
    uchar* grow = gray->ptr<uchar>(v);
    float* drow = depth->ptr<float>(v);
    for (int u = 0; u < camera_.width; ++u) {
      const Eigen::Vector3d ray_cam((u - camera_.cx) / camera_.fx, (v - camera_.cy) / camera_.fy,
                                    1.0);
      const Eigen::Vector3d ray = rotation * ray_cam;
      double best_t = std::numeric_limits<double>::infinity();
      const Plane* best = nullptr;
      for (const Plane& plane : planes_) {
        const double denom = ray.dot(plane.normal);
        if (std::abs(denom) < 1e-9) continue;
        const double t = (plane.origin - centre).dot(plane.normal) / denom;
        if (t > 0.05 && t < best_t) {
          const Eigen::Vector3d hit = centre + t * ray;
          const double tu = (hit - plane.origin).dot(plane.axis_u) / plane.texel_m;
          const double tv = (hit - plane.origin).dot(plane.axis_v) / plane.texel_m;
          if (tu < 0 || tv < 0 || tu >= plane.texture.cols - 1 || tv >= plane.texture.rows - 1) {
            continue;
          }
          best_t = t;
          best = &plane;
        }
      }
      if (best == nullptr) {
        grow[u] = 0;
        drow[u] = 0.0F;
        continue;
      }
      const Eigen::Vector3d hit = centre + best_t * ray;
      const double tu = (hit - best->origin).dot(best->axis_u) / best->texel_m;
      const double tv = (hit - best->origin).dot(best->axis_v) / best->texel_m;
      const int iu = static_cast<int>(tu);
      const int iv = static_cast<int>(tv);
      const double fu = tu - iu;
      const double fv = tv - iv;
      const cv::Mat& tex = best->texture;
      const double value = (1 - fu) * (1 - fv) * tex.at<uchar>(iv, iu) +
                           fu * (1 - fv) * tex.at<uchar>(iv, iu + 1) +
                           (1 - fu) * fv * tex.at<uchar>(iv + 1, iu) +
                           fu * fv * tex.at<uchar>(iv + 1, iu + 1);
      grow[u] = cv::saturate_cast<uchar>(value);
      drow[u] = static_cast<float>(best_t);  // ray_cam has z = 1, so t is the depth
    }
  }
}

Frame SyntheticScene::MakeFrame(size_t index, double timestamp_s, const Rigid3d& world_from_cam,
                                SensorType sensor, const Eigen::Vector3d& angular_velocity) const {
  Frame frame;
  frame.index = index;
  frame.timestamp_s = timestamp_s;
  cv::Mat depth;
  Render(world_from_cam, &frame.left, &depth, angular_velocity);
  if (sensor == SensorType::kStereo) {
    const Rigid3d world_from_right =
        world_from_cam * Rigid3d(Eigen::Quaterniond::Identity(),
                                 Eigen::Vector3d(camera_.baseline_m, 0, 0));
    cv::Mat right_depth;
    Render(world_from_right, &frame.right, &right_depth, angular_velocity);
  } else {
    frame.depth = depth;
  }
  return frame;
}

SequenceCalibration SyntheticScene::Calibration(SensorType sensor) const {
  SequenceCalibration calibration;
  calibration.camera = Camera::Pinhole(camera_.width, camera_.height, camera_.fx, camera_.fy,
                                       camera_.cx, camera_.cy);
  if (sensor == SensorType::kStereo) {
    calibration.right_camera = calibration.camera;
    calibration.baseline_m = camera_.baseline_m;
  } else {
    calibration.depth_scale = 5000.0;
  }
  calibration.rolling_shutter_readout_s = camera_.rolling_shutter_readout_s;
  return calibration;
}

std::vector<Rigid3d> SmoothTrajectory(size_t count, double step_m, double step_rad) {
  std::vector<Rigid3d> poses;
  for (size_t k = 0; k < count; ++k) {
    const double s = static_cast<double>(k);
    const Eigen::Vector3d translation(step_m * s, 0.3 * step_m * std::sin(0.2 * s),
                                      0.5 * step_m * s);
    const Eigen::Vector3d rotation(0.3 * step_rad * std::sin(0.15 * s), step_rad * s,
                                   0.5 * step_rad * std::sin(0.1 * s));
    poses.emplace_back(ExpSO3(rotation), translation);
  }
  return poses;
}

}  // namespace vloc::tracking::testing
