# configs/map_rgbd.yaml: the `vloc map build` defaults for RGB-D recordings (TUM RGB-D), every
# key, as `vloc config map --sensor rgbd` prints them. map build starts from these for any RGB-D
# recording; a --config file lists only what it changes, and flags override both. Depths come
# from the depth image at each keypoint and enter the refinement as stereo observations with a
# virtual baseline. Looser pixel thresholds than the stereo defaults: TUM's ground truth is
# 100 Hz motion capture, the camera has a rolling shutter and fr1 moves fast, so exact poses
# reproject keypoints 2-3 px off (on fr1_rpy before the track building was fixed: 17.6 points
# per keyframe with these, 6.6 with the stereo defaults; now 34.2 with these).
# Keys: src/vloc/mapping/map_build_config.h.
keyframes:
  distance_m: 0.3
  angle_deg: 8
  max_count: 0
  max_pose_time_difference_s: 0.02
stereo:
  method: patch
  patch:
    half_window: 5
    min_disparity_px: 1
    min_depth_m: 0.3
    min_score: 0.85
    uniqueness_margin: 0.05
    min_stddev: 4
    refine: true
  row_tolerance_px: 1.5
  min_disparity_px: 1
  min_depth_m: 0.3
  ratio: 0.9
  max_float_distance: 1
  max_binary_distance: 64
build:
  # fr1_rpy, 148 kf (keypoints per keyframe with a map point; median |depth image - point depth|
  # in keyframes that do not observe the point): builtin 105.2, 1.66 cm (with the overlap pairs
  # of the stereo default, 4 m: 48.3, 1.53 cm: a camera turning on the spot pairs every keyframe
  # and the extra matches conflict); colmap with the depth images and 3 px, overlap 4 m: 97.8,
  # 1.75 cm (sigma 0.2 m: 96.6, 1.73 cm; without overlap pairs 75.2); colmap without depths: 67.3, 6.1 cm (rolling shutter).
  # With good depth images the built-in association by projection wins.
  triangulator: builtin
  association_window: 6
  overlap_distance_m: 0  # only with several recordings (then e.g. 4)
  overlap_angle_deg: 35
  max_overlap_pairs: 8
  projection_radius_px: 20
  ratio: 0.9
  max_float_distance: 1
  max_binary_distance: 64
  epipolar_max_px: 4
  epipolar_matching_with_depth: true  # on fr1_rpy (no forward motion) they add good points
  min_views: 2
  min_redundancy_with_depth: 3
  min_parallax_deg: 1
  max_reprojection_error_px: 4
  pixel_sigma_px: 2
  virtual_baseline_m: 0.08
  max_depth_m: 40
  max_position_sigma_m: 0.1
  # fr1_rpy with refine_poses (points/kf, median |depth image - point depth| in keyframes that
  # do not observe the point, within 5 cm): 0 (off): 45.6, 2.5 cm, 69 %; 0.03: 30.6, 1.8 cm,
  # 78 % (the default); 0.015: 19.5, 1.5 cm, 78 %. Kinect depth noise is ~1-3 %.
  max_depth_disagreement: 0.03
  max_point_distance_m: 0
  refine_points: true
  # On here: the mocap poses are ~mm, but rolling shutter and 30 Hz frames against 100 Hz poses
  # leave 2-3 px; refined poses (priors at the reference poses) give, at no disagreement filter,
  # 45.6 instead of 40.4 points/kf with 30 instead of 23 thousand observations, and the median
  # depth error above goes 3.05 -> 2.54 cm (5 mm / 0.1 deg priors; 10 mm / 0.3 deg: the same);
  # with this file as it is: 30.6 -> 34.2 points/kf, 2.17 -> 1.66 cm, within 5 cm 73 -> 79 %.
  refine_poses: true
  pose_prior_sigma_rotation_rad: 0.002
  pose_prior_sigma_translation_m: 0.005
  # On again since the alignment is scale-aware (it was off: translation-only it kept 12.4 instead
  # of 17.6 points/kf): fr1_rpy 30.6 -> 34.2 points/kf, median depth-image error 1.76 -> 1.66 cm.
  subpixel_refinement: true
  subpixel_scale: true
  subpixel:
    half_window: 5
    search_px: 3
    iterations: 10
    min_score: 0.8
    min_stddev: 4
  colmap:  # for --triangulator colmap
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
    use_depth: true
    max_position_sigma_m: 0
    max_reprojection_error_px: 3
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
