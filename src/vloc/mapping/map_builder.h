#pragma once

// Map building from posed keyframes (paper Sec. III-A, "Mapping"): features of every keyframe,
// optionally with a metric depth per keypoint (stereo matching or a depth image), are associated
// across keyframes, triangulated over all their views, refined with the poses fixed and filtered.
//
// Two triangulation back-ends share step 4 (options.triangulator):
//   - kBuiltin, steps 1-3 below (builtin_triangulator.h);
//   - kColmap: vloc's features and descriptor matches of the same keyframe pairs go through
//     `colmap point_triangulator` on the given poses (colmap_triangulator.h); its tracks then go
//     through steps 1b-3 without step 1 (by default without the depths).
// Keyframe pairs (keyframe_pairs.h): each keyframe with the `association_window` keyframes before
// it in its recording, plus pairs whose poses overlap (overlap_distance_m, overlap_angle_deg).
//
// Algorithm (BuildMap, kBuiltin):
//   1. Association, for every keyframe pair (j before i):
//      - keypoints of the earlier keyframe j with a depth are lifted to 3D, projected into i and
//        matched there by descriptor within `projection_radius_px` (projection_matcher.h);
//      - descriptors are matched mutually with a ratio test and kept when the pair satisfies the
//        epipolar constraint of the known poses (distance to the epipolar line below
//        `epipolar_max_px`): for monocular image sets the only association, with depth (unless
//        `epipolar_matching_with_depth` is off) the one of the keypoints without a depth.
//      All candidate matches are merged into tracks best first (lowest descriptor distance);
//      a merge that would put two keypoints of one keyframe into a track is refused. (The
//      earlier union-find over all matches, which then dropped every keypoint of a conflicting
//      track, lost 58 % of the test world's keypoints to chained matches.)
//   1b. With `subpixel_refinement` and keyframe images: every observation of a track is aligned
//      to the track's reference observation (the middle one in keyframe order, so the views
//      differ least from it) by patch correlation (subpixel_refine.h); observations that do not
//      align are dropped from the track, and so are all but the reference when the reference
//      patch has no texture (kept unrefined, such tracks made the test world's map worse: RMS
//      6.2 instead of 4.0 cm). XFeat keypoints are whole pixels that jitter 1-2 px
//      between views; aligned, every observation sees the reference's surface point. With
//      `subpixel_scale` the reference patch is resampled at the scale the track's first depth
//      predicts for each view (depth in the reference / depth in the view): forward motion zooms
//      patches by ~17 % per half metre at 3 m, and translation-only alignment then rejected or
//      misplaced them (test world: 6.8 -> 9.5 points/kf, RMS 2.2 -> 1.6 cm). The map's keyframes
//      keep the refined keypoint positions.
//   2. Every track seen by >= `min_views` keyframes is triangulated (geometry/triangulation.h,
//      linear over all views, with parallax and ray-error checks), then refined with every pose
//      fixed (optim::SolveBundle, robust, paper eq. 4); observations with a depth enter as stereo
//      observations with a virtual baseline, so the depth measurement constrains the point too.
//      With `refine_poses` the poses are free in that refinement, each held near its given pose
//      by a Gaussian prior (pose_prior_sigma_*), and the map keeps the refined poses.
//   3. Points with fewer than `min_views` inlier views, (with a depth) fewer than
//      `min_redundancy_with_depth` redundant measurements, a reprojection RMS above
//      `max_reprojection_error_px`, a depth in some view that disagrees with a measured depth by
//      more than `max_depth_disagreement`, a position standard deviation above
//      `max_position_sigma_m`, a distance to the nearest observing camera above
//      `max_point_distance_m` or too little parallax (monocular points) are dropped.
//   4. Per point: the medoid descriptor of its observations, the unit mean direction from the
//      point to its cameras with the largest angle to it, the camera distance range. Per
//      keyframe: a global descriptor (vloc/map/global_descriptor.h).
//
// Frames: keyframe poses are cam_from_map (the map frame is the frame of the given poses).
// Keypoints are pixels of their keyframe's camera (any model: they are undistorted to its pinhole
// part for the geometry). Deterministic: no randomness, single-threaded.

