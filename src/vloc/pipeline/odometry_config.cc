#include "vloc/pipeline/odometry_config.h"

namespace vloc::pipeline {

Status ReadOdometryConfig(ConfigFile* config, const std::string& name, OdometryOptions* options) {
  ConfigSection top = config->Section("");
  top.Read("threaded", &options->threaded);
  top.Read("handoff_frames", &options->handoff_frames);

  ConfigSection frame = config->Section("frame");
  tracking::FrameBuilderOptions& f = options->frame;
  frame.Read("num_features", &f.orb.num_features);
  frame.Read("right_num_features", &f.right_num_features);
  frame.Read("scale_factor", &f.orb.scale_factor);
  frame.Read("num_levels", &f.orb.num_levels);
  frame.Read("ini_fast_threshold", &f.orb.ini_fast_threshold);
  frame.Read("min_fast_threshold", &f.orb.min_fast_threshold);
  frame.Read("rgbd_virtual_baseline_m", &f.rgbd_virtual_baseline_m);
  frame.Read("close_depth_baselines", &f.close_depth_baselines);
  frame.Read("min_depth_m", &f.min_depth_m);
  frame.Read("max_depth_m", &f.max_depth_m);
  frame.Read("rolling_shutter_readout_ms", &f.rolling_shutter_readout_ms);
  frame.Read("stereo_max_hamming_bits", &f.stereo.max_hamming_bits);
  frame.Read("stereo_ratio", &f.stereo.ratio);
  frame.Read("stereo_mutual", &f.stereo.mutual);
  frame.Read("stereo_min_zncc", &f.stereo.min_zncc);
  frame.Read("parallel_stereo_extraction", &f.parallel_stereo_extraction);

  ConfigSection tracker = config->Section("tracker");
  tracking::OdometryTrackerOptions& o = options->tracker;
  tracking::FrameTrackerOptions& t = o.tracker;
  tracker.Read("last_frame_radius_px", &t.last_frame_radius_px);
  tracker.Read("local_map_radius_px", &t.local_map_radius_px);
  tracker.Read("wide_radius_px", &t.wide_radius_px);
  tracker.Read("wide_ratio", &t.wide_ratio);
  tracker.Read("max_descriptor_bits", &t.max_descriptor_bits);
  tracker.Read("local_map_ratio", &t.local_map_ratio);
  tracker.Read("min_view_cos", &t.min_view_cos);
  tracker.Read("min_last_frame_matches", &t.min_last_frame_matches);
  tracker.Read("last_frame_min_candidates", &t.last_frame_min_candidates);
  tracker.Read("min_map_inliers_alone", &t.min_map_inliers_alone);
  tracker.Read("min_inliers", &t.min_inliers);
  tracker.Read("intermediate_rounds", &t.intermediate_rounds);
  tracker.Read("angular_velocity_sigma_rad_s", &t.angular_velocity_sigma_rad_s);
  tracker.Read("min_depth_keypoints_for_map", &o.min_depth_keypoints_for_map);
  tracker.Read("min_new_points", &o.min_new_points);
  tracker.Read("recover_in_local_map", &o.recover_in_local_map);
  tracker.Read("recovery_radius_factor", &o.recovery_radius_factor);
  tracker.Read("max_extrapolated_frames", &o.max_extrapolated_frames);
  ConfigSection refinement = tracker.Section("refinement");
  refinement.Read("num_rounds", &t.refinement.num_rounds);
  refinement.Read("iterations_per_round", &t.refinement.iterations_per_round);
  refinement.Read("chi2_mono", &t.refinement.chi2_mono);
  refinement.Read("chi2_stereo", &t.refinement.chi2_stereo);
  refinement.Read("function_tolerance", &t.refinement.function_tolerance);
  // The tracker predicts octaves with the extractor's pyramid.
  t.scale_levels = f.orb.num_levels;
  t.scale_factor = static_cast<float>(f.orb.scale_factor);

  ConfigSection keyframes = config->Section("keyframes");
  tracking::KeyframeDecisionOptions& k = o.keyframes;
  keyframes.Read("max_frames", &k.max_frames);
  keyframes.Read("min_frames", &k.min_frames);
  keyframes.Read("ref_ratio", &k.ref_ratio);
  keyframes.Read("min_tracked", &k.min_tracked);
  keyframes.Read("close_tracked_max", &k.close_tracked_max);
  keyframes.Read("close_untracked_min", &k.close_untracked_min);
  keyframes.Read("max_queue", &k.max_queue);

  ConfigSection mapper = config->Section("mapper");
  tracking::LocalMapperOptions& m = options->mapper;
  mapper.Read("min_new_points", &m.min_new_points);
  mapper.Read("covisible_keyframes", &m.covisible_keyframes);
  mapper.Read("min_shared_points", &m.min_shared_points);
  mapper.Read("search_radius_px", &m.search_radius_px);
  mapper.Read("max_descriptor_bits", &m.max_descriptor_bits);
  mapper.Read("fuse_duplicates", &m.fuse_duplicates);
  mapper.Read("max_keyframes", &m.max_keyframes);
  mapper.Read("max_fixed_keyframes", &m.max_fixed_keyframes);
  mapper.Read("cull_keyframes", &m.cull_keyframes);
  mapper.Read("abort_bundle_for_new_keyframe", &m.abort_bundle_for_new_keyframe);
  mapper.Read("redundant_fraction", &m.redundant_fraction);
  ConfigSection bundle = mapper.Section("bundle");
  bundle.Read("robust_iterations", &m.bundle.robust_iterations);
  bundle.Read("inlier_iterations", &m.bundle.inlier_iterations);
  bundle.Read("chi2_mono", &m.bundle.chi2_mono);
  bundle.Read("chi2_stereo", &m.bundle.chi2_stereo);

  VLOC_RETURN_IF_ERROR(config->Finish());
  const Status valid = options->Validate();
  if (!valid.ok()) return Status(valid.code(), name + ": " + valid.message());
  return Status::Ok();
}

Status LoadOdometryConfig(const std::string& path, OdometryOptions* options) {
  VLOC_ASSIGN_OR_RETURN(ConfigFile config, ConfigFile::Load(path));
  return ReadOdometryConfig(&config, path, options);
}

}  // namespace vloc::pipeline
