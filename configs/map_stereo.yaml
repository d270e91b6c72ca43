# vloc map build --config configs/map_stereo.yaml: the defaults for stereo recordings (the test
# world, EuRoC, KITTI-like) written out. Every key is optional; a file lists only what it changes;
# flags (--keyframe-distance, --keyframe-angle, --max-keyframes) override it. Keys:
# src/vloc/mapping/map_build_config.h.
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
  epipolar_matching_with_depth: true
  min_views: 2
  min_redundancy_with_depth: 3  # a two-view point needs two consistent depths
  max_reprojection_error_px: 2
  pixel_sigma_px: 1
  max_position_sigma_m: 0.1     # 0.05: ~3x fewer, more accurate points; 0: keep all
  max_depth_m: 40
  # Align each track's observations to its middle one (11x11 ZNCC search +-3 px, then
  # Gauss-Newton); tracks whose observations do not align lose them. Test world (XFeat, 200 kf):
  # RMS to surface 7.4 -> 4.0 cm, median 2.4 -> 1.4 cm, but 17 -> 6.6 points per keyframe.
  subpixel_refinement: true
  subpixel: {half_window: 5, search_px: 3, iterations: 10, min_score: 0.8, min_stddev: 4}
