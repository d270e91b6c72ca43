#include "vloc/pipeline/odometry_config.h"

namespace vloc::pipeline {
namespace {

// Every key of `vloc odometry --config`, for reading and for writing (util/config.h).
template <typename Fields, typename Options>
void OdometryFields(Fields& fields, Options& options) {
  fields.Field("threaded", &options.threaded);
  fields.Field("handoff_frames", &options.handoff_frames);

  auto& f = options.frame;
  fields.Field("frame.num_features", &f.orb.num_features);
  fields.Field("frame.right_num_features", &f.right_num_features);
  fields.Field("frame.scale_factor", &f.orb.scale_factor);
  fields.Field("frame.num_levels", &f.orb.num_levels);
  fields.Field("frame.ini_fast_threshold", &f.orb.ini_fast_threshold);
  fields.Field("frame.min_fast_threshold", &f.orb.min_fast_threshold);
  fields.Field("frame.rgbd_virtual_baseline_m", &f.rgbd_virtual_baseline_m);
  fields.Field("frame.close_depth_baselines", &f.close_depth_baselines);
  fields.Field("frame.min_depth_m", &f.min_depth_m);
  fields.Field("frame.max_depth_m", &f.max_depth_m);
  fields.Field("frame.rolling_shutter_readout_ms", &f.rolling_shutter_readout_ms);
  fields.Field("frame.stereo_max_hamming_bits", &f.stereo.max_hamming_bits);
  fields.Field("frame.stereo_ratio", &f.stereo.ratio);
  fields.Field("frame.stereo_mutual", &f.stereo.mutual);
  fields.Field("frame.stereo_min_zncc", &f.stereo.min_zncc);
  fields.Field("frame.parallel_stereo_extraction", &f.parallel_stereo_extraction);

  auto& o = options.tracker;
  auto& t = o.tracker;
  fields.Field("tracker.last_frame_radius_px", &t.last_frame_radius_px);
  fields.Field("tracker.local_map_radius_px", &t.local_map_radius_px);
  fields.Field("tracker.wide_radius_px", &t.wide_radius_px);
  fields.Field("tracker.wide_ratio", &t.wide_ratio);
  fields.Field("tracker.max_descriptor_bits", &t.max_descriptor_bits);
  fields.Field("tracker.local_map_ratio", &t.local_map_ratio);
  fields.Field("tracker.min_view_cos", &t.min_view_cos);
  fields.Field("tracker.min_last_frame_matches", &t.min_last_frame_matches);
  fields.Field("tracker.last_frame_min_candidates", &t.last_frame_min_candidates);
  fields.Field("tracker.min_map_inliers_alone", &t.min_map_inliers_alone);
  fields.Field("tracker.min_inliers", &t.min_inliers);
  fields.Field("tracker.intermediate_rounds", &t.intermediate_rounds);
  fields.Field("tracker.angular_velocity_sigma_rad_s", &t.angular_velocity_sigma_rad_s);
  fields.Field("tracker.min_depth_keypoints_for_map", &o.min_depth_keypoints_for_map);
  fields.Field("tracker.min_new_points", &o.min_new_points);
  fields.Field("tracker.recover_in_local_map", &o.recover_in_local_map);
  fields.Field("tracker.recovery_radius_factor", &o.recovery_radius_factor);
  fields.Field("tracker.max_extrapolated_frames", &o.max_extrapolated_frames);
  fields.Field("tracker.refinement.num_rounds", &t.refinement.num_rounds);
  fields.Field("tracker.refinement.iterations_per_round", &t.refinement.iterations_per_round);
  fields.Field("tracker.refinement.chi2_mono", &t.refinement.chi2_mono);
  fields.Field("tracker.refinement.chi2_stereo", &t.refinement.chi2_stereo);
  fields.Field("tracker.refinement.function_tolerance", &t.refinement.function_tolerance);

  auto& k = o.keyframes;
  fields.Field("keyframes.max_frames", &k.max_frames);
  fields.Field("keyframes.min_frames", &k.min_frames);
  fields.Field("keyframes.ref_ratio", &k.ref_ratio);
  fields.Field("keyframes.min_tracked", &k.min_tracked);
  fields.Field("keyframes.close_tracked_max", &k.close_tracked_max);
  fields.Field("keyframes.close_untracked_min", &k.close_untracked_min);
  fields.Field("keyframes.max_queue", &k.max_queue);

  auto& m = options.mapper;
  fields.Field("mapper.min_new_points", &m.min_new_points);
  fields.Field("mapper.covisible_keyframes", &m.covisible_keyframes);
  fields.Field("mapper.min_shared_points", &m.min_shared_points);
  fields.Field("mapper.search_radius_px", &m.search_radius_px);
  fields.Field("mapper.max_descriptor_bits", &m.max_descriptor_bits);
  fields.Field("mapper.fuse_duplicates", &m.fuse_duplicates);
  fields.Field("mapper.max_keyframes", &m.max_keyframes);
  fields.Field("mapper.max_fixed_keyframes", &m.max_fixed_keyframes);
  fields.Field("mapper.cull_keyframes", &m.cull_keyframes);
  fields.Field("mapper.abort_bundle_for_new_keyframe", &m.abort_bundle_for_new_keyframe);
  fields.Field("mapper.redundant_fraction", &m.redundant_fraction);
  fields.Field("mapper.bundle.robust_iterations", &m.bundle.robust_iterations);
  fields.Field("mapper.bundle.inlier_iterations", &m.bundle.inlier_iterations);
  fields.Field("mapper.bundle.chi2_mono", &m.bundle.chi2_mono);
  fields.Field("mapper.bundle.chi2_stereo", &m.bundle.chi2_stereo);
}

}  // namespace

Status ReadOdometryConfig(ConfigFile* config, const std::string& name, OdometryOptions* options) {
  ConfigFieldReader reader(*config);
  OdometryFields(reader, *options);
  // The tracker predicts octaves with the extractor's pyramid.
  options->tracker.tracker.scale_levels = options->frame.orb.num_levels;
  options->tracker.tracker.scale_factor = static_cast<float>(options->frame.orb.scale_factor);
  VLOC_RETURN_IF_ERROR(config->Finish());
  const Status valid = options->Validate();
  if (!valid.ok()) return Status(valid.code(), name + ": " + valid.message());
  return Status::Ok();
}

ConfigFieldWriter WriteOdometryOptions(const OdometryOptions& options) {
  ConfigFieldWriter writer;
  OdometryFields(writer, options);
  return writer;
}

Status LoadOdometryConfig(const std::string& path, OdometryOptions* options) {
  VLOC_ASSIGN_OR_RETURN(ConfigFile config, ConfigFile::Load(path));
  return ReadOdometryConfig(&config, path, options);
}

}  // namespace vloc::pipeline
