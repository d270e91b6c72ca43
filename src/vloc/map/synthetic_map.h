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
  unsigned seed = 1;
};

PriorMap MakeSyntheticMap(const SyntheticMapOptions& options);

}  // namespace vloc
