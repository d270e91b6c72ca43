#pragma once

// The camera's response: scene radiance to an 8-bit image, per channel c (applied by the
// renderer's sensor pass, synth/internal/gl_shaders.h):
//   x = exposure * exposure_scale * radiance;  y = 1 - exp(-x)  (soft highlight roll-off)
//   y = clamp(0.5 + contrast * (white_balance_c * y - 0.5) + black_level, 0, 1);  y = y^(1/gamma)
//   value = 255 * y + N(0, read_noise^2 + shot_noise * 255 * y), rounded and clamped to 0..255.
// The noise comes from an integer hash of the pixel and a per-image seed, so it is deterministic.

#include <Eigen/Core>

namespace vloc::synth {

struct SensorModel {
  double exposure = 4.0;
  Eigen::Vector3d white_balance = Eigen::Vector3d::Ones();
  double contrast = 1.0;
  double black_level = 0.0;
  double gamma = 2.2;
  double read_noise = 0.8;  // standard deviation in 8-bit levels
  double shot_noise = 0.02;  // variance per 8-bit level of signal
};

}  // namespace vloc::synth
