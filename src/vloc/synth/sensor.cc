#include "vloc/synth/sensor.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "vloc/synth/random.h"
#include "vloc/util/check.h"

namespace vloc::synth {

RgbImage ApplySensor(const RadianceImage& radiance, const SensorModel& sensor,
                     double exposure_scale, std::uint64_t noise_seed) {
  RgbImage image(radiance.width, radiance.height);
  const float exposure = static_cast<float>(sensor.exposure * exposure_scale);
  const float inv_gamma = static_cast<float>(1.0 / sensor.gamma);
  const float contrast = static_cast<float>(sensor.contrast);
  const float black = static_cast<float>(sensor.black_level);
  const float wb[3] = {static_cast<float>(sensor.white_balance.x()),
                       static_cast<float>(sensor.white_balance.y()),
                       static_cast<float>(sensor.white_balance.z())};
  // A lookup table over the tone curve keeps this cheap: 4096 steps of y before the gamma.
  constexpr int kLut = 4096;
  std::vector<float> gamma_lut(kLut + 1);
  for (int i = 0; i <= kLut; ++i) gamma_lut[i] = 255.0f * std::pow(static_cast<float>(i) / kLut, inv_gamma);
  const size_t n = image.data.size();
  Random random(noise_seed);
  for (size_t i = 0; i < n; ++i) {
    const int channel = static_cast<int>(i % 3);
    float y = 1.0f - std::exp(-exposure * std::max(radiance.data[i], 0.0f));
    y = 0.5f + contrast * (wb[channel] * y - 0.5f) + black;
    y = std::clamp(y, 0.0f, 1.0f);
    float value = gamma_lut[static_cast<int>(y * kLut)];
    const double sigma2 = sensor.read_noise * sensor.read_noise + sensor.shot_noise * value;
    if (sigma2 > 0.0) value += static_cast<float>(std::sqrt(sigma2) * random.Normal());
    image.data[i] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
  }
  return image;
}

RadianceImage AverageRadiance(const std::vector<RadianceImage>& images) {
  VLOC_CHECK(!images.empty());
  RadianceImage out(images[0].width, images[0].height);
  for (const RadianceImage& image : images) {
    VLOC_CHECK(image.data.size() == out.data.size()) << "radiance images of different sizes";
    for (size_t i = 0; i < out.data.size(); ++i) out.data[i] += image.data[i];
  }
  const float inv = 1.0f / static_cast<float>(images.size());
  for (float& v : out.data) v *= inv;
  return out;
}

}  // namespace vloc::synth
