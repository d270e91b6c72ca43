#pragma once

// Pinhole with radial-tangential (Brown-Conrady, 2 radial + 2 tangential) distortion, as used by
// OpenCV's default model, Kalibr's "radial-tangential", EuRoC and TUM RGB-D. Templated on the
// scalar (double, float, ceres::Jet). Parameters {fx, fy, cx, cy, k1, k2, p1, p2}. With
// normalized coordinates (x', y') = (x / z, y / z) and r^2 = x'^2 + y'^2:
//   x_d = x' (1 + k1 r^2 + k2 r^4) + 2 p1 x' y' + p2 (r^2 + 2 x'^2)
//   y_d = y' (1 + k1 r^2 + k2 r^4) + p1 (r^2 + 2 y'^2) + 2 p2 x' y'
//   u = fx x_d + cx,   v = fy y_d + cy                      (OpenCV calib3d documentation)
// Unprojection inverts the distortion with Newton's method on the 2x2 system.

#include <Eigen/Core>
#include <cmath>

#include "vloc/camera/model_types.h"

namespace vloc {

struct RadTanModel {
  static constexpr int kNumParams = 8;
  static constexpr const char* kName = "radtan";
  static constexpr int kMaxUndistortIterations = 20;

  // Distorted normalized point of an undistorted normalized point, with optional 2x2 Jacobian
  // d_distorted_d_undistorted. `dist` points at {k1, k2, p1, p2}.
  template <typename T>
  static Eigen::Matrix<T, 2, 1> Distort(const T* dist, const Eigen::Matrix<T, 2, 1>& undistorted,
                                        Eigen::Matrix<T, 2, 2>* d_distorted_d_undistorted) {
    const T& k1 = dist[0];
    const T& k2 = dist[1];
    const T& p1 = dist[2];
    const T& p2 = dist[3];
    const T& x = undistorted(0);
    const T& y = undistorted(1);
    const T xx = x * x;
    const T yy = y * y;
    const T xy = x * y;
    const T r2 = xx + yy;
    const T radial = T(1) + r2 * (k1 + k2 * r2);
    Eigen::Matrix<T, 2, 1> distorted;
    distorted(0) = x * radial + T(2) * p1 * xy + p2 * (r2 + T(2) * xx);
    distorted(1) = y * radial + p1 * (r2 + T(2) * yy) + T(2) * p2 * xy;
    if (d_distorted_d_undistorted != nullptr) {
      // d radial / dx = 2 x (k1 + 2 k2 r^2), likewise for y.
      const T g = T(2) * (k1 + T(2) * k2 * r2);
      const T cross = g * xy + T(2) * p1 * x + T(2) * p2 * y;
      *d_distorted_d_undistorted << radial + g * xx + T(2) * p1 * y + T(6) * p2 * x, cross, cross,
          radial + g * yy + T(6) * p1 * y + T(2) * p2 * x;
    }
    return distorted;
  }

