#pragma once

// Which keyframes of a map build are matched with each other: every keyframe with the
// `window` keyframes before it in its own recording (neighbours in time), plus every pair whose
// views overlap by their known poses, so that keyframes of the same place that are far apart in
// time (a loop, or a second recording of the place) get associated too.
//
// Overlap (both must hold): camera centres within `overlap_distance_m`, optical axes (camera +z
// in the map frame) within `overlap_angle_deg`. Poses are cam_from_map.

#include <utility>
#include <vector>

#include "vloc/geometry/rigid3d.h"
#include "vloc/util/status.h"

namespace vloc {

struct KeyframePairOptions {
  int window = 6;                    // earlier keyframes of the same recording
  double overlap_distance_m = 0.0;   // 0: no overlap pairs
  double overlap_angle_deg = 35.0;
  Status Validate() const;
};

// recording[k]: which recording keyframe k comes from (keyframes of one recording in time
// order; empty: all one recording). Returns pairs (i, j), i < j, sorted and unique.
std::vector<std::pair<int, int>> SelectKeyframePairs(const std::vector<Rigid3d>& cam_from_map,
                                                     const std::vector<int>& recording,
                                                     const KeyframePairOptions& options);

}  // namespace vloc
