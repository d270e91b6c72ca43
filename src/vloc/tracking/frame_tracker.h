#pragma once

// Pose of one frame in the odom frame from a predicted pose (ORB-SLAM2's TrackWithMotionModel and
// TrackLocalMap, split as stella_vslam's frame_tracker):
//   1. project the last frame's 3D points (its tracked points, and back-projected keypoints with
//      depth) with the prediction, match them by descriptor within an octave-scaled radius
//      (matching/projection_matcher.h), and optimise the pose (optim/pose_refinement.h, paper
//      eq. 1-2); with too few matches the radius is doubled once; with too few inliers the last
//      frame is matched again in a wide radius with a ratio test;
//   2. project the local map's points (a LocalMapSnapshot) that are in view, at a distance the
//      descriptor is valid for and at a viewing angle near their mean one, match the keypoints not
//      yet matched, and optimise the pose again on all matches.
// Observations are stereo (u, v, u_right) for keypoints with depth, mono otherwise, with
// sigma = the keypoint's octave scale.

#include <Eigen/Core>

#include <utility>
#include <vector>

#include "vloc/matching/projection_matcher.h"
#include "vloc/optim/pose_refinement.h"
#include "vloc/tracking/local_map.h"
#include "vloc/tracking/tracking_frame.h"

namespace vloc::tracking {

struct FrameTrackerOptions {
  float last_frame_radius_px = 15.0F;  // octave-0 radius (ORB-SLAM2: 15 RGB-D, 7 stereo)
  float local_map_radius_px = 6.0F;
  // When the last-frame step leaves fewer than min_inliers inliers: match the last frame again in
  // this radius with this ratio test (no usable prediction: first frame after a new map, jumps).
  float wide_radius_px = 80.0F;
  float wide_ratio = 0.75F;
  float max_descriptor_bits = 100.0F;  // ORB-SLAM's TH_HIGH
  float local_map_ratio = 0.8F;
  float min_view_cos = 0.5F;           // local map points seen within 60 degrees of their normal
  int min_last_frame_matches = 20;     // fewer: retry with twice the radius
  // The last frame's keypoints with depth beyond close_depth_m join the candidates until there
  // are this many (ORB-SLAM2: 100). Far stereo depths are noisy, but in deep scenes (the test
  // world's garage, where most keypoints are beyond 40 baselines) they carry the rotation.
  int last_frame_min_candidates = 100000;
  // When the local map points alone give at least this many inliers, the final optimisation
  // uses only them, not the last frame's temporary depth points (0: always all matches).
  int min_map_inliers_alone = 150;
  int min_inliers = 30;                // fewer after the local map step: tracking failed
  int scale_levels = 8;                // for the octave prediction of map points
  float scale_factor = 1.2F;
  optim::PoseRefinementOptions refinement;
  // Outlier-rejection rounds of the last-frame pose, which only guides the local-map search (the
  // final pose gets refinement.num_rounds).
  int intermediate_rounds = 4;
  // Rolling shutter (a camera with a readout): the pose optimisations also estimate the angular
  // velocity from the detected keypoint positions, held near frame.angular_velocity (the
  // constant-velocity prediction) with this standard deviation. On fr1_rpy 0.1-0.2 gave the
  // least ATE; 0.5-2 let the estimate follow the keypoint noise, 0.05 ties it to the prediction.
  double angular_velocity_sigma_rad_s = 0.2;
  Status Validate() const;
};

struct TrackStats {
  int last_frame_matches = 0;
  int local_map_matches = 0;
  int local_map_in_view = 0;  // local map points projected into the frame that passed the filters
  int num_inliers = 0;
  int map_inliers = 0;        // inliers that are local map points (frame->num_tracked)
  double pose_optimisation_ms = 0.0;
  bool used_wide_search = false;  // the wide ratio-tested last-frame search gave the pose
  bool success = false;
};

// The local map as tracking sees it: the mapper's latest snapshot, and the new points of the
// keyframes the tracker has handed over that the mapper has not published yet (ORB-SLAM creates
// them in the tracking thread, so that the frames right after a keyframe track them; with a
// mapper on another thread they would otherwise be invisible until its local BA is done). Either
// may be null; a point id is in at most one of them.
struct LocalMapView {
  const LocalMapSnapshot* snapshot = nullptr;
  const LocalMapSnapshot* pending = nullptr;

