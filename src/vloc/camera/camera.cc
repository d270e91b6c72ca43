#include "vloc/camera/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace vloc {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

CameraModelVariant MakeModel(CameraModelId model) {
  switch (model) {
    case CameraModelId::kPinhole:
      return PinholeModel();
    case CameraModelId::kRadTan:
      return RadTanModel();
    case CameraModelId::kKannalaBrandt:
      return KannalaBrandtModel();
  }
  VLOC_CHECK(false) << "unknown camera model " << static_cast<int>(model);
  return PinholeModel();
}

// Smallest r > 0 where d/dr [r (1 + k1 r^2 + k2 r^4)] = 1 + 3 k1 r^2 + 5 k2 r^4 reaches 0, or
// infinity. A quadratic in s = r^2.
double RadTanMaxMonotonicRadius(double k1, double k2) {
  const double a = 5 * k2;
  const double b = 3 * k1;
  double smallest = kInfinity;
  if (std::abs(a) < 1e-300) {
    if (b < 0) smallest = -1.0 / b;
  } else {
    const double discriminant = b * b - 4 * a;
    if (discriminant >= 0) {
      const double root = std::sqrt(discriminant);
      for (const double s : {(-b - root) / (2 * a), (-b + root) / (2 * a)}) {
        if (s > 0) smallest = std::min(smallest, s);
      }
    }
  }
  return std::sqrt(smallest);
}

// Smallest theta in (0, pi] where d theta_d / d theta <= 0, or infinity when theta_d increases on
// the whole range. Scanned in small steps, refined by bisection.
double KannalaBrandtMaxMonotonicAngle(const double* dist) {
  constexpr int kSteps = 2000;
  auto derivative = [dist](double theta) {
    double d = 0;
    KannalaBrandtModel::DistortAngle(dist, theta, &d);
    return d;
  };
  double previous = 0;
  for (int i = 1; i <= kSteps; ++i) {
    const double theta = M_PI * i / kSteps;
    if (derivative(theta) <= 0) {
      double lo = previous;
      double hi = theta;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (derivative(mid) > 0 ? lo : hi) = mid;
      }
      return lo;
    }
    previous = theta;
  }
  return kInfinity;
}

// Largest distorted normalized radius (or theta_d) of the four image corners.
double MaxCornerRadius(const std::vector<double>& params, int width, int height) {
  double max_radius = 0;
  for (const double u : {-0.5, width - 0.5}) {
    for (const double v : {-0.5, height - 0.5}) {
      max_radius = std::max(max_radius,
                            std::hypot((u - params[2]) / params[0], (v - params[3]) / params[1]));
    }
  }
  return max_radius;
}

}  // namespace

const char* CameraModelName(CameraModelId model) {
  switch (model) {
    case CameraModelId::kPinhole:
      return PinholeModel::kName;
    case CameraModelId::kRadTan:
      return RadTanModel::kName;
    case CameraModelId::kKannalaBrandt:
      return KannalaBrandtModel::kName;
  }
  return "unknown";
}

Result<CameraModelId> ParseCameraModelName(const std::string& name) {
  if (name == "pinhole") return CameraModelId::kPinhole;
  if (name == "radtan" || name == "radial-tangential" || name == "radial_tangential") {
    return CameraModelId::kRadTan;
  }
  if (name == "kannala_brandt" || name == "equidistant" || name == "fisheye") {
    return CameraModelId::kKannalaBrandt;
  }
  return InvalidArgument("unknown camera model '" + name +
                         "' (expected pinhole, radtan or kannala_brandt)");
}

int CameraModelNumParams(CameraModelId model) {
  switch (model) {
    case CameraModelId::kPinhole:
      return PinholeModel::kNumParams;
    case CameraModelId::kRadTan:
      return RadTanModel::kNumParams;
    case CameraModelId::kKannalaBrandt:
      return KannalaBrandtModel::kNumParams;
  }
  return 0;
}

Camera::Camera() : Camera(CameraModelId::kPinhole, 0, 0, {1, 1, 0, 0}) {}

Camera::Camera(CameraModelId model, int width, int height, std::vector<double> params)
    : model_(model),
      variant_(MakeModel(model)),
      width_(width),
      height_(height),
      params_(std::move(params)),
      max_valid_radius_(kInfinity) {
  if (static_cast<int>(params_.size()) != CameraModelNumParams(model_)) return;
  if (model_ == CameraModelId::kRadTan) {
    max_valid_radius_ = RadTanMaxMonotonicRadius(params_[4], params_[5]);
  } else if (model_ == CameraModelId::kKannalaBrandt) {
    max_valid_radius_ = KannalaBrandtMaxMonotonicAngle(params_.data() + 4);
  }
}

Result<Camera> Camera::Create(CameraModelId model, int width, int height,
                              std::vector<double> params) {
  const int expected = CameraModelNumParams(model);
  if (static_cast<int>(params.size()) != expected) {
    return InvalidArgument(std::string(CameraModelName(model)) + " camera: expected " +
                           std::to_string(expected) + " parameters, got " +
                           std::to_string(params.size()));
  }
  Camera camera(model, width, height, std::move(params));
  VLOC_RETURN_IF_ERROR(camera.Validate());
  return camera;
}

