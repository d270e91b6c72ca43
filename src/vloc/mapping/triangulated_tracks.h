#pragma once

// What a triangulation back-end of BuildMap (map_builder.h) hands to the map assembly: the
// kept points with their observations, the keypoints as the map keeps them (the built-in
// back-end moves them by sub-pixel alignment) and the keyframe poses (refined or as given).

#include <vector>

#include <Eigen/Core>

#include "vloc/features/types.h"
#include "vloc/geometry/rigid3d.h"

namespace vloc {

struct TrackObservation {
  int keyframe = 0;  // index into BuildMap's keyframes
  int keypoint = 0;  // index into that keyframe's keypoints
};

struct TriangulatedTrack {
  Eigen::Vector3d point_in_map = Eigen::Vector3d::Zero();
  std::vector<TrackObservation> observations;  // at most one per keyframe
};

struct TriangulatedTracks {
  std::vector<TriangulatedTrack> tracks;
  std::vector<std::vector<Keypoint>> keypoints;  // per keyframe
  std::vector<Rigid3d> cam_from_map;             // per keyframe
};

}  // namespace vloc
