#include "vloc/synth/texture.h"

#include <algorithm>
#include <cmath>

#include "vloc/synth/random.h"
#include "vloc/util/check.h"

namespace vloc::synth {
namespace {

float Smooth(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

int Wrap(int i, int period) {
  const int m = i % period;
  return m < 0 ? m + period : m;
}

float LatticeValue(std::uint64_t seed, int ix, int iy) {
  return static_cast<float>(HashToUnit(HashInts(seed, ix, iy)) * 2.0 - 1.0);
}

}  // namespace

float ValueNoise(std::uint64_t seed, float x, float y, int period_x, int period_y) {
  const float fx = std::floor(x);
  const float fy = std::floor(y);
  const int ix = static_cast<int>(fx);
  const int iy = static_cast<int>(fy);
  const float tx = Smooth(x - fx);
  const float ty = Smooth(y - fy);
  const int x0 = Wrap(ix, period_x), x1 = Wrap(ix + 1, period_x);
  const int y0 = Wrap(iy, period_y), y1 = Wrap(iy + 1, period_y);
  const float a = LatticeValue(seed, x0, y0), b = LatticeValue(seed, x1, y0);
  const float c = LatticeValue(seed, x0, y1), d = LatticeValue(seed, x1, y1);
  return (a + (b - a) * tx) * (1.0f - ty) + (c + (d - c) * tx) * ty;
}

Canvas::Canvas(int width, int height, Rgb fill) : width_(width), height_(height) {
  VLOC_CHECK(width > 0 && height > 0) << "canvas size " << width << "x" << height;
  pixels_.resize(static_cast<size_t>(3) * width * height);
  for (size_t i = 0; i < pixels_.size(); i += 3) {
    pixels_[i] = fill[0];
    pixels_[i + 1] = fill[1];
    pixels_[i + 2] = fill[2];
  }
}

Rgb Canvas::Get(int x, int y) const {
  const size_t i = 3 * (static_cast<size_t>(y) * width_ + x);
  return {pixels_[i], pixels_[i + 1], pixels_[i + 2]};
}

void Canvas::Set(int x, int y, const Rgb& c) {
  const size_t i = 3 * (static_cast<size_t>(y) * width_ + x);
  pixels_[i] = c[0];
  pixels_[i + 1] = c[1];
  pixels_[i + 2] = c[2];
}

void Canvas::Blend(int x, int y, const Rgb& c, float alpha) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_ || alpha <= 0.0f) return;
  const size_t i = 3 * (static_cast<size_t>(y) * width_ + x);
  for (int k = 0; k < 3; ++k) pixels_[i + k] += (c[k] - pixels_[i + k]) * std::min(alpha, 1.0f);
}

void Canvas::ModulateNoise(std::uint64_t seed, int period, int octaves, float amplitude,
                           const Rgb& tint) {
  // Octave o has cells of period / 2^o texels; its lattice wraps after the number of cells
  // across the canvas, so the noise tiles. Lattice values are tabulated once per octave.
  std::vector<float> noise(static_cast<size_t>(width_) * height_, 0.0f);
  float weight = 0.5f, norm = 0.0f;
  float cell = static_cast<float>(period);
  for (int o = 0; o < octaves && cell >= 1.0f; ++o) {
    const int cells_x = std::max(1, static_cast<int>(std::lround(width_ / cell)));
    const int cells_y = std::max(1, static_cast<int>(std::lround(height_ / cell)));
    std::vector<float> lattice(static_cast<size_t>(cells_x) * cells_y);
    for (int j = 0; j < cells_y; ++j) {
      for (int i = 0; i < cells_x; ++i) lattice[j * cells_x + i] = LatticeValue(seed + 7919u * o, i, j);
    }
    const float sx = static_cast<float>(cells_x) / width_, sy = static_cast<float>(cells_y) / height_;
    for (int y = 0; y < height_; ++y) {
      const float fy = y * sy;
      const int iy = static_cast<int>(fy);
      const float ty = Smooth(fy - iy);
      const float* row0 = &lattice[Wrap(iy, cells_y) * cells_x];
      const float* row1 = &lattice[Wrap(iy + 1, cells_y) * cells_x];
      float* out = &noise[static_cast<size_t>(y) * width_];
      for (int x = 0; x < width_; ++x) {
        const float fx = x * sx;
        const int ix = static_cast<int>(fx);
        const float tx = Smooth(fx - ix);
        const int x0 = ix % cells_x, x1 = (ix + 1) % cells_x;
        const float top = row0[x0] + (row0[x1] - row0[x0]) * tx;
        const float bottom = row1[x0] + (row1[x1] - row1[x0]) * tx;
        out[x] += weight * (top + (bottom - top) * ty);
      }
    }
    norm += weight;
    weight *= 0.5f;
    cell *= 0.5f;
  }
  if (norm <= 0.0f) return;
  for (size_t p = 0; p < noise.size(); ++p) {
    const float n = noise[p] / norm;
    for (int k = 0; k < 3; ++k) pixels_[3 * p + k] *= 1.0f + amplitude * tint[k] * n;
  }
}

void Canvas::Speckle(std::uint64_t seed, int count, float max_radius, float strength) {
  Random random(seed);
  for (int i = 0; i < count; ++i) {
    const float x = static_cast<float>(random.Uniform(0, width_));
    const float y = static_cast<float>(random.Uniform(0, height_));
    const float r = static_cast<float>(random.Uniform(0.5, max_radius));
    const float s = static_cast<float>(random.Uniform(-strength, strength));
    const Rgb base = Get(std::min(width_ - 1, static_cast<int>(x)),
                         std::min(height_ - 1, static_cast<int>(y)));
    const Rgb c = {std::max(0.0f, base[0] * (1 + s)), std::max(0.0f, base[1] * (1 + s)),
                   std::max(0.0f, base[2] * (1 + s))};
    FillDisc(x, y, r, c, 0.8f);
  }
}

