#pragma once

// A recording made darker and worse, to test localization across conditions on real images that
// were taken in one condition (our own "night"): for 8-bit intensities I in [0, 1],
//   I' = clamp(gain * I^gamma + n),  n ~ N(0, noise_sigma / 255)  per pixel and channel,
// after a Gaussian blur of blur_sigma_px (defocus and motion at a long exposure). gamma > 1
// darkens the mid-tones more than the highlights, as a camera's response at low light; the noise
// is drawn from a generator seeded per frame, so a conversion is reproducible.

#include <cstdint>

#include <opencv2/core.hpp>

#include "vloc/util/status.h"

namespace vloc {

struct DegradationOptions {
  double gamma = 1.0;
  double gain = 1.0;
  double noise_sigma = 0.0;    // in 8-bit levels
  double blur_sigma_px = 0.0;  // 0: no blur
  uint64_t seed = 1;
  Status Validate() const;
};

// "Night" as scripts/tum_localization_split.sh uses it: gamma 2.2, gain 0.35, noise 4 levels,
// blur 1.2 px.
DegradationOptions NightDegradation();

// `image`: CV_8UC1 or CV_8UC3; the result has its type and size. `frame` varies the noise.
cv::Mat DegradeImage(const cv::Mat& image, const DegradationOptions& options, uint64_t frame);

}  // namespace vloc
