#pragma once

// Reading `vloc map build --config FILE` into SequenceMapOptions (util/config.h does the YAML).
// Keys (all optional; absent keys keep the defaults of the recording's sensor,
// SequenceMapOptions::ForSensor, whose fields are declared in sequence_mapper.h / map_builder.h /
// keyframe_depth.h):
//
//   keyframes: {distance_m, angle_deg, max_count, max_pose_time_difference_s}
//   stereo:    {method: patch | descriptor,
//               patch: {half_window, min_disparity_px, min_depth_m, min_score, uniqueness_margin,
//                       min_stddev, refine},
//               (descriptor method:) row_tolerance_px, min_disparity_px, min_depth_m, ratio,
//               max_float_distance, max_binary_distance}
//   build:     {triangulator: builtin | colmap, association_window, overlap_distance_m,
//               overlap_angle_deg, max_overlap_pairs, projection_radius_px, ratio, max_float_distance,
//               max_binary_distance, epipolar_max_px, epipolar_matching_with_depth, min_views,
//               min_redundancy_with_depth, min_parallax_deg, max_reprojection_error_px, pixel_sigma_px,
//               virtual_baseline_m, max_depth_m, max_position_sigma_m, max_depth_disagreement,
//               max_point_distance_m,
//               refine_points, refine_poses, pose_prior_sigma_rotation_rad,
//               pose_prior_sigma_translation_m, subpixel_refinement, subpixel_scale,
//               subpixel: {half_window, search_px, iterations, min_score, min_stddev},
//               colmap: {executable, min_num_matches, tri_min_angle_deg,
//                        tri_create_max_angle_error_deg, tri_continue_max_angle_error_deg,
//                        tri_merge_max_reproj_error_px, tri_complete_max_reproj_error_px,
//                        filter_max_reproj_error_px, filter_min_tri_angle_deg,
//                        tri_ignore_two_view_tracks, num_threads, refine_tracks, use_depth,
//                        max_position_sigma_m, max_reprojection_error_px, subpixel_min_score,
//                        subpixel_min_stddev},
//               global_descriptor: {method: vlad | mean, clusters, max_vlad_dims, assignments,
//                                   normalize_residuals, power, output_dims, whitening_shrinkage,
//                                   kmeans_iterations, max_training_descriptors, seed}}
//
// Failure: the config's one-line errors (file, line, key), unknown keys included, and the
// options' Validate() message.

#include <string>

#include "vloc/mapping/sequence_mapper.h"
#include "vloc/util/config.h"

namespace vloc {

// Reads the keys above from the top level of `config` into *options (start from
// SequenceMapOptions::ForSensor), then checks that every key of the file was read
// (ConfigFile::Finish) and that the options are valid.
Status ReadSequenceMapOptions(ConfigFile& config, SequenceMapOptions* options);

// The defaults for `sensor` (SequenceMapOptions::ForSensor), then the keys of the file at
// `config_path` over them (none when it is empty). Failure: as ConfigFile::Load and
// ReadSequenceMapOptions.
Result<SequenceMapOptions> LoadSequenceMapOptions(SensorType sensor, const std::string& config_path);

// Every key above with its value in `options` (`Yaml()` reads back as the same options); the
// colmap work folder is a flag (--keep-work), not a key.
ConfigFieldWriter WriteSequenceMapOptions(const SequenceMapOptions& options);

}  // namespace vloc
