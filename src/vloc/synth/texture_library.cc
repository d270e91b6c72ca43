#include "vloc/synth/texture_library.h"

#include <algorithm>
#include <cmath>

#include "vloc/synth/random.h"

namespace vloc::synth {
namespace {

Rgb Scale(const Rgb& c, float s) { return {c[0] * s, c[1] * s, c[2] * s}; }

Rgb RandomColour(Random& random, float lo, float hi) {
  return {static_cast<float>(random.Uniform(lo, hi)), static_cast<float>(random.Uniform(lo, hi)),
          static_cast<float>(random.Uniform(lo, hi))};
}

// A saturated colour for posters and cars.
Rgb VividColour(Random& random) {
  static const Rgb kPalette[] = {{0.80f, 0.10f, 0.10f}, {0.10f, 0.30f, 0.75f},
                                 {0.95f, 0.75f, 0.10f}, {0.10f, 0.55f, 0.25f},
                                 {0.90f, 0.45f, 0.10f}, {0.55f, 0.15f, 0.60f},
                                 {0.92f, 0.92f, 0.90f}, {0.08f, 0.08f, 0.10f},
                                 {0.15f, 0.65f, 0.75f}, {0.60f, 0.60f, 0.62f}};
  const Rgb base = kPalette[random.Index(10)];
  const float s = static_cast<float>(random.Uniform(0.8, 1.1));
  return Scale(base, s);
}

}  // namespace

Texture ConcreteFloorTexture(std::uint64_t seed, bool wet) {
  Random random(seed);
  const float grey = static_cast<float>(random.Uniform(0.42, 0.55));
  Canvas canvas(1024, 1024, {grey, grey * 0.98f, grey * 0.95f});
  canvas.ModulateNoise(seed + 1, 256, 6, 0.35f, {1.0f, 1.0f, 1.05f});
  canvas.ModulateNoise(seed + 2, 16, 3, 0.12f);
  canvas.Speckle(seed + 3, 2500, 2.5f, 0.35f);
  canvas.Cracks(seed + 4, 10, 60, 0.45f);
  // Oil and tyre stains: large soft dark discs.
  for (int i = 0; i < 6; ++i) {
    const float x = static_cast<float>(random.Uniform(0, 1024));
    const float y = static_cast<float>(random.Uniform(0, 1024));
    const float r = static_cast<float>(random.Uniform(20, 90));
    for (int k = 0; k < 6; ++k) {
      canvas.FillDisc(x, y, r * (1.0f - 0.14f * k), Scale({grey, grey, grey}, 0.6f), 0.12f);
    }
  }
  if (wet) canvas.ModulateNoise(seed + 5, 512, 3, 0.5f, {0.9f, 0.95f, 1.1f});
  return canvas.ToTexture();
}

Texture CeilingTexture(std::uint64_t seed) {
  Canvas canvas(512, 512, {0.55f, 0.55f, 0.53f});
  canvas.ModulateNoise(seed + 1, 128, 5, 0.25f);
  // Formwork boards: a seam every 64 texels (0.5 m), a repetitive pattern.
  for (int y = 0; y < 512; y += 64) canvas.FillRect(0, y, 512, y + 2.0f, {0.38f, 0.38f, 0.36f});
  canvas.Speckle(seed + 2, 500, 1.5f, 0.3f);
  return canvas.ToTexture();
}

Texture WallTexture(std::uint64_t seed, const Rgb& band, bool plain) {
  // 1024 x 512 texels over 8 m x 2.8 m: 128 texels/m horizontally, ~183 vertically.
  Canvas canvas(1024, 512, {0.78f, 0.77f, 0.74f});
  canvas.ModulateNoise(seed + 1, 256, plain ? 2 : 5, plain ? 0.03f : 0.18f);
  const float band_top = 512.0f * (2.8f - 1.25f) / 2.8f, band_bottom = 512.0f * (2.8f - 0.9f) / 2.8f;
  canvas.FillRect(0, band_top, 1024, band_bottom, band);
  // Dirt near the floor.
  canvas.FillRect(0, 512 * (2.8f - 0.15f) / 2.8f, 1024, 512, {0.40f, 0.39f, 0.37f}, 0.6f);
  if (!plain) {
    canvas.Speckle(seed + 2, 900, 2.0f, 0.3f);
    canvas.Cracks(seed + 3, 4, 40, 0.3f);
    // Concrete block joints: every 0.4 m horizontally, 0.2 m vertically (repetitive).
    for (int x = 0; x < 1024; x += 51) canvas.DrawLine(x, 0, x, band_top, 1.2f, {0.6f, 0.6f, 0.58f});
    for (float y = 0; y < band_top; y += 36.6f) canvas.DrawLine(0, y, 1024, y, 1.2f, {0.6f, 0.6f, 0.58f});
  }
  return canvas.ToTexture();
}

Texture PosterTexture(std::uint64_t seed) {
  Random random(seed);
  Canvas canvas(256, 512, VividColour(random));
  canvas.ModulateNoise(seed + 1, 64, 3, 0.1f);
  const int shapes = 3 + random.Index(5);
  for (int i = 0; i < shapes; ++i) {
    const Rgb c = VividColour(random);
    const float x = static_cast<float>(random.Uniform(0, 256));
    const float y = static_cast<float>(random.Uniform(0, 360));
    const float s = static_cast<float>(random.Uniform(20, 110));
    if (random.Chance(0.5)) {
      canvas.FillDisc(x, y, s, c);
    } else {
      canvas.FillRect(x - s, y - s * 0.6f, x + s, y + s * 0.6f, c);
    }
  }
  // Headline and body text.
  const Rgb ink = random.Chance(0.5) ? Rgb{0.05f, 0.05f, 0.05f} : Rgb{0.97f, 0.97f, 0.95f};
  canvas.DrawText(seed + 2, 5, 20, 370, 34, ink);
  for (int line = 0; line < 4; ++line) {
    canvas.DrawText(seed + 10 + line, 12, 16, 420 + line * 20.0f, 14, ink);
  }
  // Frame.
  canvas.FillRect(0, 0, 256, 6, {0.1f, 0.1f, 0.1f});
  canvas.FillRect(0, 506, 256, 512, {0.1f, 0.1f, 0.1f});
  canvas.FillRect(0, 0, 6, 512, {0.1f, 0.1f, 0.1f});
  canvas.FillRect(250, 0, 256, 512, {0.1f, 0.1f, 0.1f});
  return canvas.ToTexture();
}

Texture SignTexture(std::uint64_t seed, const Rgb& background) {
  Canvas canvas(256, 64, background);
  canvas.FillRect(3, 3, 253, 61, background);
  canvas.DrawLine(3, 3, 253, 3, 3, {0.95f, 0.95f, 0.95f});
  canvas.DrawLine(3, 61, 253, 61, 3, {0.95f, 0.95f, 0.95f});
  canvas.DrawText(seed, 6, 60, 14, 36, {0.97f, 0.97f, 0.97f});
  // A pictogram.
  canvas.FillDisc(30, 32, 18, {0.97f, 0.97f, 0.97f});
  canvas.DrawGlyph(seed + 99, 20, 20, 24, background);
  return canvas.ToTexture();
}

Texture PillarTexture(std::uint64_t seed, int number) {
  // 128 x 512 over 0.6 m x 2.8 m.
  Canvas canvas(128, 512, {0.62f, 0.62f, 0.6f});
  canvas.ModulateNoise(seed + 1, 64, 5, 0.2f);
  canvas.Speckle(seed + 2, 150, 1.5f, 0.3f);
  // Hazard stripes on the lowest 0.8 m: diagonal yellow and black (repetitive, strong corners).
  const float top = 512.0f * (2.8f - 0.8f) / 2.8f;
  canvas.FillRect(0, top, 128, 512, {0.85f, 0.7f, 0.08f});
  for (int k = -8; k < 8; ++k) {
    const float x = k * 40.0f;
    canvas.DrawLine(x, 512, x + 146, top, 14, {0.06f, 0.06f, 0.06f});
  }
  // The pillar's number on a white plate at 1.5 to 1.9 m.
  const float plate_top = 512.0f * (2.8f - 1.9f) / 2.8f;
  canvas.FillRect(14, plate_top, 114, plate_top + 73, {0.93f, 0.93f, 0.9f});
  canvas.DrawGlyph(HashInts(seed, number, 1), 24, plate_top + 10, 52, {0.1f, 0.15f, 0.5f});
  canvas.DrawGlyph(HashInts(seed, number, 2), 68, plate_top + 10, 52, {0.1f, 0.15f, 0.5f});
  return canvas.ToTexture();
}

Texture PaintTexture(std::uint64_t seed, const Rgb& paint) {
  Canvas canvas(64, 64, paint);
  canvas.ModulateNoise(seed, 16, 3, 0.25f);
  canvas.Speckle(seed + 1, 40, 2.0f, 0.5f);
  return canvas.ToTexture();
}

Texture FloorDecalTexture(std::uint64_t seed, int kind, const Rgb& paint) {
  Canvas canvas(128, 256, {0.47f, 0.46f, 0.44f});
  canvas.ModulateNoise(seed + 1, 64, 5, 0.3f);
  if (kind == 0) {
    canvas.FillRect(48, 90, 80, 240, paint);
    canvas.DrawLine(64, 20, 20, 100, 14, paint);
    canvas.DrawLine(64, 20, 108, 100, 14, paint);
    canvas.FillRect(30, 96, 98, 104, paint);
  } else {
    canvas.DrawGlyph(HashInts(seed, 1), 14, 70, 70, paint);
    canvas.DrawGlyph(HashInts(seed, 2), 66, 70, 70, paint);
  }
  canvas.Speckle(seed + 2, 200, 2.0f, 0.4f);
  return canvas.ToTexture();
}

Texture CarBodyTexture(std::uint64_t seed, const Rgb& paint) {
  Canvas canvas(256, 128, paint);
  canvas.ModulateNoise(seed, 64, 3, 0.06f);
  // Panel seams, a number plate and lights.
  canvas.DrawLine(90, 0, 90, 128, 1.5f, Scale(paint, 0.5f));
  canvas.DrawLine(170, 0, 170, 128, 1.5f, Scale(paint, 0.5f));
  canvas.FillRect(100, 80, 160, 100, {0.92f, 0.92f, 0.9f});
  canvas.DrawText(seed + 1, 5, 104, 84, 12, {0.05f, 0.05f, 0.05f});
  canvas.FillRect(8, 40, 40, 60, {0.9f, 0.85f, 0.7f});
  canvas.FillRect(216, 40, 248, 60, {0.8f, 0.1f, 0.1f});
  return canvas.ToTexture();
}

Texture CarCabinTexture(std::uint64_t seed, const Rgb& paint) {
  Canvas canvas(256, 64, paint);
  canvas.FillRect(10, 8, 120, 60, {0.08f, 0.1f, 0.12f});
  canvas.FillRect(136, 8, 246, 60, {0.08f, 0.1f, 0.12f});
  canvas.ModulateNoise(seed, 32, 3, 0.15f);
  return canvas.ToTexture();
}

Texture RubberTexture(std::uint64_t seed) {
  Canvas canvas(64, 64, {0.06f, 0.06f, 0.06f});
  canvas.ModulateNoise(seed, 16, 3, 0.3f);
  canvas.FillDisc(32, 32, 14, {0.5f, 0.5f, 0.52f});
  return canvas.ToTexture();
}

Texture MetalTexture(std::uint64_t seed) {
  Canvas canvas(256, 64, {0.5f, 0.52f, 0.55f});
  canvas.ModulateNoise(seed, 64, 4, 0.15f);
  for (int x = 0; x < 256; x += 64) canvas.FillRect(x, 0, x + 6.0f, 64, {0.3f, 0.3f, 0.32f});
  return canvas.ToTexture();
}

Texture LampTexture() {
  Canvas canvas(16, 16, {1.0f, 1.0f, 1.0f});
  return canvas.ToTexture();
}

Texture VegetationTexture(std::uint64_t seed, Season season) {
  Random random(seed);
  const Rgb base = season == Season::kSummer ? Rgb{0.12f, 0.32f, 0.08f} : Rgb{0.45f, 0.25f, 0.08f};
  Canvas canvas(512, 512, base);
  canvas.ModulateNoise(seed + 1, 128, 6, 0.5f, {1.2f, 1.0f, 0.8f});
  for (int i = 0; i < 1500; ++i) {
    const Rgb leaf = season == Season::kSummer
                         ? Rgb{static_cast<float>(random.Uniform(0.05, 0.25)),
                               static_cast<float>(random.Uniform(0.25, 0.55)), 0.05f}
                         : Rgb{static_cast<float>(random.Uniform(0.45, 0.8)),
                               static_cast<float>(random.Uniform(0.15, 0.4)), 0.05f};
    canvas.FillDisc(static_cast<float>(random.Uniform(0, 512)),
                    static_cast<float>(random.Uniform(0, 512)),
                    static_cast<float>(random.Uniform(2, 9)), leaf);
  }
  return canvas.ToTexture();
}

Texture GroundTexture(std::uint64_t seed, Season season) {
  const Rgb base = season == Season::kSummer ? Rgb{0.25f, 0.35f, 0.15f} : Rgb{0.4f, 0.33f, 0.22f};
  Canvas canvas(512, 512, base);
  canvas.ModulateNoise(seed, 128, 6, 0.45f, {1.1f, 1.0f, 0.9f});
  canvas.Speckle(seed + 1, 800, 3.0f, 0.4f);
  return canvas.ToTexture();
}

Texture FacadeTexture(std::uint64_t seed) {
  Random random(seed);
  const Rgb wall = RandomColour(random, 0.45f, 0.75f);
  Canvas canvas(512, 512, wall);
  canvas.ModulateNoise(seed + 1, 128, 4, 0.15f);
  // A regular grid of windows: strongly repetitive.
  for (int row = 0; row < 8; ++row) {
    for (int col = 0; col < 8; ++col) {
      const float shade = static_cast<float>(random.Uniform(0.1, 0.35));
      canvas.FillRect(col * 64 + 14.0f, row * 64 + 12.0f, col * 64 + 50.0f, row * 64 + 50.0f,
                      {shade, shade * 1.05f, shade * 1.15f});
    }
  }
  return canvas.ToTexture();
}

Texture DoorTexture(std::uint64_t seed) {
  Canvas canvas(128, 256, {0.3f, 0.35f, 0.45f});
  canvas.ModulateNoise(seed, 32, 4, 0.12f);
  canvas.FillRect(10, 10, 118, 246, {0.25f, 0.3f, 0.4f});
  canvas.FillRect(20, 40, 108, 110, {0.75f, 0.8f, 0.85f});
  canvas.FillRect(96, 130, 110, 140, {0.8f, 0.8f, 0.75f});
  return canvas.ToTexture();
}

}  // namespace vloc::synth
