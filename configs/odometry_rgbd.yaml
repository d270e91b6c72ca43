# vloc odometry --config configs/odometry_rgbd.yaml: the RGB-D defaults written out (ORB-SLAM2's
# TUM settings: 1000 features, virtual baseline 8 cm so that bf = 40 at fx = 517). Every key is
# optional; a file lists only what it changes. Keys: src/vloc/pipeline/odometry_config.h.
threaded: true
# 0: tracking takes the mapper's newest snapshot and never waits. N > 0: a keyframe's mapping
# result reaches tracking exactly N frames after it (waiting there if the mapper is late), so
# threaded runs are reproducible and equal to --single-thread runs with the same N.
handoff_frames: 0
frame:
  num_features: 1000
  rgbd_virtual_baseline_m: 0.08
  close_depth_baselines: 40
  min_depth_m: 0.1
  max_depth_m: 10.0
  # < 0: the sequence's rolling-shutter readout (TUM fr1 Kinect: 20 ms; others 0 = global
  # shutter). Keypoints are moved to the principal-point row's time with the tracked rotation.
  rolling_shutter_readout_ms: -1
tracker:
  last_frame_radius_px: 15
  local_map_radius_px: 16
  min_inliers: 30
  min_new_points: 100
  min_map_inliers_alone: 50     # final pose from map points alone when they give this many
  angular_velocity_sigma_rad_s: 0.2  # rolling shutter: the rate estimate's prior around the prediction
  max_extrapolated_frames: 15   # lost frames carry the last velocity on this long, then hold
  refinement: {num_rounds: 4, iterations_per_round: 10, function_tolerance: 1.0e-5}
keyframes:
  max_frames: 30
  max_queue: 3
mapper:
  covisible_keyframes: 10
  max_fixed_keyframes: 10
  fuse_duplicates: true
  cull_keyframes: true
  redundant_fraction: 0.9
  bundle: {robust_iterations: 5, inlier_iterations: 10}