Camera Camera::Pinhole(int width, int height, double fx, double fy, double cx, double cy) {
  return Camera(CameraModelId::kPinhole, width, height, {fx, fy, cx, cy});
}

Eigen::Matrix3d Camera::CalibrationMatrix() const {
  Eigen::Matrix3d k;
  k << fx(), 0, cx(), 0, fy(), cy(), 0, 0, 1;
  return k;
}

Status Camera::Validate() const {
  const std::string prefix = std::string(model_name()) + " camera: ";
  auto fail = [&prefix](const std::string& what) { return InvalidArgument(prefix + what); };
  const int expected = CameraModelNumParams(model_);
  if (static_cast<int>(params_.size()) != expected) {
    return fail("expected " + std::to_string(expected) + " parameters, got " +
                std::to_string(params_.size()));
  }
  if (width_ <= 0 || height_ <= 0) {
    return fail("image size must be > 0, got " + std::to_string(width_) + "x" +
                std::to_string(height_));
  }
  for (size_t i = 0; i < params_.size(); ++i) {
    if (!std::isfinite(params_[i]))
      return fail("parameter " + std::to_string(i) + " is not finite");
  }
  std::ostringstream message;
  if (fx() <= 0 || fy() <= 0) {
    message << "focal lengths must be > 0, got fx " << fx() << " fy " << fy();
    return fail(message.str());
  }
  if (cx() < -0.5 * width_ || cx() > 1.5 * width_ || cy() < -0.5 * height_ ||
      cy() > 1.5 * height_) {
    message << "principal point (" << cx() << ", " << cy() << ") is far outside the " << width_
            << "x" << height_ << " image";
    return fail(message.str());
  }
  if (model_ == CameraModelId::kPinhole || !std::isfinite(max_valid_radius_)) return Status::Ok();

  // The mapping must increase out to the farthest corner (tangential terms, small by nature,
  // are ignored here). For radtan that radius is the distorted one; r_d(r_max) is its maximum.
  const double corner = MaxCornerRadius(params_, width_, height_);
  double reachable = 0;
  if (model_ == CameraModelId::kRadTan) {
    const double r2 = max_valid_radius_ * max_valid_radius_;
    reachable = max_valid_radius_ * (1 + r2 * (params_[4] + params_[5] * r2));
  } else {
    reachable = KannalaBrandtModel::DistortAngle(params_.data() + 4, max_valid_radius_,
                                                 static_cast<double*>(nullptr));
  }
  if (reachable < corner) {
    message << "distortion folds the image: the radial mapping stops increasing at "
            << (model_ == CameraModelId::kRadTan ? "radius " : "angle ") << max_valid_radius_
            << " (distorted " << reachable << ") before the image corner (distorted " << corner
            << ")";
    return fail(message.str());
  }
  return Status::Ok();
}

ProjectionStatus Camera::Project(const Eigen::Vector3d& point_in_cam, Eigen::Vector2d* pixel,
                                 Eigen::Matrix<double, 2, 3>* d_pixel_d_point) const {
  if (!(point_in_cam.z() > 0)) return ProjectionStatus::kBehind;
  const bool projected = std::visit(
      [&](const auto& model) {
        return model.Project(params_.data(), point_in_cam, pixel, d_pixel_d_point);
      },
      variant_);
  if (!projected) return ProjectionStatus::kBehind;
  if (model_ == CameraModelId::kRadTan) {
    const double r2 = point_in_cam.head<2>().squaredNorm() / (point_in_cam.z() * point_in_cam.z());
    if (r2 > max_valid_radius_ * max_valid_radius_) return ProjectionStatus::kOutsideImage;
  } else if (model_ == CameraModelId::kKannalaBrandt) {
    const double theta = std::atan2(point_in_cam.head<2>().norm(), point_in_cam.z());
    if (theta > max_valid_radius_) return ProjectionStatus::kOutsideImage;
  }
  return IsInside(*pixel) ? ProjectionStatus::kSuccessful : ProjectionStatus::kOutsideImage;
}

Eigen::Vector3d Camera::Unproject(const Eigen::Vector2d& pixel) const {
  Eigen::Vector3d ray;
  std::visit([&](const auto& model) { model.Unproject(params_.data(), pixel, &ray); }, variant_);
  return ray;
}

bool Camera::IsInside(const Eigen::Vector2d& pixel, double margin_px) const {
  return pixel.x() >= -0.5 + margin_px && pixel.x() <= width_ - 0.5 - margin_px &&
         pixel.y() >= -0.5 + margin_px && pixel.y() <= height_ - 0.5 - margin_px;
}

std::string Camera::ToString() const {
  std::ostringstream out;
  out << model_name() << " " << width_ << "x" << height_ << " [";
  for (size_t i = 0; i < params_.size(); ++i) out << (i > 0 ? ", " : "") << params_[i];
  out << "]";
  return out.str();
}

}  // namespace vloc
