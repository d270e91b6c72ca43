#pragma once

// Map building from a recorded sequence (`vloc map build`) or from posed images (COLMAP import):
// keyframe selection on the poses, features per keyframe through a caller-given extractor, depth
// from the rectified stereo pair (features of the right image matched along the row) or from the
// depth image, then BuildMap (map_builder.h). Monocular sequences rely on multi-view
// triangulation alone.
//
// Poses: the sequence's reference poses, or the given trajectory, at each frame's time:
// interpolated between the poses before and after it when both lie within
// max_pose_time_difference_s, else the nearest one within it. They are world_from_cam; the map
// frame is that world frame.

#include <functional>
#include <string>

#include "vloc/dataset/sequence.h"
#include "vloc/mapping/keyframe_depth.h"
#include "vloc/mapping/map_builder.h"
#include "vloc/mapping/patch_stereo.h"

namespace vloc {

// Features of one image (CV_8UC1 or CV_8UC3 as the sequence stores it).
using FeatureFunction = std::function<Result<FeatureSet>(const cv::Mat& image)>;
// Called after each keyframe's features, with (done, total).
using ProgressFunction = std::function<void(size_t, size_t)>;

// How stereo keyframes get their keypoint depths.
enum class StereoMethod {
  kPatch,       // ZNCC along the row on the images, sub-pixel (patch_stereo.h)
  kDescriptor,  // descriptor matching against the right image's keypoints (keyframe_depth.h)
};

struct SequenceMapOptions {
  double keyframe_distance_m = 0.3;
  double keyframe_angle_deg = 8.0;
  size_t max_keyframes = 0;  // 0: no limit
  double max_pose_time_difference_s = 0.02;
  StereoMethod stereo_method = StereoMethod::kPatch;
  StereoDepthOptions stereo;      // kDescriptor
  PatchStereoOptions patch_stereo;  // kPatch
  MapBuildOptions build;
  Status Validate() const;

  // The defaults for a recording of `sensor` (configs/map_{stereo,rgbd}.yaml write them out): the
  // declarations above for stereo (and mono), looser pixel thresholds and the built-in
  // triangulator on the depth images for RGB-D.
  static SequenceMapOptions ForSensor(SensorType sensor);
};

struct SequenceMapStats {
  size_t frames = 0;
  size_t frames_with_pose = 0;
  std::vector<size_t> keyframe_frames;  // sequence frame index of each keyframe
  MapBuildStats build;
  double features_ms = 0.0;  // extraction and depth, all keyframes
  double total_ms = 0.0;
};

// Keyframe selection, features and depths: the keyframes BuildMapFromSequence gives BuildMap
// (before the stereo baseline is put into the build options). Failure: as BuildMapFromSequence.
Result<std::vector<MappingKeyframe>> LoadMappingKeyframes(const Sequence& sequence, const Trajectory* poses,
                                                          const FeatureFunction& extract,
                                                          const SequenceMapOptions& options,
                                                          const ProgressFunction& progress = nullptr,
                                                          SequenceMapStats* stats = nullptr);

// The depths of keyframe->features.keypoints for `frame` by the options' stereo method (stereo
// sequences with a right image; kDescriptor extracts the right image's features), the depth image
// (RGB-D) or none (empty depth_m). Failure: the extractor's or the stereo matcher's status.
Status ComputeKeyframeDepth(const Sequence& sequence, const Frame& frame, const FeatureFunction& extract,
                            const SequenceMapOptions& options, MappingKeyframe* keyframe);

// Failure: FailedPrecondition-like kInvalidArgument "... has no reference poses" when neither the
// sequence nor `poses` gives a pose for any frame; the frame loader's and extractor's statuses.
Result<PriorMap> BuildMapFromSequence(const Sequence& sequence, const Trajectory* poses,
                                      const FeatureFunction& extract,
                                      const SequenceMapOptions& options,
                                      const ProgressFunction& progress = nullptr,
                                      SequenceMapStats* stats = nullptr);

// Several recordings of the same place whose poses share one frame, in one map: each
// recording's keyframes as above (with its own camera, the map's cameras in recording order, and
// MappingKeyframe::recording set), then one BuildMap over all of them. poses (one per sequence,
// or empty for the reference poses) as above. The stereo baseline is the first stereo
// sequence's. Failure: as BuildMapFromSequence, kInvalidArgument for no sequences, a poses list
// of another length or recordings with different features.
Result<PriorMap> BuildMapFromSequences(const std::vector<const Sequence*>& sequences,
                                       const std::vector<const Trajectory*>& poses,
                                       const FeatureFunction& extract,
                                       const SequenceMapOptions& options,
                                       const ProgressFunction& progress = nullptr,
                                       SequenceMapStats* stats = nullptr);

}  // namespace vloc
