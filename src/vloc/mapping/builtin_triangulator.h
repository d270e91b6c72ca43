#pragma once

// The built-in triangulation back-end of BuildMap (steps 1 to 3 of map_builder.h): association
// over the given keyframe pairs by projection of keypoints with a depth and by descriptor
// matching along epipolar lines, tracks merged best first, sub-pixel alignment of each track's
// observations, multi-view triangulation, refinement with the poses fixed (or held by priors)
// and the filters of step 3.
//
// Precondition: BuildMap has validated the options, cameras and keyframes. pairs are (j, i),
// j < i, indices into keyframes (keyframe_pairs.h). Fills the stats' association, sub-pixel,
// triangulation, refinement and filter fields. Failure: the matchers' statuses.
// given: associations made elsewhere (one observation per keyframe each): step 1 is skipped
// (pairs unused) and these tracks go through steps 1b to 3.

#include <utility>
#include <vector>

#include "vloc/mapping/map_builder.h"
#include "vloc/mapping/triangulated_tracks.h"

namespace vloc {

// Tracks associated elsewhere (the COLMAP back-end's), each with a first position (for the
// scale of sub-pixel alignment); use_depth: the keyframes' depths enter refinement and filters.
struct GivenTracks {
  std::vector<TriangulatedTrack> tracks;
  bool use_depth = false;
};

Result<TriangulatedTracks> TriangulateBuiltin(const std::vector<Camera>& cameras,
                                              const std::vector<MappingKeyframe>& keyframes,
                                              const std::vector<std::pair<int, int>>& pairs,
                                              const MapBuildOptions& options, MapBuildStats* stats,
                                              const GivenTracks* given = nullptr);

}  // namespace vloc