void Canvas::Cracks(std::uint64_t seed, int count, int length, float darkness) {
  Random random(seed);
  for (int i = 0; i < count; ++i) {
    float x = static_cast<float>(random.Uniform(0, width_));
    float y = static_cast<float>(random.Uniform(0, height_));
    float angle = static_cast<float>(random.Uniform(0, 6.2832));
    for (int s = 0; s < length; ++s) {
      angle += static_cast<float>(random.Uniform(-0.6, 0.6));
      const float nx = x + 3.0f * std::cos(angle), ny = y + 3.0f * std::sin(angle);
      const Rgb base = Get(std::clamp(static_cast<int>(x), 0, width_ - 1),
                           std::clamp(static_cast<int>(y), 0, height_ - 1));
      DrawLine(x, y, nx, ny, 1.2f,
               {base[0] * (1 - darkness), base[1] * (1 - darkness), base[2] * (1 - darkness)});
      x = nx;
      y = ny;
    }
  }
}

void Canvas::FillRect(float x0, float y0, float x1, float y1, const Rgb& c, float opacity) {
  const int xa = std::max(0, static_cast<int>(std::floor(x0)));
  const int xb = std::min(width_ - 1, static_cast<int>(std::ceil(x1)));
  const int ya = std::max(0, static_cast<int>(std::floor(y0)));
  const int yb = std::min(height_ - 1, static_cast<int>(std::ceil(y1)));
  for (int y = ya; y <= yb; ++y) {
    const float cy = std::clamp(std::min(y + 1.0f, y1) - std::max(static_cast<float>(y), y0), 0.0f, 1.0f);
    for (int x = xa; x <= xb; ++x) {
      const float cx =
          std::clamp(std::min(x + 1.0f, x1) - std::max(static_cast<float>(x), x0), 0.0f, 1.0f);
      Blend(x, y, c, cx * cy * opacity);
    }
  }
}

void Canvas::FillDisc(float cx, float cy, float radius, const Rgb& c, float opacity) {
  const int xa = std::max(0, static_cast<int>(cx - radius - 1));
  const int xb = std::min(width_ - 1, static_cast<int>(cx + radius + 1));
  const int ya = std::max(0, static_cast<int>(cy - radius - 1));
  const int yb = std::min(height_ - 1, static_cast<int>(cy + radius + 1));
  for (int y = ya; y <= yb; ++y) {
    for (int x = xa; x <= xb; ++x) {
      const float d = std::hypot(x + 0.5f - cx, y + 0.5f - cy);
      Blend(x, y, c, std::clamp(radius - d + 0.5f, 0.0f, 1.0f) * opacity);
    }
  }
}

void Canvas::DrawLine(float x0, float y0, float x1, float y1, float thickness, const Rgb& c,
                      float opacity) {
  const float half = 0.5f * thickness;
  const int xa = std::max(0, static_cast<int>(std::min(x0, x1) - half - 1));
  const int xb = std::min(width_ - 1, static_cast<int>(std::max(x0, x1) + half + 1));
  const int ya = std::max(0, static_cast<int>(std::min(y0, y1) - half - 1));
  const int yb = std::min(height_ - 1, static_cast<int>(std::max(y0, y1) + half + 1));
  const float dx = x1 - x0, dy = y1 - y0;
  const float len2 = std::max(dx * dx + dy * dy, 1e-6f);
  for (int y = ya; y <= yb; ++y) {
    for (int x = xa; x <= xb; ++x) {
      const float px = x + 0.5f - x0, py = y + 0.5f - y0;
      const float t = std::clamp((px * dx + py * dy) / len2, 0.0f, 1.0f);
      const float d = std::hypot(px - t * dx, py - t * dy);
      Blend(x, y, c, std::clamp(half - d + 0.5f, 0.0f, 1.0f) * opacity);
    }
  }
}

void Canvas::DrawGlyph(std::uint64_t code, float x, float y, float size, const Rgb& c) {
  // Strokes between points of a 3 x 4 node grid, like a crude segment font: 3 to 5 strokes.
  const float cell_w = size * (5.0f / 7.0f) / 2.0f;
  const float cell_h = size / 3.0f;
  const float thickness = std::max(1.0f, size * 0.13f);
  Random random(code);
  const int strokes = 3 + random.Index(3);
  int node = random.Index(12);
  for (int s = 0; s < strokes; ++s) {
    int next = random.Index(12);
    if (next == node) next = (node + 5) % 12;
    const float ax = x + cell_w * (node % 3), ay = y + cell_h * (node / 3);
    const float bx = x + cell_w * (next % 3), by = y + cell_h * (next / 3);
    DrawLine(ax, ay, bx, by, thickness, c);
    node = random.Chance(0.6) ? next : random.Index(12);
  }
}

void Canvas::DrawText(std::uint64_t seed, int count, float x, float y, float size, const Rgb& c) {
  for (int i = 0; i < count; ++i) {
    DrawGlyph(HashInts(seed, i), x + i * size * 0.9f, y, size, c);
  }
}

Texture Canvas::ToTexture() const {
  Texture texture;
  texture.width = width_;
  texture.height = height_;
  texture.rgb.resize(pixels_.size());
  for (size_t i = 0; i < pixels_.size(); ++i) {
    texture.rgb[i] =
        static_cast<std::uint8_t>(std::lround(std::clamp(pixels_[i], 0.0f, 1.0f) * 255.0f));
  }
  return texture;
}

}  // namespace vloc::synth
