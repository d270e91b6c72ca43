#pragma once

// Kannala-Brandt equidistant fisheye model (Kannala and Brandt, PAMI 2006; OpenCV cv::fisheye;
// Kalibr "equidistant"), templated on the scalar (double, float, ceres::Jet). Parameters
// {fx, fy, cx, cy, k1, k2, k3, k4}. With r = sqrt(x^2 + y^2) and theta = atan2(r, z):
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//   u = fx theta_d x / r + cx,   v = fy theta_d y / r + cy
// On the optical axis (r -> 0) theta_d / r -> 1 / z. Unprojection inverts theta_d(theta) with a
// 1D Newton iteration and returns a unit-norm ray.

#include <Eigen/Core>
#include <cmath>

#include "vloc/camera/model_types.h"

namespace vloc {

struct KannalaBrandtModel {
  static constexpr int kNumParams = 8;
  static constexpr const char* kName = "kannala_brandt";
  static constexpr int kMaxUndistortIterations = 20;

  // theta_d(theta) for `dist` = {k1, k2, k3, k4}, with optional derivative d theta_d / d theta.
  template <typename T>
  static T DistortAngle(const T* dist, const T& theta, T* d_theta_d_d_theta) {
    const T t2 = theta * theta;
    const T poly = T(1) + t2 * (dist[0] + t2 * (dist[1] + t2 * (dist[2] + t2 * dist[3])));
    if (d_theta_d_d_theta != nullptr) {
      *d_theta_d_d_theta =
          T(1) + t2 * (T(3) * dist[0] +
                       t2 * (T(5) * dist[1] + t2 * (T(7) * dist[2] + t2 * T(9) * dist[3])));
    }
    return theta * poly;
  }

  // Pixel of point_in_cam. Returns false (and writes nothing) when z <= 0: fields of view beyond
  // 180 degrees are not supported. Optional Jacobians d_pixel_d_point (2x3), d_pixel_d_params
  // (2x8).
  template <typename T>
  static bool Project(const T* params, const Eigen::Matrix<T, 3, 1>& point_in_cam,
                      Eigen::Matrix<T, 2, 1>* pixel,
                      NonDeduced<Eigen::Matrix<T, 2, 3>>* d_pixel_d_point = nullptr,
                      NonDeduced<Eigen::Matrix<T, 2, kNumParams>>* d_pixel_d_params = nullptr) {
    using std::atan2;
    using std::sqrt;
    const T& fx = params[0];
    const T& fy = params[1];
    const T& x = point_in_cam(0);
    const T& y = point_in_cam(1);
    const T& z = point_in_cam(2);
    if (!(z > T(0))) return false;
    const T r2 = x * x + y * y;
    const T eps = Eigen::NumTraits<T>::epsilon();
    // Near the axis use the first-order limit theta_d / r = 1 / z (the pinhole), which avoids
    // 0 / 0 and the non-differentiable sqrt at 0.
    const bool on_axis = !(r2 > eps * z * z);
    T theta = T(0);
    T s;  // theta_d / r
    T ds_dr = T(0);
    T ds_dz;
    T theta_d_prime = T(1);
    T r = T(0);
    if (on_axis) {
      s = T(1) / z;
      ds_dz = -s * s;
    } else {
      r = sqrt(r2);
      theta = atan2(r, z);
      const T theta_d = DistortAngle(params + 4, theta, &theta_d_prime);
      s = theta_d / r;
      const T inv_norm2 = T(1) / (r2 + z * z);
      // d theta / d r = z / (r^2 + z^2), d theta / d z = -r / (r^2 + z^2).
      ds_dr = (theta_d_prime * z * inv_norm2 * r - theta_d) / r2;
      ds_dz = -theta_d_prime * inv_norm2;
    }
    const T mx = s * x;
    const T my = s * y;
    (*pixel)(0) = fx * mx + params[2];
    (*pixel)(1) = fy * my + params[3];
    if (d_pixel_d_point != nullptr) {
      // m = s(r, z) * (x, y): dm/dx = s e_x + (x, y) ds/dr * x / r, and so on.
      const T gx = on_axis ? T(0) : ds_dr * x / r;
      const T gy = on_axis ? T(0) : ds_dr * y / r;
      *d_pixel_d_point << fx * (s + x * gx), fx * x * gy, fx * x * ds_dz,  //
          fy * y * gx, fy * (s + y * gy), fy * y * ds_dz;
    }
    if (d_pixel_d_params != nullptr) {
      // d theta_d / d k_i = theta^(2i + 1); u depends on it through fx * x / r.
      T ux = T(0);
      T uy = T(0);
      if (!on_axis) {
        ux = fx * x / r;
        uy = fy * y / r;
      }
      const T t2 = theta * theta;
      const T t3 = theta * t2;
      const T t5 = t3 * t2;
      const T t7 = t5 * t2;
      const T t9 = t7 * t2;
      *d_pixel_d_params << mx, T(0), T(1), T(0), ux * t3, ux * t5, ux * t7, ux * t9,  //
          T(0), my, T(0), T(1), uy * t3, uy * t5, uy * t7, uy * t9;
    }
    return true;
  }

  // Unit-norm ray through the pixel. Newton on theta_d(theta) = |m| from theta = |m|, stopped
  // when the step is below a few machine epsilons or after kMaxUndistortIterations. Returns
  // whether it converged on the increasing branch of theta_d(theta); the ray holds the last
  // iterate either way.
  template <typename T>
  static bool Unproject(const T* params, const Eigen::Matrix<T, 2, 1>& pixel,
                        Eigen::Matrix<T, 3, 1>* ray) {
    using std::abs;
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T mx = (pixel(0) - params[2]) / params[0];
    const T my = (pixel(1) - params[3]) / params[1];
    const T theta_d2 = mx * mx + my * my;
    const T eps = Eigen::NumTraits<T>::epsilon();
    if (!(theta_d2 > eps * eps)) {
      *ray << mx, my, T(1);
      ray->normalize();
      return true;
    }
    const T theta_d = sqrt(theta_d2);
    const T step_tolerance = T(4) * eps * (T(1) + theta_d);
    T theta = theta_d;
    for (int iteration = 0; iteration < kMaxUndistortIterations; ++iteration) {
      T derivative;
      const T residual = DistortAngle(params + 4, theta, &derivative) - theta_d;
      if (!(abs(derivative) > eps)) break;  // stationary: the distortion folds here
      const T step = residual / derivative;
      theta -= step;
      if (abs(step) <= step_tolerance) break;
    }
    const T sin_over_theta_d = sin(theta) / theta_d;
    *ray << mx * sin_over_theta_d, my * sin_over_theta_d, cos(theta);
    T slope;
    const T residual = DistortAngle<T>(params + 4, theta, &slope) - theta_d;
    // A root with theta < 0 or a receding slope lies on a folded branch of theta_d(theta).
    return abs(residual) <= T(64) * eps * (T(1) + theta_d) && theta > T(0) && slope > T(0);
  }
};

}  // namespace vloc
