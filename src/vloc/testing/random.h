// Random values for tests, drawn in a fixed order.
//
// The arguments of one call are evaluated in an unspecified order: gcc draws the values of
// Eigen::Vector3d(d(rng), d(rng), d(rng)) right to left, clang left to right, so the same seed
// gives a test different data under the two compilers (and a sanitizer build is clang). Draw
// through these instead.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vloc::testing {

// N values of `distribution`, first to last.
template <int N, typename Distribution, typename Rng>
Eigen::Matrix<double, N, 1> DrawVector(Distribution& distribution, Rng& rng) {
  Eigen::Matrix<double, N, 1> values;
  for (int i = 0; i < N; ++i) values[i] = distribution(rng);
  return values;
}

// A quaternion of four draws (w, x, y, z), not normalized.
template <typename Distribution, typename Rng>
Eigen::Quaterniond DrawQuaternion(Distribution& distribution, Rng& rng) {
  const Eigen::Vector4d wxyz = DrawVector<4>(distribution, rng);
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
}

}  // namespace vloc::testing
