#pragma once

// Which keyframes of a map build are matched with each other: every keyframe with the
// `window` keyframes before it in its own recording (neighbours in time), plus every pair whose
// views overlap by their known poses, so that keyframes of the same place that are far apart in
// time (a loop, or a second recording of the place) get associated too.
//
// Overlap (both must hold): camera centres within `overlap_distance_m`, optical axes (camera +z
// in the map frame) within `overlap_angle_deg`; per keyframe at most `max_overlap_pairs` of
// them (the nearest, ties by index), so the pairs of a keyframe may come from either end.
// Poses are cam_from_map.

#include <utility>
#include <vector>

#include "vloc/geometry/rigid3d.h"
#include "vloc/util/status.h"

namespace vloc {

struct KeyframePairOptions {
  int window = 6;                    // earlier keyframes of the same recording
  double overlap_distance_m = 0.0;   // 0: no overlap pairs
  double overlap_angle_deg = 35.0;
  // At most this many overlap partners per keyframe, the nearest by centre distance (a camera
  // turning on the spot overlaps with every keyframe: TUM fr1_rpy gave 9214 pairs for 148
  // keyframes without this bound); 0: no bound.
  int max_overlap_pairs = 8;
  Status Validate() const;
};

// recording[k]: which recording keyframe k comes from (keyframes of one recording in time
// order; empty: all one recording). Returns pairs (i, j), i < j, sorted and unique.
std::vector<std::pair<int, int>> SelectKeyframePairs(const std::vector<Rigid3d>& cam_from_map,
                                                     const std::vector<int>& recording,
                                                     const KeyframePairOptions& options);

}  // namespace vloc
