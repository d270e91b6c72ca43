#include "vloc/tracking/odometry_tracker.h"

#include <algorithm>
#include <utility>

namespace vloc::tracking {

const char* FrameStateName(FrameState state) {
  switch (state) {
    case FrameState::kNotInitialized: return "not_initialized";
    case FrameState::kNewMap: return "new_map";
    case FrameState::kTracking: return "tracking";
    case FrameState::kRecovered: return "recovered";
    case FrameState::kLost: return "lost";
  }
  return "unknown";
}

Status OdometryTrackerOptions::Validate() const {
  VLOC_RETURN_IF_ERROR(tracker.Validate());
  VLOC_RETURN_IF_ERROR(keyframes.Validate());
  if (min_new_points < 0) return InvalidArgument("odometry: min_new_points must be >= 0");
  if (min_depth_keypoints_for_map < 3) {
    return InvalidArgument("odometry: min_depth_keypoints_for_map must be >= 3");
  }
  if (!(recovery_radius_factor >= 1.0F)) {
    return InvalidArgument("odometry: recovery_radius_factor must be >= 1");
  }
  return Status::Ok();
}

OdometryTracker::OdometryTracker(const OdometryTrackerOptions& options,
                                 const TrackingCamera& camera)
    : options_(options), camera_(camera), tracker_(options.tracker, camera) {}

int OdometryTracker::NumWithDepth(const TrackingFrame& frame) const {
  int n = 0;
  for (size_t i = 0; i < frame.size(); ++i) n += frame.has_depth(i) ? 1 : 0;
  return n;
}

void OdometryTracker::MakeKeyframe(TrackingFrame* frame, bool new_map, FrameOutcome* outcome,
                                   std::optional<KeyframeRequest>* request) {
  KeyframeRequest r;
  r.id = KeyframeId(next_keyframe_id_++);
  r.starts_new_map = new_map;
  r.map_epoch = map_epoch_;
  std::vector<std::pair<float, int>> by_depth;
  for (size_t i = 0; i < frame->size(); ++i) {
    if (frame->has_depth(i) && !frame->point_ids[i].valid()) {
      by_depth.emplace_back(frame->depth_m[i], static_cast<int>(i));
    }
  }
  std::sort(by_depth.begin(), by_depth.end());
  r.tracker_chose_new_points = true;
  for (const auto& [depth, i] : by_depth) {
    if (depth > camera_.close_depth_m &&
        static_cast<int>(r.new_point_keypoints.size()) >= options_.min_new_points) {
      break;
    }
    frame->point_ids[i] = PointId(next_point_id_++);
    r.new_point_keypoints.push_back(i);
  }
  r.frame = *frame;
  reference_ = r.id;
  reference_cam_from_odom_ = frame->cam_from_odom;
  reference_points_ = std::max(frame->num_tracked, NumWithDepth(*frame) / 2);
  frames_since_keyframe_ = 0;
  outcome->is_keyframe = true;
  *request = std::move(r);
}

bool OdometryTracker::StartMap(TrackingFrame* frame, FrameOutcome* outcome,
                               std::optional<KeyframeRequest>* request) {
  if (NumWithDepth(*frame) < options_.min_depth_keypoints_for_map) return false;
  ++map_epoch_;
  ++new_maps_;
  frame->cam_from_odom = last_good_cam_from_odom_;
  std::fill(frame->point_ids.begin(), frame->point_ids.end(), PointId());
  frame->num_tracked = 0;
  last_points_ = tracker_.BackProjectedPoints(*frame);
  velocity_ = Rigid3d();
  velocity_known_ = false;
  initialised_ = true;
  lost_ = false;
  outcome->state = FrameState::kNewMap;
  MakeKeyframe(frame, true, outcome, request);
  return true;
}

FrameOutcome OdometryTracker::Track(TrackingFrame frame, const LocalMapSnapshot* snapshot,
                                    int mapper_queue, std::optional<KeyframeRequest>* request) {
  request->reset();
  FrameOutcome outcome;
  outcome.index = frame.index;
  outcome.timestamp_s = frame.timestamp_s;
  if (snapshot != nullptr && snapshot->map_epoch != map_epoch_) snapshot = nullptr;
  if (snapshot != nullptr) {
    for (const auto& [id, pose] : snapshot->keyframe_poses) {
      if (id == reference_) reference_cam_from_odom_ = pose;
    }
    if (snapshot->newest_keyframe == reference_) {
      reference_points_ = snapshot->newest_keyframe_points;
    }
  }
  ++frames_since_keyframe_;

  bool tracked = false;
  if (!initialised_) {
    if (!StartMap(&frame, &outcome, request)) {
      frame.cam_from_odom = last_good_cam_from_odom_;
      outcome.state = FrameState::kNotInitialized;
    }
  } else if (!lost_ && last_.has_value()) {
    const Rigid3d prediction = velocity_ * last_->cam_from_odom;
    std::vector<TrackedPoint> points;
    outcome.track = tracker_.Track(&frame, *last_, last_points_, prediction, snapshot, &points,
                                   velocity_known_);
    if (outcome.track.success) {
      tracked = true;
      last_points_ = std::move(points);
      outcome.state = FrameState::kTracking;
    } else {
      lost_ = true;
      ++losses_;
    }
  }
  if (lost_) {
    std::vector<TrackedPoint> points;
    if (options_.recover_in_local_map && snapshot != nullptr && frame.size() > 0) {
      outcome.track = tracker_.TrackLocalMapOnly(&frame, last_good_cam_from_odom_, *snapshot,
                                                 options_.recovery_radius_factor, &points);
    }
    if (outcome.track.success) {
      tracked = true;
      lost_ = false;
      last_points_ = std::move(points);
      velocity_ = Rigid3d();
      velocity_known_ = false;
      outcome.state = FrameState::kRecovered;
    } else if (!StartMap(&frame, &outcome, request)) {
      frame.cam_from_odom = last_good_cam_from_odom_;
      outcome.state = FrameState::kLost;
    }
  }

  if (tracked) {
    if (last_.has_value() && outcome.state == FrameState::kTracking) {
      velocity_ = frame.cam_from_odom * last_->cam_from_odom.Inverse();
      velocity_known_ = true;
    }
    last_good_cam_from_odom_ = frame.cam_from_odom;
    KeyframeDecisionInput in;
    in.frames_since_keyframe = frames_since_keyframe_;
    in.reference_points = reference_points_;
    in.tracked = frame.num_tracked;
    in.inliers = outcome.track.num_inliers;
    in.mapper_queue = mapper_queue;
    for (size_t i = 0; i < frame.size(); ++i) {
      if (!frame.has_depth(i) || frame.depth_m[i] > camera_.close_depth_m) continue;
      if (frame.point_ids[i].valid()) {
        ++in.close_tracked;
      } else {
        ++in.close_untracked;
      }
    }
    outcome.keyframe_input = in;
    if (NeedNewKeyframe(in, options_.keyframes)) MakeKeyframe(&frame, false, &outcome, request);
  }
  if (outcome.state == FrameState::kNewMap) last_good_cam_from_odom_ = frame.cam_from_odom;

  outcome.cam_from_odom = frame.cam_from_odom;
  outcome.reference_keyframe = reference_;
  outcome.cam_from_reference = frame.cam_from_odom * reference_cam_from_odom_.Inverse();
  if (outcome.state != FrameState::kLost && outcome.state != FrameState::kNotInitialized) {
    last_ = std::move(frame);
  }
  return outcome;
}

}  // namespace vloc::tracking
