#include "vloc/synth/lamp_volume.h"

#include <algorithm>
#include <cmath>

#include "vloc/util/check.h"

namespace vloc::synth {
namespace {

// Adds one lamp's contribution at l = lamp - p to the six directional values.
inline void AddLamp(const Eigen::Vector3f& l, float* e) {
  const float d2 = l.squaredNorm();
  const float inv_d = 1.0f / std::sqrt(std::max(d2, 1e-12f));
  const float downward = 0.15f + 0.85f * std::max(l.z() * inv_d, 0.0f);
  const float w = downward * inv_d / (d2 + 0.25f);
  e[0] += w * std::max(l.x(), 0.0f);
  e[1] += w * std::max(-l.x(), 0.0f);
  e[2] += w * std::max(l.y(), 0.0f);
  e[3] += w * std::max(-l.y(), 0.0f);
  e[4] += w * std::max(l.z(), 0.0f);
  e[5] += w * std::max(-l.z(), 0.0f);
}

}  // namespace

float LampIrradiance(const std::vector<Eigen::Vector3d>& lamp_positions, const Eigen::Vector3d& p,
                     int direction) {
  VLOC_CHECK(direction >= 0 && direction < 6);
  float e[6] = {0, 0, 0, 0, 0, 0};
  for (const Eigen::Vector3d& q : lamp_positions) AddLamp((q - p).cast<float>(), e);
  return e[direction];
}

std::vector<Eigen::Vector3d> SwitchedOnLamps(const World& world, const Lighting& lighting) {
  std::vector<Eigen::Vector3d> positions;
  for (const Lamp& lamp : world.lamps()) {
    if (lighting.lamp_groups_on[lamp.group % 3]) positions.push_back(lamp.position);
  }
  return positions;
}

float LampVolume::Sample(const Eigen::Vector3d& p, int direction) const {
  VLOC_CHECK(direction >= 0 && direction < 6 && !irradiance.empty());
  int i0[3];
  float f[3];
  for (int a = 0; a < 3; ++a) {
    const double g = std::clamp((p[a] - origin[a]) / spacing[a] - 0.5, 0.0, size[a] - 1.0);
    i0[a] = std::min(static_cast<int>(g), size[a] - 2 < 0 ? 0 : size[a] - 2);
    f[a] = static_cast<float>(g - i0[a]);
  }
  float value = 0.0f;
  for (int c = 0; c < 8; ++c) {
    size_t index = 0;
    float weight = 1.0f;
    for (int a = 2; a >= 0; --a) {
      const int bit = (c >> a) & 1;
      const int i = std::min(i0[a] + bit, size[a] - 1);
      index = index * size[a] + i;
      weight *= bit ? f[a] : 1.0f - f[a];
    }
    value += weight * irradiance[6 * index + direction];
  }
  return value;
}

LampVolume BakeLampVolume(const std::vector<Eigen::Vector3d>& lamp_positions,
                          const Eigen::Vector3d& world_size, double horizontal_spacing_m,
                          double vertical_spacing_m) {
  VLOC_CHECK(horizontal_spacing_m > 0 && vertical_spacing_m > 0);
  LampVolume volume;
  const Eigen::Vector3d margin(0.5, 0.5, 0.2);
  volume.origin = -margin;
  volume.spacing = Eigen::Vector3d(horizontal_spacing_m, horizontal_spacing_m, vertical_spacing_m);
  for (int a = 0; a < 3; ++a) {
    volume.size[a] = static_cast<int>(std::ceil((world_size[a] + 2 * margin[a]) / volume.spacing[a]));
  }
  const size_t points = static_cast<size_t>(volume.size[0]) * volume.size[1] * volume.size[2];
  volume.irradiance.assign(6 * points, 0.0f);
  std::vector<Eigen::Vector3f> lamps;
  for (const Eigen::Vector3d& q : lamp_positions) lamps.push_back(q.cast<float>());
  size_t index = 0;
  for (int k = 0; k < volume.size[2]; ++k) {
    for (int j = 0; j < volume.size[1]; ++j) {
      for (int i = 0; i < volume.size[0]; ++i, ++index) {
        const Eigen::Vector3f p = (volume.origin + Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5)
                                                       .cwiseProduct(volume.spacing))
                                      .cast<float>();
        float* e = &volume.irradiance[6 * index];
        for (const Eigen::Vector3f& q : lamps) AddLamp(q - p, e);
      }
    }
  }
  return volume;
}

}  // namespace vloc::synth
