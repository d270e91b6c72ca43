#pragma once

// When tracking hands a new keyframe to the local mapper: ORB-SLAM2's NeedNewKeyFrame for stereo
// and RGB-D (Mur-Artal and Tardos, T-RO 2017, section V-E):
//   c1a: max_frames have passed since the last keyframe;
//   c1b: min_frames have passed and the mapper is idle;
//   c1c: the frame tracks fewer than 25 % of the reference keyframe's points, or it needs close
//        points (fewer than close_tracked_max close keypoints tracked while close_untracked_min
//        could be created);
//   c2:  it tracks fewer than ref_ratio of the reference points (or needs close points), but more
//        than min_tracked inliers in all (map points and the last frame's depth points, so
//        that a frame which sees no map point any more still extends the map).
// A keyframe is inserted when (c1a or c1b or c1c) and c2, and the mapper queue holds fewer than
// max_queue keyframes (tracking never waits for the mapper).

#include "vloc/util/status.h"

namespace vloc::tracking {

struct KeyframeDecisionOptions {
  int max_frames = 30;  // about one second of video
  int min_frames = 0;
  double ref_ratio = 0.75;
  int min_tracked = 15;
  int close_tracked_max = 100;
  int close_untracked_min = 70;
  int max_queue = 3;
  Status Validate() const;
};

struct KeyframeDecisionInput {
  int frames_since_keyframe = 0;
  int reference_points = 0;  // points of the reference keyframe seen by >= 2 keyframes
  int tracked = 0;           // map points tracked by the frame (inliers)
  int inliers = 0;           // all inliers, including the last frame's depth points
  int close_tracked = 0;     // close keypoints (depth <= close_depth_m) with a tracked point
  int close_untracked = 0;   // close keypoints without one
  int mapper_queue = 0;      // keyframes waiting or in process in the mapper
};

bool NeedNewKeyframe(const KeyframeDecisionInput& input, const KeyframeDecisionOptions& options);

}  // namespace vloc::tracking
