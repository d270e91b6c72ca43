#pragma once

// `vloc odometry --config FILE`: a YAML file read into OdometryOptions over the sensor's defaults
// (OdometryOptions::ForSensor). Only the keys the file lists change; unknown keys are errors
// naming the file, line and key (util/config.h). Sections and keys (see configs/odometry_*.yaml):
//
//   threaded: bool
//   handoff_frames: int (0: newest snapshot; N: deterministic hand-off N frames after a keyframe)
//   frame:    num_features, right_num_features, scale_factor, num_levels, ini_fast_threshold,
//             min_fast_threshold, rgbd_virtual_baseline_m, close_depth_baselines, min_depth_m,
//             max_depth_m, stereo_max_hamming_bits, stereo_ratio, stereo_mutual, stereo_min_zncc
//             (tracking/stereo_matcher.h)
//   tracker:  last_frame_radius_px, local_map_radius_px, wide_radius_px, wide_ratio,
//             max_descriptor_bits, local_map_ratio, min_view_cos, min_last_frame_matches,
//             last_frame_min_candidates, min_map_inliers_alone, min_inliers, intermediate_rounds,
//             min_depth_keypoints_for_map, min_new_points, recover_in_local_map,
//             recovery_radius_factor, max_extrapolated_frames,
//             refinement: {num_rounds, iterations_per_round, chi2_mono, chi2_stereo,
//                          function_tolerance}
//   keyframes: max_frames, min_frames, ref_ratio, min_tracked, close_tracked_max,
//             close_untracked_min, max_queue
//   mapper:   min_new_points, covisible_keyframes, min_shared_points, search_radius_px,
//             max_descriptor_bits, fuse_duplicates, max_keyframes, max_fixed_keyframes,
//             cull_keyframes, abort_bundle_for_new_keyframe,
//             redundant_fraction,
//             bundle: {robust_iterations, inlier_iterations, chi2_mono, chi2_stereo}
//
// The ORB pyramid of the tracker follows the extractor's (frame.scale_factor, frame.num_levels).
// The result is validated: a value out of range gives kInvalidArgument prefixed with the file.

#include <string>

#include "vloc/pipeline/odometry_pipeline.h"
#include "vloc/util/config.h"

namespace vloc::pipeline {

// Reads the keys of `config` into *options (which holds the defaults) and validates the result.
// `name` (the file) prefixes validation errors.
Status ReadOdometryConfig(ConfigFile* config, const std::string& name, OdometryOptions* options);

// Loads `path` and reads it as above.
Status LoadOdometryConfig(const std::string& path, OdometryOptions* options);

// Every key above with its value in `options` (`Yaml()` reads back as the same options).
ConfigFieldWriter WriteOdometryOptions(const OdometryOptions& options);

}  // namespace vloc::pipeline