  bool empty() const;
  // The point with this id in the snapshot, then in the pending points; null when absent.
  const SnapshotPoint* Find(PointId id) const;
};

// The 3D points a frame hands to the next: the inliers of its final pose optimisation.
struct TrackedPoint {
  int keypoint = -1;
  Eigen::Vector3d point_in_odom;
};

class FrameTracker {
 public:
  FrameTracker(const FrameTrackerOptions& options, const TrackingCamera& camera);

  // Tracks `frame` from `cam_from_odom_prediction`. `last` is the previous tracked frame with its
  // `last_points`; `map` may be empty (no local map yet). On return frame->cam_from_odom is the
  // estimate (the prediction when it failed), frame->point_ids holds the inlier matches to local
  // map points, `tracked` the inliers for the next frame. `motion_known` false: the prediction is
  // only the last pose (no velocity yet), so the pose is first found by the wide search.
  TrackStats Track(TrackingFrame* frame, const TrackingFrame& last,
                   const std::vector<TrackedPoint>& last_points,
                   const Rigid3d& cam_from_odom_prediction, const LocalMapView& map,
                   std::vector<TrackedPoint>* tracked, bool motion_known = true) const;

  // Only the local-map step, from `cam_from_odom_prediction` with the radius multiplied by
  // `radius_factor` (recovery after a short loss).
  TrackStats TrackLocalMapOnly(TrackingFrame* frame, const Rigid3d& cam_from_odom_prediction,
                               const LocalMapView& map, float radius_factor,
                               std::vector<TrackedPoint>* tracked) const;

  // The points a frame passes on when it has no tracking result of its own (a new map): every
  // keypoint with depth, back-projected with frame.cam_from_odom.
  std::vector<TrackedPoint> BackProjectedPoints(const TrackingFrame& frame) const;

 private:
  struct Matches {
    std::vector<int> keypoint;  // keypoint of the current frame
    std::vector<Eigen::Vector3d> point_in_odom;
    std::vector<PointId> point_id;  // invalid for temporary (last-frame depth) points
  };
  int MatchLastFrame(const TrackingFrame& frame, const TrackingFrame& last,
                     const std::vector<TrackedPoint>& last_points, const Rigid3d& cam_from_odom,
                     const LocalMapView& map, float radius_px, float ratio,
                     Matches* matches) const;
  // Both sources of `map`; returns the matches added, *in_view the points that passed the filters.
  int MatchLocalMap(const TrackingFrame& frame, const Rigid3d& cam_from_odom,
                    const LocalMapView& map, float radius_px, Matches* matches,
                    int* in_view = nullptr) const;
  int MatchSnapshot(const TrackingFrame& frame, const Rigid3d& cam_from_odom,
                    const LocalMapSnapshot& snapshot, float radius_px, Matches* matches,
                    int* in_view) const;
  // `intermediate`: a pose that only guides the local-map search (intermediate_rounds rounds).
  optim::PoseRefinementResult Optimise(const TrackingFrame& frame, const Matches& matches,
                                       const Rigid3d& initial, double* elapsed_ms,
                                       bool intermediate = false) const;
  void Finish(const optim::PoseRefinementResult& result, const Matches& matches,
              TrackingFrame* frame, std::vector<TrackedPoint>* tracked) const;

  FrameTrackerOptions options_;
  TrackingCamera camera_;
  std::vector<float> level_scales_;
};

}  // namespace vloc::tracking
