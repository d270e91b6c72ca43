#pragma once

// Pinhole camera model, templated on the scalar (double, float, ceres::Jet) so that Ceres
// autodiff and float pipelines can use it. Parameters {fx, fy, cx, cy}:
//   u = fx * x / z + cx,   v = fy * y / z + cy.
// Header-only on purpose: no Ceres include, generic math through `using std::...`.

#include <Eigen/Core>

#include "vloc/camera/model_types.h"

namespace vloc {

struct PinholeModel {
  static constexpr int kNumParams = 4;
  static constexpr const char* kName = "pinhole";

  // Pixel of point_in_cam. Returns false (and writes nothing) when z <= 0. Jacobians are
  // optional: d_pixel_d_point (2x3) and d_pixel_d_params (2x4, in parameter order).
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
    const T x = point_in_cam(0) * inv_z;
    const T y = point_in_cam(1) * inv_z;
    (*pixel)(0) = fx * x + params[2];
    (*pixel)(1) = fy * y + params[3];
    if (d_pixel_d_point != nullptr) {
      *d_pixel_d_point << fx * inv_z, T(0), -fx * x * inv_z,  //
          T(0), fy * inv_z, -fy * y * inv_z;
    }
    if (d_pixel_d_params != nullptr) {
      *d_pixel_d_params << x, T(0), T(1), T(0),  //
          T(0), y, T(0), T(1);
    }
    return true;
  }

  // Ray with z = 1 through the pixel. Always succeeds (returns true).
  template <typename T>
  static bool Unproject(const T* params, const Eigen::Matrix<T, 2, 1>& pixel,
                        Eigen::Matrix<T, 3, 1>* ray) {
    *ray << (pixel(0) - params[2]) / params[0], (pixel(1) - params[3]) / params[1], T(1);
    return true;
  }
};

}  // namespace vloc
