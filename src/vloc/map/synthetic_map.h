#pragma once

// A synthetic prior map for tests and benchmarks: keyframes on a circle looking outwards at a
// ring of points, each point seen by the keyframes that face it, random unit descriptors.

#include <random>

#include "vloc/map/prior_map.h"

namespace vloc {

struct SyntheticMapOptions {
  int num_keyframes = 20;
  int points_per_keyframe = 50;  // new points created at each keyframe
  int descriptor_dim = 64;
  int keypoints_per_keyframe = 200;
  int global_descriptor_dim = 32;
  // > 0: the map carries a VLAD global descriptor model of this many clusters (PCA to
  // global_descriptor_dim, at most keyframes - 1), trained on random local descriptors of every
  // keyframe, and the keyframes' global descriptors come from it.
  int global_descriptor_clusters = 0;
  unsigned seed = 1;
};

PriorMap MakeSyntheticMap(const SyntheticMapOptions& options);

}  // namespace vloc
