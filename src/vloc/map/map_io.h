#pragma once

// The prior map's file format (.vmap): one binary file, little-endian.
//
//   magic "VLOCMAP\x1a" (8 bytes), u16 major version, u16 minor version, u32 section count,
//   u32 CRC-32 of those 16 bytes, then sections: u32 tag, u64 payload size, u32 CRC-32 (zlib) of
//   the payload, payload.
//
// Sections, in this order:
//   META  feature model, descriptor type, width and storage (float16 / float32 / bytes), cameras,
//         counts of keyframes, points and observations, build options (text)
//   KFRM  keyframes: id, timestamp, name, camera, cam_from_map, keypoints (x, y float32, score
//         float16, octave u8), global descriptor (float16)
//   PNTS  points: id, position (float64), mean viewing direction, viewing angle and distance range
//   OBSV  observations, grouped by point: (keyframe id, keypoint index); keyframes'
//   keypoint-to-point
//         links are derived from them on load, so nothing is stored twice
//   DESC  one descriptor per point, float16 by default
//   GDSC  (since 1.1; only when the map has one) the global descriptor model: u8 layout version
//         (1), u8 descriptor type, u32 clusters K, u32 input width D, u32 PCA dimensions R (0:
//         none), u8 assignments per descriptor, u8 residual normalisation (0 / 1), f32 power;
//         K x D centroids (float16); when R > 0, the K·D PCA mean (float16), the R x K·D
//         projection (per row: f32 scale, K·D int8) and R whitening scales (float32). A 1.0
//         file has none: an empty model, the mean descriptor.
// Spatial and covisibility indices are rebuilt on load (map_index.h): cheaper than storing them.
//
// Files of the same major version are read (unknown sections of a newer minor version are
// skipped); other majors are rejected. Every count and size is checked before use, every section
// against its CRC, and the loaded map against PriorMap::Validate, so a truncated, bit-flipped or
// foreign file gives one DataLoss line naming the file, never a crash or a huge allocation.
// Writes go to a temporary file renamed at the end.

#include <string>

#include "vloc/map/prior_map.h"
#include "vloc/util/status.h"

namespace vloc {

constexpr uint16_t kMapFormatMajor = 1;
constexpr uint16_t kMapFormatMinor = 1;

struct MapWriteOptions {
  bool float16_descriptors = true;  // halves the size; learned descriptors lose nothing useful
};

struct MapReadOptions {
  // Off only for fuzzing, so that mutated payloads reach the section parsers instead of stopping
  // at the checksum; the parsers must be safe on any bytes either way.
  bool verify_checksums = true;
};

Status SaveMap(const PriorMap& map, const std::string& path, const MapWriteOptions& options = {});
Result<PriorMap> LoadMap(const std::string& path);

// The same on bytes in memory (used by the file functions, the corruption tests and the fuzzer).
// `name` is used in error messages.
std::string SerializeMap(const PriorMap& map, const MapWriteOptions& options = {});
Result<PriorMap> DeserializeMap(const std::string& bytes, const std::string& name = "map",
                                const MapReadOptions& options = {});

}  // namespace vloc
