# configs/odometry_rgbd.yaml: the `vloc odometry` defaults for RGB-D recordings (ORB-SLAM2's TUM
# settings: 1000 features, virtual baseline 8 cm so that bf = 40 at fx = 517), every key, as
# `vloc config odometry --sensor rgbd` prints them. A --config file lists only what it changes.
# Keys: src/vloc/pipeline/odometry_config.h.
threaded: true
# 0: tracking takes the mapper's newest snapshot and never waits. N > 0: a keyframe's mapping
# result reaches tracking exactly N frames after it (waiting there if the mapper is late), so
# threaded runs are reproducible and equal to --single-thread runs with the same N.
handoff_frames: 0
frame:
  num_features: 1000
  right_num_features: 0
  scale_factor: 1.2
  num_levels: 8
  ini_fast_threshold: 20
  min_fast_threshold: 7
  rgbd_virtual_baseline_m: 0.08
  close_depth_baselines: 40
  min_depth_m: 0.1
  max_depth_m: 10
  # < 0: the sequence's rolling-shutter readout (TUM fr1 Kinect: 20 ms; others 0 = global
  # shutter). Keypoints are moved to the principal-point row's time with the tracked rotation.
  rolling_shutter_readout_ms: -1
  stereo_max_hamming_bits: 80
  stereo_ratio: 0.9
  stereo_mutual: true
  stereo_min_zncc: 0.7
  parallel_stereo_extraction: true
tracker:
  last_frame_radius_px: 15
  local_map_radius_px: 16
  wide_radius_px: 80
  wide_ratio: 0.75
  max_descriptor_bits: 100
  local_map_ratio: 0.8
  min_view_cos: 0.5
  min_last_frame_matches: 20
  last_frame_min_candidates: 100000
  min_map_inliers_alone: 50  # final pose from map points alone when they give this many
  min_inliers: 30
  intermediate_rounds: 4
  angular_velocity_sigma_rad_s: 0.2  # rolling shutter: the rate estimate's prior around the prediction
  min_depth_keypoints_for_map: 100
  min_new_points: 100
  recover_in_local_map: true
  recovery_radius_factor: 3
  max_extrapolated_frames: 15  # lost frames carry the last velocity on this long, then hold
  refinement:
    num_rounds: 4
    iterations_per_round: 10
    chi2_mono: 5.991
    chi2_stereo: 7.815
    function_tolerance: 0.00001
keyframes:
  max_frames: 30
  min_frames: 0
  ref_ratio: 0.75
  min_tracked: 15
  close_tracked_max: 100
  close_untracked_min: 70
  max_queue: 3
mapper:
  min_new_points: 100
  covisible_keyframes: 10
  min_shared_points: 15
  search_radius_px: 3
  max_descriptor_bits: 50
  fuse_duplicates: true
  max_keyframes: 200
  max_fixed_keyframes: 10
  cull_keyframes: true
  abort_bundle_for_new_keyframe: false
  redundant_fraction: 0.9
  bundle:
    robust_iterations: 5
    inlier_iterations: 10
    chi2_mono: 5.991
    chi2_stereo: 7.815