  // Pixel of point_in_cam. Returns false (and writes nothing) when z <= 0. The model is evaluated
  // for any radius; whether the radius is inside the monotonic region is the caller's concern
  // (Camera checks it). Optional Jacobians d_pixel_d_point (2x3), d_pixel_d_params (2x8).
  template <typename T>
  static bool Project(const T* params, const Eigen::Matrix<T, 3, 1>& point_in_cam,
                      Eigen::Matrix<T, 2, 1>* pixel,
                      NonDeduced<Eigen::Matrix<T, 2, 3>>* d_pixel_d_point = nullptr,
                      NonDeduced<Eigen::Matrix<T, 2, kNumParams>>* d_pixel_d_params = nullptr) {
    const T& fx = params[0];
    const T& fy = params[1];
    const T& z = point_in_cam(2);
    if (!(z > T(0))) return false;
    const T inv_z = T(1) / z;
    const Eigen::Matrix<T, 2, 1> undistorted(point_in_cam(0) * inv_z, point_in_cam(1) * inv_z);
    Eigen::Matrix<T, 2, 2> d_dist_d_undist;
    const Eigen::Matrix<T, 2, 1> distorted =
        Distort(params + 4, undistorted, d_pixel_d_point != nullptr ? &d_dist_d_undist : nullptr);
    (*pixel)(0) = fx * distorted(0) + params[2];
    (*pixel)(1) = fy * distorted(1) + params[3];
    if (d_pixel_d_point != nullptr) {
      // d(x', y') / d(x, y, z) = (1 / z) [1 0 -x'; 0 1 -y'].
      Eigen::Matrix<T, 2, 3> d_undist_d_point;
      d_undist_d_point << inv_z, T(0), -undistorted(0) * inv_z,  //
          T(0), inv_z, -undistorted(1) * inv_z;
      Eigen::Matrix<T, 2, 2> focal = Eigen::Matrix<T, 2, 2>::Zero();
      focal(0, 0) = fx;
      focal(1, 1) = fy;
      *d_pixel_d_point = focal * d_dist_d_undist * d_undist_d_point;
    }
    if (d_pixel_d_params != nullptr) {
      const T& x = undistorted(0);
      const T& y = undistorted(1);
      const T r2 = x * x + y * y;
      const T r4 = r2 * r2;
      const T xy2 = T(2) * x * y;
      *d_pixel_d_params << distorted(0), T(0), T(1), T(0), fx * x * r2, fx * x * r4, fx * xy2,
          fx * (r2 + T(2) * x * x),  //
          T(0), distorted(1), T(0), T(1), fy * y * r2, fy * y * r4, fy * (r2 + T(2) * y * y),
          fy * xy2;
    }
    return true;
  }

  // Ray with z = 1 through the pixel. Newton iterations from the distorted point, stopped when
  // the step is below a few machine epsilons or after kMaxUndistortIterations. Returns whether
  // the distortion residual converged on the unfolded branch of the radial mapping; the ray holds
  // the last iterate either way.
  template <typename T>
  static bool Unproject(const T* params, const Eigen::Matrix<T, 2, 1>& pixel,
                        Eigen::Matrix<T, 3, 1>* ray) {
    using std::abs;
    const Eigen::Matrix<T, 2, 1> target((pixel(0) - params[2]) / params[0],
                                        (pixel(1) - params[3]) / params[1]);
    const T eps = Eigen::NumTraits<T>::epsilon();
    const T scale = T(1) + abs(target(0)) + abs(target(1));
    const T step_tolerance = T(4) * eps * scale;
    Eigen::Matrix<T, 2, 1> undistorted = target;
    Eigen::Matrix<T, 2, 2> jacobian;
    for (int iteration = 0; iteration < kMaxUndistortIterations; ++iteration) {
      const Eigen::Matrix<T, 2, 1> residual = Distort(params + 4, undistorted, &jacobian) - target;
      const T det = jacobian(0, 0) * jacobian(1, 1) - jacobian(0, 1) * jacobian(1, 0);
      if (!(abs(det) > eps)) break;  // singular: the distortion folds here
      Eigen::Matrix<T, 2, 1> step;
      step(0) = (jacobian(1, 1) * residual(0) - jacobian(0, 1) * residual(1)) / det;
      step(1) = (jacobian(0, 0) * residual(1) - jacobian(1, 0) * residual(0)) / det;
      undistorted -= step;
      if (abs(step(0)) + abs(step(1)) <= step_tolerance) break;
    }
    *ray << undistorted(0), undistorted(1), T(1);
    const Eigen::Matrix<T, 2, 1> residual = Distort<T>(params + 4, undistorted, nullptr) - target;
    // A root on a folded branch (radial factor or radial slope <= 0: the mirrored or receding
    // part of r (1 + k1 r^2 + k2 r^4)) is not the preimage inside the image.
    const T r2 = undistorted.squaredNorm();
    const T radial = T(1) + r2 * (params[4] + params[5] * r2);
    const T radial_slope = T(1) + r2 * (T(3) * params[4] + T(5) * params[5] * r2);
    return abs(residual(0)) + abs(residual(1)) <= T(64) * eps * scale && radial > T(0) &&
           radial_slope > T(0);
  }
};

}  // namespace vloc
