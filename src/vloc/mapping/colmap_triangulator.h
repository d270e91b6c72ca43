#pragma once

// The COLMAP triangulation back-end of BuildMap (MapTriangulator::kColmap), the way hloc builds
// maps from known poses: vloc's features and matches go into a COLMAP database, the reference
// poses into an input model, `colmap point_triangulator` triangulates, merges and filters tracks
// with the poses fixed, and its output model comes back as tracks.
//
// Per keyframe pair (keyframe_pairs.h): descriptors matched mutually with the ratio test
// (options.ratio, max_float_distance / max_binary_distance), kept when the match lies within
// options.epipolar_max_px of the epipolar line of the known poses; pairs with at least
// colmap.min_num_matches such matches are written as CALIBRATED two-view geometries.
// Work folder (colmap.work_dir, else a temporary one removed afterwards):
//   database.db, input/{cameras,images,points3D}.txt, images/ (empty: no colours are needed),
//   output/ (COLMAP's binary model), colmap.log (COLMAP's output).
// Keypoints and poses stay as given; depths are not used (COLMAP triangulates from the views).
//
// Precondition: BuildMap has validated the options, cameras and keyframes. Failure: kNotFound
// when `colmap` cannot be run, kInternal naming the command when it fails (with the log's last
// line), kInvalidArgument when the work folder cannot be created or written, the database
// writer's and the model reader's statuses.

#include <utility>
#include <vector>

#include "vloc/mapping/map_builder.h"
#include "vloc/mapping/triangulated_tracks.h"

namespace vloc {

Result<TriangulatedTracks> TriangulateWithColmap(const std::vector<Camera>& cameras,
                                                 const std::vector<MappingKeyframe>& keyframes,
                                                 const std::vector<std::pair<int, int>>& pairs,
                                                 const MapBuildOptions& options, MapBuildStats* stats);

}  // namespace vloc
