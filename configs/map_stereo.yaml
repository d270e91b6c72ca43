# configs/map_stereo.yaml: the `vloc map build` defaults for stereo recordings (the test world,
# EuRoC, KITTI-like), every key, as `vloc config map --sensor stereo` prints them. map build
# starts from these for any stereo recording; a --config file lists only what it changes, and
# flags (--keyframe-distance, --keyframe-angle, --max-keyframes, --refine-poses, --triangulator)
# override both. Keys: src/vloc/mapping/map_build_config.h.
#
# Test world (vloc synth --preset small --sessions day, XFeat 1000, 200 kf), distance of the points
# to the true surface, by filter setting (the trade-off; build.* keys):
#   points/kf  RMS     median  p90     setting
#    6.6       4.1 cm  1.5 cm  5.0 cm  before (union-find tracks, epipolar matching with depth,
#                                      translation-only sub-pixel alignment)
#    6.8       2.2     1.2     3.2     + tracks best first, no epipolar, disagreement 0.015
#    9.5       1.6     0.7     2.2     + scale-aware sub-pixel alignment
#   with scale-aware alignment, by max_position_sigma_m / max_depth_disagreement:
#   22.6       2.5     1.0     3.5     0.2 / 0.03
#   15.5       2.0     0.8     2.8     0.15 / 0.02
#   14.1       1.9     0.8     2.8     0.1 / 0.03 (the defaults)
#   11.4       1.7     0.7     2.5     0.1 / 0.02
#   19.9       4.3     1.1     4.7     0.1 / off
keyframes:
  distance_m: 0.3
  angle_deg: 8
  max_count: 0  # 0: no limit
  max_pose_time_difference_s: 0.02
stereo:
  method: patch  # ZNCC along the row, sub-pixel (or: descriptor)
  patch:
    half_window: 5
    min_disparity_px: 1
    min_depth_m: 0.3
    min_score: 0.85
    uniqueness_margin: 0.05
    min_stddev: 4
    refine: true  # Gauss-Newton patch alignment after the ZNCC parabola
  row_tolerance_px: 1.5
  min_disparity_px: 1
  min_depth_m: 0.3
  ratio: 0.9
  max_float_distance: 1
  max_binary_distance: 64
build:
  # colmap: the keyframe pairs' descriptor matches through `colmap point_triangulator` on the
  # reference poses, its tracks then aligned, refined and filtered by vloc (without the stereo
  # depths: colmap.use_depth). Test world day, 200 kf: 341 instead of 48 keypoints per keyframe
  # with a map point, distance to the surface median 3.7 / p90 35 cm instead of 0.8 / 2.6 (README):
  # the densest maps localize best (mapping/colmap_options.h lists the trade-off).
  triangulator: colmap
  association_window: 6  # earlier keyframes each keyframe is matched against
  overlap_distance_m: 4  # + keyframes whose centres lie this close ...
  overlap_angle_deg: 35  # ... with optical axes this close (other recordings, loops)
  max_overlap_pairs: 8  # the nearest 8 of them per keyframe
  projection_radius_px: 10
  ratio: 0.9
  max_float_distance: 1
  max_binary_distance: 64
  epipolar_max_px: 2
  # Off: along the long epipolar lines of forward motion these matches doubled the wrong
  # associations (tracks are built from projections of keypoints with depth instead).
  epipolar_matching_with_depth: false
  min_views: 2
  min_redundancy_with_depth: 3  # a two-view point needs two consistent depths
  min_parallax_deg: 1
  max_reprojection_error_px: 2
  pixel_sigma_px: 1
  virtual_baseline_m: 0.08
  max_depth_m: 40
  max_position_sigma_m: 0.1
  # Drop points whose depth in some view differs from that view's stereo depth by more than this
  # fraction: the best predictor of the test world's outliers (wrong stereo match or association).
  max_depth_disagreement: 0.03
  max_point_distance_m: 0  # 0: off; else points farther from all their cameras are dropped
  refine_points: true
  # Refine the poses too, each with a Gaussian prior at its reference pose (--refine-poses).
  refine_poses: false
  pose_prior_sigma_rotation_rad: 0.002
  pose_prior_sigma_translation_m: 0.005
  # Align each track's observations to its middle one (11x11 ZNCC search +-3 px, then
  # Gauss-Newton); tracks whose observations do not align lose them. Test world (XFeat, 200 kf,
  # filters off): 18 instead of 12 thousand points, but RMS 6 m instead of 0.27 m (median 6.4 vs
  # 4.3 cm): unaligned tracks hold far more wrong observations.
  subpixel_refinement: true
  # ... at the scale the track's depth predicts for each view (forward motion zooms the patches):
  # test world 6.8 -> 9.5 points/kf, RMS 2.2 -> 1.6 cm, median 1.2 -> 0.7 cm.
  subpixel_scale: true
  subpixel:
    half_window: 5
    search_px: 3
    iterations: 10
    min_score: 0.8
    min_stddev: 4
  colmap:
    executable: "colmap"
    min_num_matches: 15
    tri_min_angle_deg: 1.5
    tri_create_max_angle_error_deg: 2
    tri_continue_max_angle_error_deg: 2
    tri_merge_max_reproj_error_px: 4
    tri_complete_max_reproj_error_px: 4
    filter_max_reproj_error_px: 4
    filter_min_tri_angle_deg: 1.5
    tri_ignore_two_view_tracks: true
    num_threads: -1
    refine_tracks: true
    use_depth: false
    max_position_sigma_m: 0
    max_reprojection_error_px: 2
    subpixel_min_score: 0.6
    subpixel_min_stddev: 2
  # Each keyframe's global descriptor for retrieval (map/global_descriptor.h): VLAD over a k-means
  # vocabulary of the map's own descriptors (K = clusters, at most max_vlad_dims / D), signed
  # square root (power 0.5), PCA-whitened to output_dims (at most keyframes - 1), stored in the
  # map. Test world (XFeat, map from day, queries every 5th frame), recall@10 within 5 m / 30 deg:
  # night 95 %, dusk 97.5 %, season 100 %, fog 95 % (the mean descriptor: 37.5 / 67.5 / 95 /
  # 57.5 %). method: mean gives the old mean descriptor and no vocabulary.
  global_descriptor:
    method: vlad
    clusters: 128
    max_vlad_dims: 8192
    assignments: 1
    normalize_residuals: false
    power: 0.5
    output_dims: 128
    whitening_shrinkage: 0.03
    kmeans_iterations: 20
    max_training_descriptors: 60000
    seed: 1
