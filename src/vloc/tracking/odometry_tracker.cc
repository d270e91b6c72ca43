#include "vloc/tracking/odometry_tracker.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <optional>
#include <utility>

namespace vloc::tracking {
namespace {

// A frame interval this many times longer (or shorter) than that of the last velocity is odd:
// frames were dropped before it.
constexpr double kOddIntervalRatio = 1.5;
// A frame tracked with fewer than this fraction of the last frame's inliers was perhaps
// predicted wrong.
constexpr double kInlierCollapseRatio = 0.6;

}  // namespace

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
  if (max_extrapolated_frames < 0) {
    return InvalidArgument("odometry: max_extrapolated_frames must be >= 0");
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

void OdometryTracker::AddPending(const TrackingFrame& frame, KeyframeId keyframe,
                                 const std::vector<int>& keypoints) {
  if (keypoints.empty()) return;
  const Rigid3d odom_from_cam = frame.cam_from_odom.Inverse();
  const Eigen::Vector3d centre = odom_from_cam.translation;
  const float top_scale = frame.level_sigma.empty() ? 1.0F : frame.level_sigma.back();
  cv::Mat descriptors(static_cast<int>(keypoints.size()), frame.features.descriptors.cols, CV_8U);
  int row = 0;
  for (const int i : keypoints) {
    SnapshotPoint sp;
    sp.id = frame.point_ids[i];
    sp.point_in_odom = odom_from_cam * frame.PointInCam(i, camera_.intrinsics);
    const Eigen::Vector3d ray = sp.point_in_odom - centre;
    const double distance = ray.norm();
    if (distance > 0) sp.normal = ray / distance;
    const int octave = frame.features.keypoints[i].octave;
    const float scale = octave >= 0 && octave < static_cast<int>(frame.level_sigma.size())
                            ? frame.level_sigma[octave]
                            : 1.0F;
    sp.max_distance_m = static_cast<float>(distance) * scale;
    sp.min_distance_m = sp.max_distance_m / top_scale;
    sp.num_observations = 1;
    pending_.index[sp.id] = static_cast<int>(pending_.points.size());
    pending_.points.push_back(sp);
    frame.features.descriptors.row(i).copyTo(descriptors.row(row++));
  }
  if (pending_.descriptors.empty()) {
    pending_.descriptors = descriptors;
  } else {
    cv::vconcat(pending_.descriptors, descriptors, pending_.descriptors);
  }
  pending_.map_epoch = map_epoch_;
  pending_keyframes_.emplace_back(keyframe, static_cast<int>(keypoints.size()));
}

void OdometryTracker::PrunePending(const LocalMapSnapshot* snapshot) {
  if (snapshot == nullptr || pending_keyframes_.empty()) return;
  size_t drop_keyframes = 0;
  int drop_points = 0;
  while (drop_keyframes < pending_keyframes_.size() &&
         !(snapshot->newest_keyframe < pending_keyframes_[drop_keyframes].first)) {
    drop_points += pending_keyframes_[drop_keyframes].second;
    ++drop_keyframes;
  }
  if (drop_keyframes == 0) return;
  pending_keyframes_.erase(pending_keyframes_.begin(), pending_keyframes_.begin() + drop_keyframes);
  pending_.points.erase(pending_.points.begin(), pending_.points.begin() + drop_points);
  pending_.descriptors = pending_.points.empty()
                             ? cv::Mat()
                             : pending_.descriptors.rowRange(drop_points, pending_.descriptors.rows)
                                   .clone();
  pending_.index.clear();
  for (size_t k = 0; k < pending_.points.size(); ++k) {
    pending_.index[pending_.points[k].id] = static_cast<int>(k);
  }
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
  AddPending(*frame, r.id, r.new_point_keypoints);
  r.frame = *frame;
  reference_ = r.id;
  reference_cam_from_odom_ = frame->cam_from_odom;
  reference_points_ = std::max(frame->num_tracked, NumWithDepth(*frame) / 2);
  frames_since_keyframe_ = 0;
  outcome->is_keyframe = true;
  *request = std::move(r);
}

Rigid3d OdometryTracker::ExtrapolatedPose() const {
  Rigid3d cam_from_odom = last_good_cam_from_odom_;
  if (!velocity_known_) return cam_from_odom;
  const int steps = std::min(lost_frames_, options_.max_extrapolated_frames);
  for (int i = 0; i < steps; ++i) cam_from_odom = velocity_ * cam_from_odom;
  return cam_from_odom;
}

bool OdometryTracker::StartMap(const Rigid3d& cam_from_odom, TrackingFrame* frame,
                               FrameOutcome* outcome, std::optional<KeyframeRequest>* request) {
  if (NumWithDepth(*frame) < options_.min_depth_keypoints_for_map) return false;
  ++map_epoch_;
  ++new_maps_;
  pending_ = LocalMapSnapshot();
  pending_keyframes_.clear();
  frame->cam_from_odom = cam_from_odom;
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
  PrunePending(snapshot);
  if (snapshot != nullptr && last_.has_value() && !lost_ && last_reference_.valid()) {
    for (const auto& [id, pose] : snapshot->keyframe_poses) {
      if (id != last_reference_) continue;
      const Rigid3d corrected = last_cam_from_reference_ * pose;
      // The motion of the odom frame under the last frame: odom_new_from_odom_old.
      const Rigid3d moved = corrected.Inverse() * last_->cam_from_odom;
      for (TrackedPoint& p : last_points_) p.point_in_odom = moved * p.point_in_odom;
      last_->cam_from_odom = corrected;
      last_good_cam_from_odom_ = corrected;
      break;
    }
  }
  LocalMapView map;
  map.snapshot = snapshot;
  map.pending = pending_.points.empty() ? nullptr : &pending_;
  ++frames_since_keyframe_;

  bool tracked = false;
  if (!initialised_) {
    if (!StartMap(last_good_cam_from_odom_, &frame, &outcome, request)) {
      frame.cam_from_odom = last_good_cam_from_odom_;
      outcome.state = FrameState::kNotInitialized;
    }
  } else if (!lost_ && last_.has_value()) {
    const Rigid3d prediction = velocity_ * last_->cam_from_odom;
    if (velocity_known_ && velocity_dt_s_ > 0.0) {
      // Rolling shutter: keypoints placed with the constant-velocity rotation rate for matching
      // (the last frame's own estimated rate instead gave a worse ATE on fr1_rpy, 0.013 m).
      CompensateRollingShutter(camera_, LogSO3(velocity_.rotation) / velocity_dt_s_, &frame);
    }
    std::vector<TrackedPoint> points;
    const TrackingFrame untracked = frame;  // each try below starts from it
    outcome.track = tracker_.Track(&frame, *last_, last_points_, prediction, map, &points,
                                   velocity_known_);
    // Another prediction, tracked too when the first may be wrong; the better-supported pose
    // wins (a wrong prediction can still converge, onto the garage's repeated structure).
    const auto try_also = [&](const Rigid3d& other_prediction, bool motion_known) {
      TrackingFrame candidate = untracked;
      std::vector<TrackedPoint> candidate_points;
      const TrackStats stats = tracker_.Track(&candidate, *last_, last_points_, other_prediction,
                                              map, &candidate_points, motion_known);
      if (stats.success &&
          (!outcome.track.success || stats.num_inliers > outcome.track.num_inliers)) {
        frame = std::move(candidate);
        points = std::move(candidate_points);
        outcome.track = stats;
      }
    };
    // The constant-velocity model holds per second, not per frame: after dropped frames (or on
    // the frame after them, whose velocity spans the gap) the motion over this frame's own
    // interval is another multiple of velocity_. A clock that jumps while the images do not is
    // the other explanation of an odd interval, hence both.
    const double dt_s = frame.timestamp_s - last_->timestamp_s;
    const double steps = velocity_dt_s_ > 0.0 ? dt_s / velocity_dt_s_ : 1.0;
    if (velocity_known_ && dt_s > 0.0 &&
        (steps > kOddIntervalRatio || steps < 1.0 / kOddIntervalRatio)) {
      const double clamped = std::min(steps, static_cast<double>(options_.max_extrapolated_frames));
      try_also(Rigid3d::Exp(clamped * velocity_.Log()) * last_->cam_from_odom, true);
    }
    // The motion changed at once (a vehicle that stops or reverses, a camera knocked): the
    // inliers collapse against the last frame's. From the last pose too, with the wide search
    // that needs no motion.
    if (velocity_known_ && last_inliers_ > 0 &&
        outcome.track.num_inliers < kInlierCollapseRatio * last_inliers_) {
      try_also(last_->cam_from_odom, false);
    }
    if (outcome.track.success) {
      // The pose optimisation estimated the frame's own rate, which places them for the map.
      CompensateRollingShutter(camera_, frame.angular_velocity, &frame);
      tracked = true;
      last_points_ = std::move(points);
      outcome.state = FrameState::kTracking;
    } else {
      lost_ = true;
      lost_frames_ = 0;
      ++losses_;
    }
  }
  if (lost_) {
    ++lost_frames_;
    const Rigid3d guess = ExtrapolatedPose();
    std::vector<TrackedPoint> points;
    if (options_.recover_in_local_map && !map.empty() && frame.size() > 0) {
      outcome.track = tracker_.TrackLocalMapOnly(&frame, guess, map,
                                                 options_.recovery_radius_factor, &points);
    }
    if (outcome.track.success) {
      tracked = true;
      lost_ = false;
      last_points_ = std::move(points);
      velocity_ = Rigid3d();
      velocity_known_ = false;
      outcome.state = FrameState::kRecovered;
    } else if (!StartMap(guess, &frame, &outcome, request)) {
      frame.cam_from_odom = guess;
      outcome.state = FrameState::kLost;
    }
  }

  last_inliers_ = tracked ? outcome.track.num_inliers : 0;
  if (tracked) {
    if (last_.has_value() && outcome.state == FrameState::kTracking) {
      velocity_ = frame.cam_from_odom * last_->cam_from_odom.Inverse();
      velocity_dt_s_ = frame.timestamp_s - last_->timestamp_s;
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
    last_reference_ = reference_;
    last_cam_from_reference_ = outcome.cam_from_reference;
  }
  return outcome;
}

}  // namespace vloc::tracking
