# configs/odometry_stereo.yaml: the `vloc odometry` defaults for stereo recordings (ORB-SLAM2's
# stereo settings; EuRoC, KITTI-like and the test world), every key, as
# `vloc config odometry --sensor stereo` prints them. A --config file lists only what it changes.
# Keys: src/vloc/pipeline/odometry_config.h.
threaded: true
# 0: tracking takes the mapper's newest snapshot and never waits. N > 0: a keyframe's mapping
# result reaches tracking exactly N frames after it (waiting there if the mapper is late), so
# threaded runs are reproducible and equal to --single-thread runs with the same N.
handoff_frames: 0
frame:
  num_features: 1200
  right_num_features: 0
  scale_factor: 1.2
  num_levels: 8
  ini_fast_threshold: 20
  min_fast_threshold: 7
  rgbd_virtual_baseline_m: 0.08
  close_depth_baselines: 40  # "close" points: depth <= 40 baselines
  min_depth_m: 0.1
  max_depth_m: 10
  rolling_shutter_readout_ms: -1  # < 0: the sequence's (EuRoC, the test world: global shutter)
  stereo_max_hamming_bits: 80
  stereo_ratio: 0.9
  stereo_mutual: true
  stereo_min_zncc: 0.7
  parallel_stereo_extraction: true  # the right image's ORB on a second thread
tracker:
  last_frame_radius_px: 7  # octave-0 search radius around the constant-velocity prediction
  local_map_radius_px: 4
  wide_radius_px: 80
  wide_ratio: 0.75
  max_descriptor_bits: 100
  local_map_ratio: 0.8
  min_view_cos: 0.5
  min_last_frame_matches: 20
  last_frame_min_candidates: 100000
  min_map_inliers_alone: 150
  min_inliers: 30  # fewer after the local-map step: the frame is lost
  intermediate_rounds: 4
  angular_velocity_sigma_rad_s: 0.2
  min_depth_keypoints_for_map: 100
  min_new_points: 100  # new points per keyframe: all close ones, then the nearest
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
  max_queue: 3  # keyframe requests are declined while this many wait
mapper:
  min_new_points: 100
  covisible_keyframes: 10  # local BA window (free keyframes)
  min_shared_points: 15
  search_radius_px: 3
  max_descriptor_bits: 50
  fuse_duplicates: true  # merge two points found on one keypoint (ORB-SLAM's Fuse)
  max_keyframes: 200
  max_fixed_keyframes: 10  # fixed keyframes of the local BA: those sharing most points
  cull_keyframes: true
  abort_bundle_for_new_keyframe: false
  redundant_fraction: 0.9
  bundle:
    robust_iterations: 5
    inlier_iterations: 10
    chi2_mono: 5.991
    chi2_stereo: 7.815
