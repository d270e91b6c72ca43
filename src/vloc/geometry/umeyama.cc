#include "vloc/geometry/umeyama.h"

#include <Eigen/SVD>

namespace vloc {
namespace {

// The covariance must have rank >= 2 (Umeyama 1991, sec. III) for R to be unique: singular values
// below this fraction of the largest count as zero (collinear or coincident points).
constexpr double kRankTolerance = 1e-10;

}  // namespace

std::optional<Sim3d> EstimateSim3dUmeyama(const std::vector<Eigen::Vector3d>& src,
                                          const std::vector<Eigen::Vector3d>& dst,
                                          bool estimate_scale) {
  if (src.size() != dst.size() || src.size() < 3) return std::nullopt;
  const double n = static_cast<double>(src.size());

  Eigen::Vector3d mean_src = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_dst = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < src.size(); ++i) {
    mean_src += src[i];
    mean_dst += dst[i];
  }
  mean_src /= n;
  mean_dst /= n;

  // Eq. 36 and 38: variance of src and covariance of dst against src.
  double variance_src = 0.0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < src.size(); ++i) {
    const Eigen::Vector3d centred_src = src[i] - mean_src;
    variance_src += centred_src.squaredNorm();
    covariance += (dst[i] - mean_dst) * centred_src.transpose();
  }
  variance_src /= n;
  covariance /= n;

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d singular_values = svd.singularValues();  // descending
  if (!(singular_values(0) > 0.0) || variance_src <= 0.0 ||
      singular_values(1) <= kRankTolerance * singular_values(0)) {
    return std::nullopt;
  }

  // Eq. 39-40: S = diag(1, 1, -1) when det(U) det(V) < 0, so that R is a rotation.
  Eigen::Vector3d s_diagonal = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s_diagonal(2) = -1.0;
  const Eigen::Matrix3d rotation_matrix =
      svd.matrixU() * s_diagonal.asDiagonal() * svd.matrixV().transpose();

  // Eq. 42 for the scale, eq. 41 for the translation.
  const double scale = estimate_scale ? singular_values.dot(s_diagonal) / variance_src : 1.0;
  if (!(scale > 0.0)) return std::nullopt;
  const Eigen::Vector3d translation = mean_dst - scale * (rotation_matrix * mean_src);
  return Sim3d(scale, Eigen::Quaterniond(rotation_matrix), translation);
}

}  // namespace vloc
