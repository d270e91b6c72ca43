#include "vloc/mapping/map_build_config.h"

namespace vloc {
namespace {

// Every key of `vloc map build --config`, for reading and for writing (util/config.h).
template <typename Fields, typename Options>
void MapBuildFields(Fields& fields, Options& options) {
  fields.Field("keyframes.distance_m", &options.keyframe_distance_m);
  fields.Field("keyframes.angle_deg", &options.keyframe_angle_deg);
  fields.Field("keyframes.max_count", &options.max_keyframes);
  fields.Field("keyframes.max_pose_time_difference_s", &options.max_pose_time_difference_s);

  fields.Choice("stereo.method", &options.stereo_method,
                {{"patch", StereoMethod::kPatch}, {"descriptor", StereoMethod::kDescriptor}});
  auto& patch = options.patch_stereo;
  fields.Field("stereo.patch.half_window", &patch.half_window);
  fields.Field("stereo.patch.min_disparity_px", &patch.min_disparity_px);
  fields.Field("stereo.patch.min_depth_m", &patch.min_depth_m);
  fields.Field("stereo.patch.min_score", &patch.min_score);
  fields.Field("stereo.patch.uniqueness_margin", &patch.uniqueness_margin);
  fields.Field("stereo.patch.min_stddev", &patch.min_stddev);
  fields.Field("stereo.patch.refine", &patch.refine);
  auto& stereo = options.stereo;
  fields.Field("stereo.row_tolerance_px", &stereo.row_tolerance_px);
  fields.Field("stereo.min_disparity_px", &stereo.min_disparity_px);
  fields.Field("stereo.min_depth_m", &stereo.min_depth_m);
  fields.Field("stereo.ratio", &stereo.ratio);
  fields.Field("stereo.max_float_distance", &stereo.max_float_distance);
  fields.Field("stereo.max_binary_distance", &stereo.max_binary_distance);

  auto& build = options.build;
  fields.Choice("build.triangulator", &build.triangulator,
                {{"colmap", MapTriangulator::kColmap}, {"builtin", MapTriangulator::kBuiltin}});
  fields.Field("build.association_window", &build.association_window);
  fields.Field("build.overlap_distance_m", &build.overlap_distance_m);
  fields.Field("build.overlap_angle_deg", &build.overlap_angle_deg);
  fields.Field("build.max_overlap_pairs", &build.max_overlap_pairs);
  fields.Field("build.projection_radius_px", &build.projection_radius_px);
  fields.Field("build.ratio", &build.ratio);
  fields.Field("build.max_float_distance", &build.max_float_distance);
  fields.Field("build.max_binary_distance", &build.max_binary_distance);
  fields.Field("build.epipolar_max_px", &build.epipolar_max_px);
  fields.Field("build.epipolar_matching_with_depth", &build.epipolar_matching_with_depth);
  fields.Field("build.min_views", &build.min_views);
  fields.Field("build.min_redundancy_with_depth", &build.min_redundancy_with_depth);
  fields.Field("build.min_parallax_deg", &build.min_parallax_deg);
  fields.Field("build.max_reprojection_error_px", &build.max_reprojection_error_px);
  fields.Field("build.pixel_sigma_px", &build.pixel_sigma_px);
  fields.Field("build.virtual_baseline_m", &build.virtual_baseline_m);
  fields.Field("build.max_depth_m", &build.max_depth_m);
  fields.Field("build.max_position_sigma_m", &build.max_position_sigma_m);
  fields.Field("build.max_depth_disagreement", &build.max_depth_disagreement);
  fields.Field("build.max_point_distance_m", &build.max_point_distance_m);
  fields.Field("build.refine_points", &build.refine_points);
  fields.Field("build.refine_poses", &build.refine_poses);
  fields.Field("build.pose_prior_sigma_rotation_rad", &build.pose_prior_sigma_rotation_rad);
  fields.Field("build.pose_prior_sigma_translation_m", &build.pose_prior_sigma_translation_m);
  fields.Field("build.subpixel_refinement", &build.subpixel_refinement);
  fields.Field("build.subpixel_scale", &build.subpixel_scale);
  fields.Field("build.subpixel.half_window", &build.subpixel.half_window);
  fields.Field("build.subpixel.search_px", &build.subpixel.search_px);
  fields.Field("build.subpixel.iterations", &build.subpixel.iterations);
  fields.Field("build.subpixel.min_score", &build.subpixel.min_score);
  fields.Field("build.subpixel.min_stddev", &build.subpixel.min_stddev);

  auto& colmap = build.colmap;
  fields.Field("build.colmap.executable", &colmap.executable);
  fields.Field("build.colmap.min_num_matches", &colmap.min_num_matches);
  fields.Field("build.colmap.tri_min_angle_deg", &colmap.tri_min_angle_deg);
  fields.Field("build.colmap.tri_create_max_angle_error_deg", &colmap.tri_create_max_angle_error_deg);
  fields.Field("build.colmap.tri_continue_max_angle_error_deg",
               &colmap.tri_continue_max_angle_error_deg);
  fields.Field("build.colmap.tri_merge_max_reproj_error_px", &colmap.tri_merge_max_reproj_error_px);
  fields.Field("build.colmap.tri_complete_max_reproj_error_px",
               &colmap.tri_complete_max_reproj_error_px);
  fields.Field("build.colmap.filter_max_reproj_error_px", &colmap.filter_max_reproj_error_px);
  fields.Field("build.colmap.filter_min_tri_angle_deg", &colmap.filter_min_tri_angle_deg);
  fields.Field("build.colmap.tri_ignore_two_view_tracks", &colmap.tri_ignore_two_view_tracks);
  fields.Field("build.colmap.num_threads", &colmap.num_threads);
  fields.Field("build.colmap.refine_tracks", &colmap.refine_tracks);
  fields.Field("build.colmap.use_depth", &colmap.use_depth);
  fields.Field("build.colmap.max_position_sigma_m", &colmap.max_position_sigma_m);
  fields.Field("build.colmap.max_reprojection_error_px", &colmap.max_reprojection_error_px);
  fields.Field("build.colmap.subpixel_min_score", &colmap.subpixel_min_score);
  fields.Field("build.colmap.subpixel_min_stddev", &colmap.subpixel_min_stddev);

  auto& global = build.global_descriptor;
  fields.Choice("build.global_descriptor.method", &global.method,
                {{"vlad", GlobalDescriptorMethod::kVlad}, {"mean", GlobalDescriptorMethod::kMean}});
  fields.Field("build.global_descriptor.clusters", &global.clusters);
  fields.Field("build.global_descriptor.max_vlad_dims", &global.max_vlad_dims);
  fields.Field("build.global_descriptor.assignments", &global.assignments);
  fields.Field("build.global_descriptor.normalize_residuals", &global.normalize_residuals);
  fields.Field("build.global_descriptor.power", &global.power);
  fields.Field("build.global_descriptor.output_dims", &global.output_dims);
  fields.Field("build.global_descriptor.whitening_shrinkage", &global.whitening_shrinkage);
  fields.Field("build.global_descriptor.kmeans_iterations", &global.kmeans_iterations);
  fields.Field("build.global_descriptor.max_training_descriptors", &global.max_training_descriptors);
  fields.Field("build.global_descriptor.seed", &global.seed);
}

}  // namespace

Status ReadSequenceMapOptions(ConfigFile& config, SequenceMapOptions* options) {
  ConfigFieldReader reader(config);
  MapBuildFields(reader, *options);
  VLOC_RETURN_IF_ERROR(config.Finish());
  VLOC_RETURN_IF_ERROR(options->build.global_descriptor.Validate().WithContext("map build config"));
  return options->Validate();
}

Result<SequenceMapOptions> LoadSequenceMapOptions(SensorType sensor, const std::string& config_path) {
  SequenceMapOptions options = SequenceMapOptions::ForSensor(sensor);
  if (!config_path.empty()) {
    VLOC_ASSIGN_OR_RETURN(ConfigFile config, ConfigFile::Load(config_path));
    VLOC_RETURN_IF_ERROR(ReadSequenceMapOptions(config, &options));
  }
  return options;
}

ConfigFieldWriter WriteSequenceMapOptions(const SequenceMapOptions& options) {
  ConfigFieldWriter writer;
  MapBuildFields(writer, options);
  return writer;
}

}  // namespace vloc
