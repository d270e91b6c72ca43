#include "vloc/mapping/map_build_config.h"

namespace vloc {

Status ReadSequenceMapOptions(ConfigFile& config, SequenceMapOptions* options) {
  ConfigSection keyframes = config.Section("keyframes");
  keyframes.Read("distance_m", &options->keyframe_distance_m);
  keyframes.Read("angle_deg", &options->keyframe_angle_deg);
  int max_count = static_cast<int>(options->max_keyframes);
  if (keyframes.Read("max_count", &max_count)) options->max_keyframes = max_count > 0 ? max_count : 0;
  keyframes.Read("max_pose_time_difference_s", &options->max_pose_time_difference_s);

  ConfigSection s = config.Section("stereo");
  std::string method = options->stereo_method == StereoMethod::kPatch ? "patch" : "descriptor";
  if (s.Read("method", &method)) {
    if (method == "patch") {
      options->stereo_method = StereoMethod::kPatch;
    } else if (method == "descriptor") {
      options->stereo_method = StereoMethod::kDescriptor;
    } else {
      return InvalidArgument("map build config: stereo.method must be patch or descriptor, not '" +
                             method + "'");
    }
  }
  PatchStereoOptions& patch = options->patch_stereo;
  ConfigSection p = s.Section("patch");
  p.Read("half_window", &patch.half_window);
  p.Read("min_disparity_px", &patch.min_disparity_px);
  p.Read("min_depth_m", &patch.min_depth_m);
  p.Read("min_score", &patch.min_score);
  p.Read("uniqueness_margin", &patch.uniqueness_margin);
  p.Read("min_stddev", &patch.min_stddev);
  p.Read("refine", &patch.refine);
  StereoDepthOptions& stereo = options->stereo;
  s.Read("row_tolerance_px", &stereo.row_tolerance_px);
  s.Read("min_disparity_px", &stereo.min_disparity_px);
  s.Read("min_depth_m", &stereo.min_depth_m);
  s.Read("ratio", &stereo.ratio);
  s.Read("max_float_distance", &stereo.max_float_distance);
  s.Read("max_binary_distance", &stereo.max_binary_distance);

  MapBuildOptions& build = options->build;
  ConfigSection b = config.Section("build");
  std::string triangulator = build.triangulator == MapTriangulator::kColmap ? "colmap" : "builtin";
  if (b.Read("triangulator", &triangulator)) {
    if (triangulator == "colmap") {
      build.triangulator = MapTriangulator::kColmap;
    } else if (triangulator == "builtin") {
      build.triangulator = MapTriangulator::kBuiltin;
    } else {
      return InvalidArgument("map build config: build.triangulator must be colmap or builtin, not '" +
                             triangulator + "'");
    }
  }
  b.Read("association_window", &build.association_window);
  b.Read("overlap_distance_m", &build.overlap_distance_m);
  b.Read("overlap_angle_deg", &build.overlap_angle_deg);
  b.Read("max_overlap_pairs", &build.max_overlap_pairs);
  b.Read("projection_radius_px", &build.projection_radius_px);
  b.Read("ratio", &build.ratio);
  b.Read("max_float_distance", &build.max_float_distance);
  b.Read("max_binary_distance", &build.max_binary_distance);
  b.Read("epipolar_max_px", &build.epipolar_max_px);
  b.Read("epipolar_matching_with_depth", &build.epipolar_matching_with_depth);
  b.Read("min_views", &build.min_views);
  b.Read("min_redundancy_with_depth", &build.min_redundancy_with_depth);
  b.Read("min_parallax_deg", &build.min_parallax_deg);
  b.Read("max_reprojection_error_px", &build.max_reprojection_error_px);
  b.Read("pixel_sigma_px", &build.pixel_sigma_px);
  b.Read("virtual_baseline_m", &build.virtual_baseline_m);
  b.Read("max_depth_m", &build.max_depth_m);
  b.Read("max_position_sigma_m", &build.max_position_sigma_m);
  b.Read("max_depth_disagreement", &build.max_depth_disagreement);
  b.Read("max_point_distance_m", &build.max_point_distance_m);
  b.Read("refine_points", &build.refine_points);
  b.Read("refine_poses", &build.refine_poses);
  b.Read("pose_prior_sigma_rotation_rad", &build.pose_prior_sigma_rotation_rad);
  b.Read("pose_prior_sigma_translation_m", &build.pose_prior_sigma_translation_m);
  b.Read("subpixel_refinement", &build.subpixel_refinement);
  b.Read("subpixel_scale", &build.subpixel_scale);
  ConfigSection sp = b.Section("subpixel");
  sp.Read("half_window", &build.subpixel.half_window);
  sp.Read("search_px", &build.subpixel.search_px);
  sp.Read("iterations", &build.subpixel.iterations);
  sp.Read("min_score", &build.subpixel.min_score);
  sp.Read("min_stddev", &build.subpixel.min_stddev);
  ColmapTriangulatorOptions& colmap = build.colmap;
  ConfigSection c = b.Section("colmap");
  c.Read("executable", &colmap.executable);
  c.Read("min_num_matches", &colmap.min_num_matches);
  c.Read("tri_min_angle_deg", &colmap.tri_min_angle_deg);
  c.Read("tri_create_max_angle_error_deg", &colmap.tri_create_max_angle_error_deg);
  c.Read("tri_continue_max_angle_error_deg", &colmap.tri_continue_max_angle_error_deg);
  c.Read("tri_merge_max_reproj_error_px", &colmap.tri_merge_max_reproj_error_px);
  c.Read("tri_complete_max_reproj_error_px", &colmap.tri_complete_max_reproj_error_px);
  c.Read("filter_max_reproj_error_px", &colmap.filter_max_reproj_error_px);
  c.Read("filter_min_tri_angle_deg", &colmap.filter_min_tri_angle_deg);
  c.Read("tri_ignore_two_view_tracks", &colmap.tri_ignore_two_view_tracks);
  c.Read("num_threads", &colmap.num_threads);
  c.Read("refine_tracks", &colmap.refine_tracks);
  c.Read("use_depth", &colmap.use_depth);
  c.Read("max_position_sigma_m", &colmap.max_position_sigma_m);
  c.Read("max_reprojection_error_px", &colmap.max_reprojection_error_px);
  c.Read("subpixel_min_score", &colmap.subpixel_min_score);
  c.Read("subpixel_min_stddev", &colmap.subpixel_min_stddev);

  GlobalDescriptorOptions& global = build.global_descriptor;
  ConfigSection g = b.Section("global_descriptor");
  std::string global_method = GlobalDescriptorMethodName(global.method);
  if (g.Read("method", &global_method)) {
    if (global_method == "vlad") {
      global.method = GlobalDescriptorMethod::kVlad;
    } else if (global_method == "mean") {
      global.method = GlobalDescriptorMethod::kMean;
    } else {
      return InvalidArgument("map build config: global_descriptor.method must be vlad or mean, not '" +
                             global_method + "'");
    }
  }
  g.Read("clusters", &global.clusters);
  g.Read("max_vlad_dims", &global.max_vlad_dims);
  g.Read("assignments", &global.assignments);
  g.Read("normalize_residuals", &global.normalize_residuals);
  g.Read("power", &global.power);
  g.Read("output_dims", &global.output_dims);
  g.Read("whitening_shrinkage", &global.whitening_shrinkage);
  g.Read("kmeans_iterations", &global.kmeans_iterations);
  g.Read("max_training_descriptors", &global.max_training_descriptors);
  int global_seed = static_cast<int>(global.seed);
  if (g.Read("seed", &global_seed)) global.seed = static_cast<unsigned>(global_seed);

  VLOC_RETURN_IF_ERROR(config.Finish());
  VLOC_RETURN_IF_ERROR(global.Validate().WithContext("map build config"));
  return options->Validate();
}

}  // namespace vloc
