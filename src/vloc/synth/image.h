#pragma once

// Plain image buffers of the synthetic-world renderer. Row-major, row 0 at the top, pixel (u, v)
// centred at integer coordinates (the OpenCV convention used by every vloc camera model).

#include <cstdint>
#include <vector>

namespace vloc::synth {

// 8-bit RGB (R, G, B interleaved), `data.size() == 3 * width * height`.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> data;

  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), data(static_cast<size_t>(3) * w * h, 0) {}
  std::uint8_t* at(int u, int v) { return &data[3 * (static_cast<size_t>(v) * width + u)]; }
  const std::uint8_t* at(int u, int v) const {
    return &data[3 * (static_cast<size_t>(v) * width + u)];
  }
};

// Depth along the camera z axis in metres; 0 where nothing was hit (sky, beyond the far plane).
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> data;

  DepthImage() = default;
  DepthImage(int w, int h) : width(w), height(h), data(static_cast<size_t>(w) * h, 0.0f) {}
  float at(int u, int v) const { return data[static_cast<size_t>(v) * width + u]; }
  float& at(int u, int v) { return data[static_cast<size_t>(v) * width + u]; }
};

// Pinhole intrinsics of a rectified camera: u = fx * x / z + cx, v = fy * y / z + cy.
struct PinholeIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 380.0;
  double fy = 380.0;
  double cx = 319.5;
  double cy = 239.5;
};

}  // namespace vloc::synth
