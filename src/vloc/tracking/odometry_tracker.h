#pragma once

// The tracking side of the odometry as one plain, single-threaded state machine: motion model,
// frame tracking (frame_tracker.h), keyframe decision (keyframe_decision.h), tracking-loss
// detection and recovery. It never waits for the local mapper: it reads whatever snapshot of the
// local map it is given and returns keyframe requests for the mapper.
//
// States: before the first frame with enough keypoints with depth it is not initialised; that
// frame starts a map at the identity (odom = the first good frame's camera). A frame that cannot
// be tracked (too few inliers, e.g. a black or blurred frame) is a loss, and the loss is counted.
// A lost frame's pose is the last good pose carried on by the constant-velocity model, one step
// per frame for up to max_extrapolated_frames frames, then held (a vehicle keeps moving while its
// camera is blinded; a camera that stopped had no velocity to carry on). The next frame is first
// matched to the current local map around that pose with a wider radius ("recovered"); failing
// that, a frame with enough depth starts a new local map at that pose ("new map"), so the
// trajectory stays continuous in odom.
//
// The new points of a keyframe are tracked from the next frame on, before the mapper has
// processed that keyframe (they are kept as pending points until a snapshot includes it), so
// that a mapper on another thread sees the same associations as one run inline.

#include <optional>
#include <vector>

#include "vloc/tracking/frame_tracker.h"
#include "vloc/tracking/keyframe_decision.h"
#include "vloc/tracking/local_mapper.h"

namespace vloc::tracking {

struct OdometryTrackerOptions {
  FrameTrackerOptions tracker;
  KeyframeDecisionOptions keyframes;
  int min_depth_keypoints_for_map = 100;  // keypoints with depth needed to start a map
  // New points of a keyframe (chosen here so that the next frames track them at once): every
  // keypoint with depth <= close_depth_m without a point, then the nearest others up to this
  // count (ORB-SLAM2: 100).
  int min_new_points = 100;
  bool recover_in_local_map = true;
  float recovery_radius_factor = 3.0F;
  // Lost frames carry the last velocity on for at most this many frames (0: hold the last good
  // pose).
  int max_extrapolated_frames = 15;
  Status Validate() const;
};

enum class FrameState {
  kNotInitialized,  // no map yet; pose is the identity
  kNewMap,          // this frame started a local map (first frame or after a loss)
  kTracking,
  kRecovered,       // the first frame after a loss, tracked again in the same local map
  kLost,            // not tracked; pose held at the last good pose
};
const char* FrameStateName(FrameState state);

struct FrameOutcome {
  size_t index = 0;
  double timestamp_s = 0.0;
  FrameState state = FrameState::kNotInitialized;
  Rigid3d cam_from_odom;
  // Pose relative to the reference keyframe (the newest keyframe when tracked), so that the
  // output can follow later refinements of that keyframe: cam_from_odom = cam_from_reference *
  // reference.cam_from_odom.
  KeyframeId reference_keyframe;
  Rigid3d cam_from_reference;
  bool is_keyframe = false;
  TrackStats track;
  KeyframeDecisionInput keyframe_input;  // what the keyframe decision saw (tracked frames)
  // The localizer's drift transform of the local-map snapshot the frame was tracked against
  // (LocalMapSnapshot::odom_from_map), set by the pipeline; empty without a prior map.
  std::optional<Rigid3d> odom_from_map;
  uint64_t odom_from_map_generation = 0;
};

class OdometryTracker {
 public:
  OdometryTracker(const OdometryTrackerOptions& options, const TrackingCamera& camera);

  // Tracks `frame`. `snapshot` is the latest local map snapshot (null or of an older map epoch
  // is fine: it is then ignored); `mapper_queue` the number of keyframes the mapper has not
  // finished. When a keyframe is to be inserted, *request is set.
  FrameOutcome Track(TrackingFrame frame, const LocalMapSnapshot* snapshot, int mapper_queue,
                     std::optional<KeyframeRequest>* request);

  int losses() const { return losses_; }
  int new_maps() const { return new_maps_; }

 private:
  // Starts a local map with `frame` at `cam_from_odom`, if it has enough keypoints with depth.
  bool StartMap(const Rigid3d& cam_from_odom, TrackingFrame* frame, FrameOutcome* outcome,
                std::optional<KeyframeRequest>* request);
  // The pose of the frame lost_frames_ frames after the last good one (see the header comment).
  Rigid3d ExtrapolatedPose() const;
  void MakeKeyframe(TrackingFrame* frame, bool new_map, FrameOutcome* outcome,
                    std::optional<KeyframeRequest>* request);
  int NumWithDepth(const TrackingFrame& frame) const;
  // Pending points (LocalMapView::pending): the new points of keyframes handed over that the
  // newest snapshot does not hold yet, in keyframe order.
  void AddPending(const TrackingFrame& frame, KeyframeId keyframe,
                  const std::vector<int>& keypoints);
  void PrunePending(const LocalMapSnapshot* snapshot);

  OdometryTrackerOptions options_;
  TrackingCamera camera_;
  FrameTracker tracker_;
  bool initialised_ = false;
  bool lost_ = false;
  int lost_frames_ = 0;  // frames since the last good one while lost_
  std::optional<TrackingFrame> last_;
  std::vector<TrackedPoint> last_points_;
  Rigid3d last_good_cam_from_odom_;
  Rigid3d velocity_;  // cam_k_from_cam_{k-1}
  double velocity_dt_s_ = 0.0;  // t_k - t_{k-1} of velocity_
  int last_inliers_ = 0;  // of the last tracked frame's pose; 0 after a new map
  bool velocity_known_ = false;  // false right after a new map or a recovery
  uint64_t map_epoch_ = 0;
  int64_t next_keyframe_id_ = 0;
  int64_t next_point_id_ = 0;
  KeyframeId reference_;
  Rigid3d reference_cam_from_odom_;
  // The last frame's reference keyframe and pose relative to it: when the mapper refines that
  // keyframe (its local BA, the prior-map term), the last frame and its points follow it before
  // the next frame is predicted from them (ORB-SLAM's UpdateLastFrame).
  KeyframeId last_reference_;
  Rigid3d last_cam_from_reference_;
  int reference_points_ = 0;
  int frames_since_keyframe_ = 0;
  int losses_ = 0;
  int new_maps_ = 0;
  LocalMapSnapshot pending_;
  std::vector<std::pair<KeyframeId, int>> pending_keyframes_;  // (keyframe, its pending points)
};

}  // namespace vloc::tracking
