#pragma once

// Procedural textures: a float RGB canvas with the few painting primitives the world needs
// (tileable multi-octave value noise, rectangles, discs, thick lines, glyph-like symbols), and the
// 8-bit texture the renderer uploads. All painting is deterministic given its seeds.
//
// Canvas coordinates are texels, x right, y down; colours are linear RGB in [0, 1] (albedo).

#include <array>
#include <cstdint>
#include <vector>

namespace vloc::synth {

using Rgb = std::array<float, 3>;

// An 8-bit RGB texture, row 0 first; width and height are powers of two (for mipmapping).
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

class Canvas {
 public:
  Canvas(int width, int height, Rgb fill);

  int width() const { return width_; }
  int height() const { return height_; }
  Rgb Get(int x, int y) const;
  void Set(int x, int y, const Rgb& c);

  // Multiplies every texel by (1 + amplitude * n), n in [-1, 1] being fractal value noise with
  // `octaves` octaves whose coarsest cell is `period` texels. Tileable when period divides the
  // canvas size. `tint` scales the noise per channel (colour variation).
  void ModulateNoise(std::uint64_t seed, int period, int octaves, float amplitude,
                     const Rgb& tint = {1.0f, 1.0f, 1.0f});
  // Sparse small dark or light speckles: `count` discs of radius up to `max_radius`.
  void Speckle(std::uint64_t seed, int count, float max_radius, float strength);
  // Thin dark cracks made of random walks.
  void Cracks(std::uint64_t seed, int count, int length, float darkness);

  // Painting with coverage-weighted (anti-aliased) edges; coordinates may be fractional.
  void FillRect(float x0, float y0, float x1, float y1, const Rgb& c, float opacity = 1.0f);
  void FillDisc(float cx, float cy, float radius, const Rgb& c, float opacity = 1.0f);
  void DrawLine(float x0, float y0, float x1, float y1, float thickness, const Rgb& c,
                float opacity = 1.0f);
  // A glyph-like symbol (letter-ish strokes on a 5 x 7 grid chosen by `code`) in the box
  // [x, x + size * 5/7] x [y, y + size].
  void DrawGlyph(std::uint64_t code, float x, float y, float size, const Rgb& c);
  // A row of `count` glyphs starting at (x, y).
  void DrawText(std::uint64_t seed, int count, float x, float y, float size, const Rgb& c);

  // Clamps to [0, 1] and quantises. Rounds to nearest.
  Texture ToTexture() const;

 private:
  void Blend(int x, int y, const Rgb& c, float alpha);

  int width_;
  int height_;
  std::vector<float> pixels_;
};

// Tileable 2-D value noise in [-1, 1] with smooth (quintic) interpolation; the lattice wraps
// after period_x cells in x and period_y cells in y.
float ValueNoise(std::uint64_t seed, float x, float y, int period_x, int period_y);

}  // namespace vloc::synth
