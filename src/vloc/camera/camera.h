#pragma once

// Camera: one runtime-selectable camera model (std::variant over the templated models in
// pinhole.h, radtan.h and kannala_brandt.h) for maps, calibration files and I/O. Eigen only.
//
// Conventions:
//  - point_in_cam is in the camera frame: x right, y down, z forward (optical axis), metres.
//  - Pixel coordinates follow OpenCV: (0, 0) is the CENTRE of the top-left pixel, u along the
//    columns (x), v along the rows (y). The image covers
//    [-0.5, width - 0.5] x [-0.5, height - 0.5].
//  - Parameter order per model (also the order of d_pixel_d_params in the templated models):
//      kPinhole       {fx, fy, cx, cy}
//      kRadTan        {fx, fy, cx, cy, k1, k2, p1, p2}   (OpenCV / Kalibr "radial-tangential")
//      kKannalaBrandt {fx, fy, cx, cy, k1, k2, k3, k4}   (OpenCV fisheye / Kalibr "equidistant")

#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

#include "vloc/camera/kannala_brandt.h"
#include "vloc/camera/pinhole.h"
#include "vloc/camera/radtan.h"
#include "vloc/util/status.h"

namespace vloc {

enum class CameraModelId { kPinhole, kRadTan, kKannalaBrandt };

// "pinhole", "radtan", "kannala_brandt".
const char* CameraModelName(CameraModelId model);
// Inverse of CameraModelName; also accepts the Kalibr / OpenCV spellings "radial-tangential",
// "radtan", "equidistant", "fisheye". InvalidArgument for anything else.
Result<CameraModelId> ParseCameraModelName(const std::string& name);
// Number of parameters of a model (4 or 8).
int CameraModelNumParams(CameraModelId model);

// Outcome of a projection: normal data, not an error.
enum class ProjectionStatus {
  kSuccessful,    // in front of the camera and inside the image
  kBehind,        // z <= 0 (behind or on the camera plane); pixel is not written
  kOutsideImage,  // projectable but outside the image, or beyond the radius where the
                  // distortion is monotonic (a folded projection would be meaningless there)
};

// The templated models a Camera dispatches to, in CameraModelId order.
using CameraModelVariant = std::variant<PinholeModel, RadTanModel, KannalaBrandtModel>;

class Camera {
 public:
  // An invalid placeholder (0x0 pinhole) so that structs holding a Camera are default
  // constructible; Validate() fails on it.
  Camera();

  // Checks the parameter count and then Validate(); InvalidArgument with a one-line message
  // (e.g. "radtan camera: fx must be > 0, got -3") on failure.
  static Result<Camera> Create(CameraModelId model, int width, int height,
                               std::vector<double> params);
  // Undistorted pinhole, NOT validated (for known-good values such as rectified cameras);
  // call Validate() for values read from files.
  static Camera Pinhole(int width, int height, double fx, double fy, double cx, double cy);

  CameraModelId model() const { return model_; }
  const char* model_name() const { return CameraModelName(model_); }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<double>& params() const { return params_; }
  double fx() const { return params_[0]; }
  double fy() const { return params_[1]; }
  double cx() const { return params_[2]; }
  double cy() const { return params_[3]; }
  // [fx 0 cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d CalibrationMatrix() const;

  // OK, or InvalidArgument naming the problem: size <= 0, wrong parameter count, non-finite
  // parameter, fx or fy <= 0, principal point outside the image grown by half its size on each
  // side, or a distortion that folds the image (radial mapping not strictly increasing out to
  // the farthest image corner).
  Status Validate() const;

  // Pixel of a point in the camera frame, with optional analytic Jacobian d_pixel_d_point.
  // pixel and the Jacobian are written for kSuccessful and kOutsideImage, not for kBehind.
  ProjectionStatus Project(const Eigen::Vector3d& point_in_cam, Eigen::Vector2d* pixel,
                           Eigen::Matrix<double, 2, 3>* d_pixel_d_point = nullptr) const;

  // Bearing ray in the camera frame: z = 1 for pinhole/radtan, unit norm for kannala_brandt.
  // Distortion is inverted by Newton's method (fixed iteration cap, convergence check); for a
  // pixel where it does not converge the last iterate is returned.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const;

  // u in [-0.5 + margin, width - 0.5 - margin] and the same for v.
  bool IsInside(const Eigen::Vector2d& pixel, double margin_px = 0) const;

  // "radtan 752x480 [458.654, 457.296, ...]" for logs and messages.
  std::string ToString() const;

 private:
  Camera(CameraModelId model, int width, int height, std::vector<double> params);

  CameraModelId model_ = CameraModelId::kPinhole;
  CameraModelVariant variant_;
  int width_ = 0;
  int height_ = 0;
  std::vector<double> params_;
  // Largest undistorted radius (normalized, for radtan) or angle (rad, for kannala_brandt) up to
  // which the radial mapping is increasing; projections beyond it are kOutsideImage.
  double max_valid_radius_ = 0;
};

}  // namespace vloc
