#pragma once

// The camera's response: scene radiance (synth/image.h RadianceImage) to an 8-bit image.
//   x = exposure * radiance;  y = 1 - exp(-x)  (soft highlight roll-off)
//   y = white_balance * y;  y = 0.5 + contrast * (y - 0.5) + black_level;  y = y^(1/gamma)
//   value = 255 * y + N(0, read_noise^2 + shot_noise * 255 * y), rounded and clamped.
// Noise is drawn from a hash of `noise_seed` and the pixel, so it is deterministic.

#include <Eigen/Core>
#include <cstdint>

#include "vloc/synth/image.h"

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

RgbImage ApplySensor(const RadianceImage& radiance, const SensorModel& sensor,
                     double exposure_scale, std::uint64_t noise_seed);

// Average of equally weighted radiance images of one size (motion blur over sub-exposures).
RadianceImage AverageRadiance(const std::vector<RadianceImage>& images);

}  // namespace vloc::synth
