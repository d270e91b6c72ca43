#pragma once

// The texture generators of the garage world. Each is a pure function of its seed (and of the
// season for the few surfaces that change with it). Statistics follow real surfaces: concrete
// with several scales of noise, cracks and stains; painted walls with bands (low texture);
// formwork boards (repetitive); posters and signs with glyph-like text (corners, edges);
// hazard stripes (repetitive); vegetation blobs.

#include <cstdint>

#include "vloc/synth/texture.h"

namespace vloc::synth {

enum class Season { kSummer, kAutumn };

Texture ConcreteFloorTexture(std::uint64_t seed, bool wet);
Texture CeilingTexture(std::uint64_t seed);
// A wall 8 m wide and 2.8 m high; `band` is the colour of the painted band at 0.9 to 1.25 m.
// `plain` walls are freshly painted, with hardly any texture.
Texture WallTexture(std::uint64_t seed, const Rgb& band, bool plain);
Texture PosterTexture(std::uint64_t seed);
Texture SignTexture(std::uint64_t seed, const Rgb& background);
// A pillar face 0.6 m x 2.8 m: hazard stripes at the bottom and the pillar's number.
Texture PillarTexture(std::uint64_t seed, int number);
Texture PaintTexture(std::uint64_t seed, const Rgb& paint);
// Floor decal: a lane arrow (kind 0) or bay numbers (kind 1), painted over concrete.
Texture FloorDecalTexture(std::uint64_t seed, int kind, const Rgb& paint);
Texture CarBodyTexture(std::uint64_t seed, const Rgb& paint);
Texture CarCabinTexture(std::uint64_t seed, const Rgb& paint);
Texture RubberTexture(std::uint64_t seed);
Texture MetalTexture(std::uint64_t seed);
Texture LampTexture();
Texture VegetationTexture(std::uint64_t seed, Season season);
Texture GroundTexture(std::uint64_t seed, Season season);
Texture FacadeTexture(std::uint64_t seed);
Texture DoorTexture(std::uint64_t seed);

}  // namespace vloc::synth
