# vloc odometry --config configs/odometry_stereo.yaml: the stereo defaults written out (ORB-SLAM2's
# stereo settings; EuRoC, KITTI-like and the test world). Every key is optional; a file lists only
# what it changes. Keys: src/vloc/pipeline/odometry_config.h.
threaded: true
# 0: tracking takes the mapper's newest snapshot and never waits. N > 0: a keyframe's mapping
# result reaches tracking exactly N frames after it (waiting there if the mapper is late), so
# threaded runs are reproducible and equal to --single-thread runs with the same N.
handoff_frames: 0
frame:
  num_features: 1200
  scale_factor: 1.2
  num_levels: 8
  close_depth_baselines: 40     # "close" points: depth <= 40 baselines
  parallel_stereo_extraction: true  # the right image's ORB on a second thread
  rolling_shutter_readout_ms: -1    # < 0: the sequence's (EuRoC, the test world: global shutter)
tracker:
  last_frame_radius_px: 7       # octave-0 search radius around the constant-velocity prediction
  local_map_radius_px: 4
  min_inliers: 30               # fewer after the local-map step: the frame is lost
  min_new_points: 100           # new points per keyframe: all close ones, then the nearest
  max_extrapolated_frames: 15   # lost frames carry the last velocity on this long, then hold
  refinement: {num_rounds: 4, iterations_per_round: 10, function_tolerance: 1.0e-5}
keyframes:
  max_frames: 30
  max_queue: 3                  # keyframe requests are declined while this many wait
mapper:
  covisible_keyframes: 10       # local BA window (free keyframes)
  max_fixed_keyframes: 10       # fixed keyframes of the local BA: those sharing most points
  fuse_duplicates: true         # merge two points found on one keypoint (ORB-SLAM's Fuse)
  cull_keyframes: true
  redundant_fraction: 0.9
  bundle: {robust_iterations: 5, inlier_iterations: 10}
