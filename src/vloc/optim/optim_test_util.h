#pragma once

// Synthetic scenes shared by the optim tests: a forward-looking rectified stereo camera and
// points in front of it.

#include <random>
#include <vector>

#include "vloc/geometry/rigid3d.h"
#include "vloc/optim/reprojection_costs.h"

namespace vloc::optim::test {

inline PinholeIntrinsics TestIntrinsics() {
  PinholeIntrinsics k;
  k.fx = 450;
  k.fy = 450;
  k.cx = 320;
  k.cy = 240;
  k.baseline_m = 0.12;
  return k;
}

inline Rigid3d Perturb(const Rigid3d& pose, double sigma_m, double sigma_rad, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d delta;
  delta << sigma_m * n(rng), sigma_m * n(rng), sigma_m * n(rng), sigma_rad * n(rng),
      sigma_rad * n(rng), sigma_rad * n(rng);
  return Rigid3d::Exp(delta) * pose;
}

// Points in world frame seen by a camera at the origin looking along +z, depth 2..12 m.
inline std::vector<Eigen::Vector3d> PointsInFront(int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(2.0, 12.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double z = depth(rng);
    const double y = u(rng) * 0.45 * z;  // y first, as gcc drew them (see testing/random.h)
    const double x = u(rng) * 0.6 * z;
    points.emplace_back(x, y, z);
  }
  return points;
}

// Noisy observation of point_in_cam; stereo when `stereo`.
inline PixelObservation Observe(const PinholeIntrinsics& k, const Eigen::Vector3d& p,
                                double noise_px, bool stereo, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise_px);
  PixelObservation o;
  const double u = k.fx * p.x() / p.z() + k.cx;
  const double noise_v = n(rng);  // v first, as gcc drew them (see testing/random.h)
  const double noise_u = n(rng);
  o.pixel = Eigen::Vector2d(u + noise_u, k.fy * p.y() / p.z() + k.cy + noise_v);
  if (stereo) o.right_u = u - k.fx * k.baseline_m / p.z() + n(rng);
  o.sigma_px = 1.0;
  return o;
}

inline bool InImage(const PixelObservation& o) {
  return o.pixel.x() >= 0 && o.pixel.x() < 640 && o.pixel.y() >= 0 && o.pixel.y() < 480;
}

}  // namespace vloc::optim::test
