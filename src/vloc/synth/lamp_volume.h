#pragma once

// Baked lamp light: the irradiance of the switched-on ceiling lamps at every point of the
// building, for each of the six axis directions of a surface normal, on a regular grid. The
// renderer samples it with trilinear filtering instead of summing every lamp per pixel.
//
// The lamp model (also in gl_shaders.h's history; the shader no longer evaluates it): for a
// surface point p with unit normal n and a lamp at q, with l = q - p and d = |l|,
//   E(p, n) = sum over lamps of max(n . l / d, 0) * (0.15 + 0.85 * max(l.z / d, 0)) / (d^2 + 0.25),
// times the session's lamp colour (which all lamps share). Lamps cast no shadows, so E is a
// continuous function of p for each n, and sampling it between grid points is a smooth
// approximation (measured in lamp_volume_test.cc). All surfaces of the world are axis-aligned,
// so a normal is one of +-x, +-y, +-z; for a general unit normal the renderer blends the six
// values with weights n_i^2 (an "ambient cube"), which is exact on the axes.
//
// Grid: point (i, j, k) sits at origin + (i + 0.5, j + 0.5, k + 0.5) * spacing (texel centres in
// OpenGL's convention), world frame, metres. Values are stored x fastest, then y, then z, six
// floats per point in the order +x, -x, +y, -y, +z, -z.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "vloc/synth/lighting.h"
#include "vloc/synth/world.h"

namespace vloc::synth {

struct LampVolume {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // world, metres
  Eigen::Vector3d spacing = Eigen::Vector3d::Constant(0.15);
  std::array<int, 3> size = {0, 0, 0};  // grid points along x, y, z
  std::vector<float> irradiance;        // 6 per grid point, see above

  // Trilinear interpolation at world point p (clamped to the grid), for the axis direction
  // `direction` (0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z): what the renderer's texture lookup returns.
  float Sample(const Eigen::Vector3d& p, int direction) const;
};

// The lamp irradiance above at point p for the axis direction `direction`, summed directly.
float LampIrradiance(const std::vector<Eigen::Vector3d>& lamp_positions, const Eigen::Vector3d& p,
                     int direction);

// Positions of the lamps switched on under `lighting`.
std::vector<Eigen::Vector3d> SwitchedOnLamps(const World& world, const Lighting& lighting);

// Bakes the volume over the building's interior plus a margin of half a metre. horizontal and
// vertical spacing in metres (> 0).
LampVolume BakeLampVolume(const std::vector<Eigen::Vector3d>& lamp_positions,
                          const Eigen::Vector3d& world_size, double horizontal_spacing_m = 0.15,
                          double vertical_spacing_m = 0.1);

}  // namespace vloc::synth
