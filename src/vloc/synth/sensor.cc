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
  // The whole response before the noise is tabulated per channel over x = exposure * radiance in
  // [0, kMaxX] (1 - exp(-kMaxX) is white to 8 bits), in kSteps steps.
  constexpr int kSteps = 8192;
  constexpr float kMaxX = 8.0f;
  const double exposure = sensor.exposure * exposure_scale;
  std::vector<float> response(3 * (kSteps + 1));
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i <= kSteps; ++i) {
      const double x = kMaxX * i / kSteps;
      double y = 1.0 - std::exp(-x);
      y = 0.5 + sensor.contrast * (sensor.white_balance[c] * y - 0.5) + sensor.black_level;
      y = std::clamp(y, 0.0, 1.0);
      response[c * (kSteps + 1) + i] = static_cast<float>(255.0 * std::pow(y, 1.0 / sensor.gamma));
    }
  }
  // Standard normal samples, drawn in an order given by an LCG per sample.
  constexpr int kNormals = 1 << 12;
  std::vector<float> normals(kNormals);
  Random random(noise_seed);
  for (float& n : normals) n = static_cast<float>(random.Normal());
  const float to_index = static_cast<float>(exposure * kSteps / kMaxX);
  const float read2 = static_cast<float>(sensor.read_noise * sensor.read_noise);
  const float shot = static_cast<float>(sensor.shot_noise);
  const bool noisy = read2 > 0.0f || shot > 0.0f;
  std::uint64_t state = Mix64(noise_seed);
  const size_t pixels = image.data.size() / 3;
  const float* in = radiance.data.data();
  std::uint8_t* out = image.data.data();
  for (size_t p = 0; p < pixels; ++p) {
    for (int channel = 0; channel < 3; ++channel, ++in, ++out) {
      const float index = std::clamp(*in * to_index, 0.0f, static_cast<float>(kSteps));
      float value = response[channel * (kSteps + 1) + static_cast<int>(index)];
      if (noisy) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;  // LCG step per sample
        value += std::sqrt(read2 + shot * value) * normals[(state >> 40) & (kNormals - 1)];
      }
      // Round half away from zero (as std::lround) on the clamped, non-negative value.
      *out = static_cast<std::uint8_t>(std::clamp(value, 0.0f, 255.0f) + 0.5f);
    }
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
