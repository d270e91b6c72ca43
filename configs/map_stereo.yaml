# vloc map build --config configs/map_stereo.yaml: the defaults for stereo recordings (the test
# world, EuRoC, KITTI-like) written out, except max_point_distance_m (off by default; 5 m suits
# indoor-scale scenes like the test world). Every key is optional; a file lists only what it
# changes; flags (--keyframe-distance, --keyframe-angle, --max-keyframes, --refine-poses) override
# it. Keys: src/vloc/mapping/map_build_config.h.
#
# Test world (vloc synth --preset small --sessions day, XFeat 1000, 200 kf), distance of the points
# to the true surface, by filter setting (the trade-off; build.* keys):
#   points/kf  RMS     median  p90     setting
#    6.6       4.1 cm  1.5 cm  5.0 cm  before: union-find tracks, epipolar matching with depth on
#   18.5       3.7     1.6     5.8     max_position_sigma_m 0.2, max_depth_disagreement 0.03
#   11.2       3.0     1.5     4.8     max_position_sigma_m 0.1, max_depth_disagreement 0.03
#    8.6       2.6     1.3     3.9     max_position_sigma_m 0.1, max_depth_disagreement 0.02
#    6.8       2.2     1.2     3.2     the defaults (max_depth_disagreement 0.015)
#    5.5       1.8     1.1     2.4     the defaults and max_point_distance_m 5 (this file)
#    4.2       2.1     1.0     2.4     max_depth_disagreement 0.01
keyframes:
  distance_m: 0.3
  angle_deg: 8
  max_count: 0                  # 0: no limit
  max_pose_time_difference_s: 0.02
stereo:
  method: patch                 # ZNCC along the row, sub-pixel (or: descriptor)
  patch: {half_window: 5, min_score: 0.85, uniqueness_margin: 0.05, min_stddev: 4, min_depth_m: 0.3,
          refine: true}          # Gauss-Newton patch alignment after the ZNCC parabola
build:
  association_window: 6         # earlier keyframes each keyframe is matched against
  projection_radius_px: 10
  ratio: 0.9
  epipolar_max_px: 2
  # Off: along the long epipolar lines of forward motion these matches doubled the wrong
  # associations (tracks are built from projections of keypoints with depth instead).
  epipolar_matching_with_depth: false
  min_views: 2
  min_redundancy_with_depth: 3  # a two-view point needs two consistent depths
  max_reprojection_error_px: 2
  pixel_sigma_px: 1
  max_position_sigma_m: 0.1     # 0.2: 2.7x the points at 3.7 cm RMS (with disagreement 0.03)
  # Drop points whose depth in some view differs from that view's stereo depth by more than this
  # fraction: the best predictor of the test world's outliers (wrong stereo match or association).
  max_depth_disagreement: 0.015
  max_point_distance_m: 5       # 0: off (the default)
  # Refine the poses too, each with a Gaussian prior at its reference pose (--refine-poses).
  refine_poses: false
  pose_prior_sigma_rotation_rad: 0.002
  pose_prior_sigma_translation_m: 0.005
  max_depth_m: 40
  # Align each track's observations to its middle one (11x11 ZNCC search +-3 px, then
  # Gauss-Newton); tracks whose observations do not align lose them. Test world (XFeat, 200 kf,
  # filters off): 18 instead of 12 thousand points, but RMS 6 m instead of 0.27 m (median 6.4 vs
  # 4.3 cm): unaligned tracks hold far more wrong observations.
  subpixel_refinement: true
  subpixel: {half_window: 5, search_px: 3, iterations: 10, min_score: 0.8, min_stddev: 4}