#include <string>
#include <vector>

#include "vloc/camera/camera.h"
#include "vloc/features/types.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/map/global_descriptor.h"
#include "vloc/map/prior_map.h"
#include "vloc/mapping/colmap_options.h"
#include "vloc/mapping/subpixel_refine.h"
#include "vloc/util/status.h"

namespace vloc {

struct MappingKeyframe {
  double timestamp_s = 0.0;
  std::string name;
  Rigid3d cam_from_map;
  uint32_t camera = 0;  // index into the cameras given to BuildMap
  // Which recording the keyframe comes from (several recordings of one place in one map):
  // the association window stays within a recording; overlap pairs cross them.
  int recording = 0;
  FeatureSet features;
  // Empty, or one metric depth (along the camera z axis) per keypoint; <= 0 where unknown.
  std::vector<float> depth_m;
  // Empty, or the 8-bit image (1 or 3 channels) the keypoints were detected in: needed for
  // sub-pixel refinement, which skips observations of keyframes without one.
  cv::Mat image;
};

// Which engine turns the keyframes' matches into points.
enum class MapTriangulator {
  kBuiltin,  // vloc's own: association, sub-pixel alignment, triangulation, refinement, filters
  kColmap,   // `colmap point_triangulator` on vloc's features and matches (colmap_triangulator.h)
};

struct MapBuildOptions {
  // COLMAP by default: on the test world it gives 4 times the keypoints with a map point of the
  // built-in back-end (186 instead of 48 of 1000 per keyframe; distance to the surface median
  // 1.8 instead of 0.8 cm, p90 9.3 instead of 2.6 cm). Needs the `colmap` program (Debian package colmap). With good
  // depth images (TUM fr1_rpy) kBuiltin wins (105 against 97), so configs/map_rgbd.yaml keeps it.
  MapTriangulator triangulator = MapTriangulator::kColmap;
  int association_window = 6;        // earlier keyframes each keyframe is matched against
  // Pairs beyond the window: keyframes whose centres lie within overlap_distance_m and whose
  // optical axes differ by at most overlap_angle_deg (keyframe_pairs.h); 0 m: none.
  double overlap_distance_m = 4.0;
  double overlap_angle_deg = 35.0;
  int max_overlap_pairs = 8;  // overlap partners per keyframe, the nearest (0: all)
  double projection_radius_px = 10;  // search radius around a lifted keypoint's projection
  float ratio = 0.9F;                // descriptor ratio test (projection and mono matching)
  float max_float_distance = 1.0F;   // L2 between L2-normalised learned descriptors
  float max_binary_distance = 64;    // Hamming bits for ORB
  double epipolar_max_px = 2.0;      // monocular matches: distance to the epipolar line
  // Keyframes with depth are matched along epipolar lines too (not only by projection of the
  // keypoints that have a depth), so keypoints without a depth also get tracks.
  // Off by default: on the test world those matches (along long epipolar lines of forward
  // motion) added 30 % more points but doubled the wrong associations (RMS to the surface
  // 2.3 -> 3.3 cm at the default filters).
  bool epipolar_matching_with_depth = false;
  int min_views = 2;                 // keyframes a point must be seen from
  // Points with a depth measurement need this many measurements beyond the 3 a point needs
  // (inlier residual rows, 2 per view and 3 with a depth, minus 3). Two views with one depth give
  // 2, which a wrong depth plus a wrong match near its epipolar line can satisfy; 3 asks such
  // points for two consistent depths or a third view. Points without depth: min_views only.
  int min_redundancy_with_depth = 3;
  double min_parallax_deg = 1.0;     // monocular points (without depth) need this parallax
  double max_reprojection_error_px = 2.0;  // RMS over a point's views after refinement
  double pixel_sigma_px = 1.0;
  double virtual_baseline_m = 0.08;  // depth observations as stereo ones: u_r = u - fx * b / z
  double max_depth_m = 40.0;         // depths beyond this are ignored (unreliable)
  // Points whose position standard deviation (largest axis of the covariance under
  // pixel_sigma_px, poses exact) exceeds this are dropped; 0 keeps all.
  double max_position_sigma_m = 0.1;
  // Points whose refined depth in a camera differs from that camera's measured depth by more
  // than this fraction are dropped (a wrong stereo match or a wrong association); 0 keeps all.
  double max_depth_disagreement = 0.03;
  // Points farther than this from every camera that sees them are dropped; 0 keeps all. At long
  // range a short stereo baseline and forward motion give poorly constrained depths (off by
  // default: a property of the scene, not of the sensor; max_position_sigma_m covers most of it).
  double max_point_distance_m = 0.0;
  bool refine_points = true;
  // Refine the keyframe poses too, each with a 6-DOF Gaussian prior at its given pose (the
  // reference poses; optim::BundlePosePrior). The map keeps the refined poses.
  bool refine_poses = false;
  double pose_prior_sigma_rotation_rad = 0.002;
  double pose_prior_sigma_translation_m = 0.005;
  // Step 1b (sub-pixel alignment of track observations to a reference, needs images).
  bool subpixel_refinement = true;
  // Align at the scale the point's depth predicts for each view (from the track's first depth).
  bool subpixel_scale = true;
  SubpixelOptions subpixel;
  // Each keyframe's descriptor for retrieval, with a vocabulary trained on the map's keyframes.
  GlobalDescriptorOptions global_descriptor;
  ColmapTriangulatorOptions colmap;  // MapTriangulator::kColmap
  Status Validate() const;
};

struct MapBuildStats {
  int keyframes = 0;
  long long tracks = 0;             // associated tracks before triangulation (after step 1b)
  long long triangulated = 0;       // passed triangulation checks
  long long points = 0;             // kept after refinement and filtering
  long long observations = 0;
  long long subpixel_aligned = 0;   // observations moved to their reference (step 1b)
  long long subpixel_rejected = 0;  // observations dropped because they did not align
  long long keypoints = 0;
  long long keypoints_with_depth = 0;
  long long projection_matches = 0;  // pairs associated by projecting a keypoint with depth
  long long epipolar_matches = 0;    // pairs associated by descriptor + epipolar constraint
  long long conflicting_matches = 0;  // not merged: the tracks shared a keyframe
  // Triangulated points dropped by each filter of step 3 (the first that fails).
  long long dropped_views = 0;
  long long dropped_reprojection = 0;
  long long dropped_redundancy = 0;
  long long dropped_sigma = 0;
  long long dropped_depth_disagreement = 0;
  long long dropped_distance = 0;
  long long dropped_parallax = 0;
  long long pairs = 0;               // keyframe pairs matched
  double association_ms = 0.0;
  double subpixel_ms = 0.0;
  double triangulation_ms = 0.0;
  double refinement_ms = 0.0;
};

// Keyframe k was taken by cameras[keyframes[k].camera] (the map keeps the cameras in that
// order); features must have one descriptor type and width and be named by one model.
// Failure: kInvalidArgument for bad options, no or an invalid camera, a camera index out of
// range, no keyframes, inconsistent features or a depth vector of the wrong length.
Result<PriorMap> BuildMap(const std::vector<Camera>& cameras,
                          const std::vector<MappingKeyframe>& keyframes,
                          const MapBuildOptions& options = {}, MapBuildStats* stats = nullptr);
// All keyframes taken by one camera (their `camera` index must be 0).
Result<PriorMap> BuildMap(const Camera& camera, const std::vector<MappingKeyframe>& keyframes,
                          const MapBuildOptions& options = {}, MapBuildStats* stats = nullptr);

}  // namespace vloc
