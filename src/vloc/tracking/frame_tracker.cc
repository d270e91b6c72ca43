#include "vloc/tracking/frame_tracker.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vloc/util/timer.h"

namespace vloc::tracking {

Status FrameTrackerOptions::Validate() const {
  if (!(last_frame_radius_px > 0.0F) || !(local_map_radius_px > 0.0F)) {
    return InvalidArgument("tracker: search radii must be > 0");
  }
  if (!(wide_radius_px >= last_frame_radius_px) || !(wide_ratio > 0.0F && wide_ratio <= 1.0F)) {
    return InvalidArgument("tracker: need wide_radius_px >= last_frame_radius_px, wide_ratio in (0, 1]");
  }
  if (!(max_descriptor_bits > 0.0F) || !(local_map_ratio > 0.0F && local_map_ratio <= 1.0F)) {
    return InvalidArgument("tracker: need max_descriptor_bits > 0 and local_map_ratio in (0, 1]");
  }
  if (min_inliers < 3 || min_last_frame_matches < 0 || last_frame_min_candidates < 0) {
    return InvalidArgument("tracker: min_inliers must be >= 3, min_last_frame_matches and "
                           "last_frame_min_candidates >= 0");
  }
  if (intermediate_rounds < 1) return InvalidArgument("tracker: intermediate_rounds must be >= 1");
  if (!(angular_velocity_sigma_rad_s > 0.0) || !std::isfinite(angular_velocity_sigma_rad_s)) {
    return InvalidArgument("tracker: angular_velocity_sigma_rad_s must be > 0");
  }
  if (scale_levels < 1 || !(scale_factor >= 1.0F)) {
    return InvalidArgument("tracker: need scale_levels >= 1 and scale_factor >= 1");
  }
  return refinement.Validate();
}

FrameTracker::FrameTracker(const FrameTrackerOptions& options, const TrackingCamera& camera)
    : options_(options), camera_(camera) {
  level_scales_.resize(options_.scale_levels);
  for (int l = 0; l < options_.scale_levels; ++l) {
    level_scales_[l] = std::pow(options_.scale_factor, static_cast<float>(l));
  }
}

bool LocalMapView::empty() const {
  return (snapshot == nullptr || snapshot->points.empty()) &&
         (pending == nullptr || pending->points.empty());
}

const SnapshotPoint* LocalMapView::Find(PointId id) const {
  for (const LocalMapSnapshot* source : {snapshot, pending}) {
    if (source == nullptr) continue;
    const int index = source->IndexOf(id);
    if (index >= 0) return &source->points[index];
  }
  return nullptr;
}

namespace {

bool ProjectInto(const TrackingCamera& camera, const Rigid3d& cam_from_odom,
                 const Eigen::Vector3d& point_in_odom, ProjectedPoint* out, double* depth) {
  const Eigen::Vector3d p = cam_from_odom * point_in_odom;
  if (p.z() <= 1e-3) return false;
  const auto& k = camera.intrinsics;
  const double u = k.fx * p.x() / p.z() + k.cx;
  const double v = k.fy * p.y() / p.z() + k.cy;
  if (u < 0 || v < 0 || u > camera.width - 1 || v > camera.height - 1) return false;
  out->x = static_cast<float>(u);
  out->y = static_cast<float>(v);
  *depth = p.z();
  return true;
}

}  // namespace

int FrameTracker::MatchLastFrame(const TrackingFrame& frame, const TrackingFrame& last,
                                 const std::vector<TrackedPoint>& last_points,
                                 const Rigid3d& cam_from_odom, const LocalMapView& map,
                                 float radius_px, float ratio, Matches* matches) const {
  // Candidates: the last frame's tracked points, then its keypoints with depth (close first; far
  // ones only until there are last_frame_min_candidates).
  std::vector<char> used(last.size(), 0);
  std::vector<int> cand_kp;
  std::vector<Eigen::Vector3d> cand_point;
  for (const TrackedPoint& tp : last_points) {
    used[tp.keypoint] = 1;
    Eigen::Vector3d point = tp.point_in_odom;
    const PointId id = last.point_ids[tp.keypoint];
    if (id.valid()) {
      if (const SnapshotPoint* sp = map.Find(id)) point = sp->point_in_odom;
    }
    cand_kp.push_back(tp.keypoint);
    cand_point.push_back(point);
  }
  const Rigid3d odom_from_last = last.cam_from_odom.Inverse();
  std::vector<std::pair<float, int>> by_depth;
  for (size_t i = 0; i < last.size(); ++i) {
    if (!used[i] && last.has_depth(i)) by_depth.emplace_back(last.depth_m[i], static_cast<int>(i));
  }
  std::sort(by_depth.begin(), by_depth.end());
  for (size_t k = 0; k < by_depth.size(); ++k) {
    if (by_depth[k].first > camera_.close_depth_m &&
        static_cast<int>(cand_kp.size()) >= options_.last_frame_min_candidates) {
      break;
    }
    const int i = by_depth[k].second;
    cand_kp.push_back(i);
    cand_point.push_back(odom_from_last * last.PointInCam(i, camera_.intrinsics));
  }

  std::vector<ProjectedPoint> predictions;
  std::vector<int> query_of;  // candidate index per query row
  cv::Mat query(static_cast<int>(cand_kp.size()), last.features.descriptors.cols, CV_8U);
  for (size_t c = 0; c < cand_kp.size(); ++c) {
    ProjectedPoint pp;
    double depth = 0;
    if (!ProjectInto(camera_, cam_from_odom, cand_point[c], &pp, &depth)) continue;
    pp.octave = last.features.keypoints[cand_kp[c]].octave;
    last.features.descriptors.row(cand_kp[c]).copyTo(query.row(static_cast<int>(predictions.size())));
    predictions.push_back(pp);
    query_of.push_back(static_cast<int>(c));
  }
  if (predictions.empty()) return 0;
  query = query.rowRange(0, static_cast<int>(predictions.size()));
  ProjectionMatchOptions match_options;
  match_options.radius_px = radius_px;
  match_options.scale_factor = options_.scale_factor;
  match_options.ratio = ratio;
  match_options.max_distance = options_.max_descriptor_bits;
  auto found = MatchByProjection(query, predictions, frame.features, *frame.grid, match_options);
  if (!found.ok()) return 0;
  for (const Match& m : *found) {
    const int c = query_of[m.query];
    matches->keypoint.push_back(m.train);
    matches->point_in_odom.push_back(cand_point[c]);
    matches->point_id.push_back(last.point_ids[cand_kp[c]]);
  }
  return static_cast<int>(found->size());
}

int FrameTracker::MatchLocalMap(const TrackingFrame& frame, const Rigid3d& cam_from_odom,
                                const LocalMapView& map, float radius_px, Matches* matches,
                                int* in_view) const {
  int added = 0;
  int seen = 0;
  for (const LocalMapSnapshot* source : {map.snapshot, map.pending}) {
    if (source == nullptr || source->points.empty()) continue;
    int source_in_view = 0;
    added += MatchSnapshot(frame, cam_from_odom, *source, radius_px, matches, &source_in_view);
    seen += source_in_view;
  }
  if (in_view != nullptr) *in_view = seen;
  return added;
}

int FrameTracker::MatchSnapshot(const TrackingFrame& frame, const Rigid3d& cam_from_odom,
                                const LocalMapSnapshot& snapshot, float radius_px,
                                Matches* matches, int* in_view) const {
  // Keypoints matched to a local map point are taken; those matched to a temporary depth point
  // of the last frame may be re-assigned to a map point (entry index + 1; 0: free).
  std::vector<char> keypoint_used(frame.size(), 0);
  std::vector<int> temporary_entry(frame.size(), 0);
  std::vector<char> point_used(snapshot.points.size(), 0);
  for (size_t k = 0; k < matches->keypoint.size(); ++k) {
    if (!matches->point_id[k].valid()) {
      temporary_entry[matches->keypoint[k]] = static_cast<int>(k) + 1;
      continue;
    }
    keypoint_used[matches->keypoint[k]] = 1;
    {
      const int index = snapshot.IndexOf(matches->point_id[k]);
      if (index >= 0) point_used[index] = 1;
    }
  }
  const Eigen::Vector3d centre = cam_from_odom.Inverse().translation;
  const float log_scale = std::log(options_.scale_factor);
  std::vector<ProjectedPoint> predictions;
  std::vector<int> query_of;
  cv::Mat query(static_cast<int>(snapshot.points.size()), 32, CV_8U);
  for (size_t i = 0; i < snapshot.points.size(); ++i) {
    if (point_used[i]) continue;
    const SnapshotPoint& sp = snapshot.points[i];
    ProjectedPoint pp;
    double depth = 0;
    if (!ProjectInto(camera_, cam_from_odom, sp.point_in_odom, &pp, &depth)) continue;
    const Eigen::Vector3d ray = sp.point_in_odom - centre;
    const double distance = ray.norm();
    if (sp.max_distance_m > 0.0F &&
        (distance < 0.8 * sp.min_distance_m || distance > 1.2 * sp.max_distance_m)) {
      continue;
    }
    if (ray.dot(sp.normal) < options_.min_view_cos * distance) continue;
    int octave = -1;
    if (sp.max_distance_m > 0.0F) {
      octave = static_cast<int>(std::ceil(std::log(sp.max_distance_m / distance) / log_scale));
      octave = std::clamp(octave, 0, options_.scale_levels - 1);
    }
    pp.octave = octave;
    snapshot.descriptors.row(static_cast<int>(i)).copyTo(
        query.row(static_cast<int>(predictions.size())));
    predictions.push_back(pp);
    query_of.push_back(static_cast<int>(i));
  }
  if (in_view != nullptr) *in_view = static_cast<int>(predictions.size());
  if (predictions.empty()) return 0;
  query = query.rowRange(0, static_cast<int>(predictions.size()));
  ProjectionMatchOptions match_options;
  match_options.radius_px = radius_px;
  match_options.scale_factor = options_.scale_factor;
  match_options.ratio = options_.local_map_ratio;
  match_options.max_distance = options_.max_descriptor_bits;
  auto found = MatchByProjection(query, predictions, frame.features, *frame.grid, match_options);
  if (!found.ok()) return 0;
  int added = 0;
  for (const Match& m : *found) {
    if (keypoint_used[m.train]) continue;
    keypoint_used[m.train] = 1;
    const SnapshotPoint& sp = snapshot.points[query_of[m.query]];
    if (temporary_entry[m.train] > 0) {
      const int k = temporary_entry[m.train] - 1;
      matches->point_in_odom[k] = sp.point_in_odom;
      matches->point_id[k] = sp.id;
    } else {
      matches->keypoint.push_back(m.train);
      matches->point_in_odom.push_back(sp.point_in_odom);
      matches->point_id.push_back(sp.id);
    }
    ++added;
  }
  return added;
}

optim::PoseRefinementResult FrameTracker::Optimise(const TrackingFrame& frame,
                                                   const Matches& matches, const Rigid3d& initial,
                                                   double* elapsed_ms, bool intermediate) const {
  Stopwatch watch;
  // Rolling shutter: each keypoint where it was detected, at its row's time, and the rotation
  // rate estimated with the pose. An intermediate pose (it only guides the local-map search)
  // takes the keypoints as placed with the predicted rate, which costs a third less.
  const bool rolling = !frame.detected_pixels.empty() && !intermediate;
  std::vector<optim::PoseCorrespondence> correspondences(matches.keypoint.size());
  for (size_t k = 0; k < matches.keypoint.size(); ++k) {
    const int kp = matches.keypoint[k];
    correspondences[k].point_in_world = matches.point_in_odom[k];
    if (rolling) {
      correspondences[k].observation = frame.DetectedObservation(kp);
      correspondences[k].row_time_s = RowTime(camera_, frame.detected_pixels[kp].y);
    } else {
      correspondences[k].observation = frame.Observation(kp);
    }
  }
  optim::AngularVelocityPrior angular_velocity{frame.angular_velocity,
                                               options_.angular_velocity_sigma_rad_s};
  optim::PoseRefinementResult result;
  if (static_cast<int>(correspondences.size()) >= options_.min_inliers) {
    optim::PoseRefinementOptions refinement = options_.refinement;
    if (intermediate) {
      refinement.num_rounds = std::min(refinement.num_rounds, options_.intermediate_rounds);
    }
    result = optim::RefinePose(camera_.intrinsics, correspondences, initial, refinement,
                               rolling ? &angular_velocity : nullptr);
  }
  *elapsed_ms += watch.ElapsedMs();
  return result;
}

void FrameTracker::Finish(const optim::PoseRefinementResult& result, const Matches& matches,
                          TrackingFrame* frame, std::vector<TrackedPoint>* tracked) const {
  std::fill(frame->point_ids.begin(), frame->point_ids.end(), PointId());
  tracked->clear();
  frame->num_tracked = 0;
  if (!result.success) return;
  frame->cam_from_odom = result.cam_from_world;
  if (!frame->detected_pixels.empty()) frame->angular_velocity = result.angular_velocity;
  for (size_t k = 0; k < matches.keypoint.size(); ++k) {
    if (!result.inliers[k]) continue;
    const int kp = matches.keypoint[k];
    tracked->push_back({kp, matches.point_in_odom[k]});
    if (matches.point_id[k].valid()) {
      frame->point_ids[kp] = matches.point_id[k];
      ++frame->num_tracked;
    }
  }
}

TrackStats FrameTracker::Track(TrackingFrame* frame, const TrackingFrame& last,
                               const std::vector<TrackedPoint>& last_points,
                               const Rigid3d& cam_from_odom_prediction,
                               const LocalMapView& map,
                               std::vector<TrackedPoint>* tracked, bool motion_known) const {
  TrackStats stats;
  frame->cam_from_odom = cam_from_odom_prediction;
  Rigid3d prediction = cam_from_odom_prediction;
  if (!motion_known) {
    // No velocity (the frame after a new map or a recovery): a nearest-descriptor search in the
    // normal radius around the last pose finds matches that agree with a wrong pose near the
    // prediction (far points barely move, near ones are matched wrongly), so the pose comes
    // first from the wide ratio-tested search and is then refined by the guided search below.
    Matches wide;
    MatchLastFrame(*frame, last, last_points, prediction, map, options_.wide_radius_px,
                   options_.wide_ratio, &wide);
    const optim::PoseRefinementResult coarse =
        Optimise(*frame, wide, prediction, &stats.pose_optimisation_ms, true);
    if (coarse.success && coarse.num_inliers >= options_.min_inliers) {
      prediction = coarse.cam_from_world;
      stats.used_wide_search = true;
    }
  }
  Matches matches;
  stats.last_frame_matches =
      MatchLastFrame(*frame, last, last_points, prediction, map,
                     options_.last_frame_radius_px, 1.0F, &matches);
  if (stats.last_frame_matches < options_.min_last_frame_matches) {
    matches = Matches();
    stats.last_frame_matches =
        MatchLastFrame(*frame, last, last_points, prediction, map,
                       2.0F * options_.last_frame_radius_px, 1.0F, &matches);
  }
  Rigid3d pose = prediction;
  optim::PoseRefinementResult first =
      Optimise(*frame, matches, pose, &stats.pose_optimisation_ms, true);
  if (!first.success || first.num_inliers < options_.min_inliers) {
    // The prediction is off by more than the radius (no velocity yet on the frame after a new
    // map, or a sudden rotation): without a good prediction the nearest descriptor in a small
    // radius is often wrong and the optimiser settles on a wrong pose. Match again in a wide
    // radius with the ratio test, which keeps few but mostly right matches (ORB-SLAM falls back
    // to TrackReferenceKeyFrame here).
    Matches wide;
    const int wide_matches =
        MatchLastFrame(*frame, last, last_points, prediction, map,
                       options_.wide_radius_px, options_.wide_ratio, &wide);
    optim::PoseRefinementResult second =
        Optimise(*frame, wide, pose, &stats.pose_optimisation_ms, true);
    if (second.success && second.num_inliers > first.num_inliers) {
      first = std::move(second);
      matches = std::move(wide);
      stats.last_frame_matches = wide_matches;
      stats.used_wide_search = true;
    }
  }
  if (first.success) {
    pose = first.cam_from_world;
    // Keep only the inliers of the last-frame step before adding map matches.
    Matches kept;
    for (size_t k = 0; k < matches.keypoint.size(); ++k) {
      if (!first.inliers[k]) continue;
      kept.keypoint.push_back(matches.keypoint[k]);
      kept.point_in_odom.push_back(matches.point_in_odom[k]);
      kept.point_id.push_back(matches.point_id[k]);
    }
    matches = std::move(kept);
  } else {
    matches = Matches();
  }
  if (!map.empty()) {
    stats.local_map_matches = MatchLocalMap(*frame, pose, map,
                                            first.success ? options_.local_map_radius_px
                                                          : 3.0F * options_.local_map_radius_px,
                                            &matches, &stats.local_map_in_view);
  }
  // With enough local map inliers the pose comes from the map points alone: the last frame's
  // temporary depth points only add frame-to-frame drift. Otherwise from all matches.
  optim::PoseRefinementResult final_result;
  bool have_final = false;
  int map_matches = 0;
  for (const PointId& id : matches.point_id) map_matches += id.valid() ? 1 : 0;
  if (options_.min_map_inliers_alone > 0 && map_matches >= options_.min_map_inliers_alone &&
      map_matches < static_cast<int>(matches.keypoint.size())) {
    Matches map_only;
    for (size_t k = 0; k < matches.keypoint.size(); ++k) {
      if (!matches.point_id[k].valid()) continue;
      map_only.keypoint.push_back(matches.keypoint[k]);
      map_only.point_in_odom.push_back(matches.point_in_odom[k]);
      map_only.point_id.push_back(matches.point_id[k]);
    }
    final_result = Optimise(*frame, map_only, pose, &stats.pose_optimisation_ms);
    if (final_result.success && final_result.num_inliers >= options_.min_map_inliers_alone) {
      matches = std::move(map_only);
      have_final = true;
    }
  }
  if (!have_final) final_result = Optimise(*frame, matches, pose, &stats.pose_optimisation_ms);
  Finish(final_result, matches, frame, tracked);
  stats.num_inliers = final_result.success ? final_result.num_inliers : 0;
  stats.map_inliers = frame->num_tracked;
  stats.success = final_result.success && stats.num_inliers >= options_.min_inliers;
  if (!stats.success) frame->cam_from_odom = cam_from_odom_prediction;
  return stats;
}

TrackStats FrameTracker::TrackLocalMapOnly(TrackingFrame* frame,
                                           const Rigid3d& cam_from_odom_prediction,
                                           const LocalMapView& map, float radius_factor,
                                           std::vector<TrackedPoint>* tracked) const {
  TrackStats stats;
  frame->cam_from_odom = cam_from_odom_prediction;
  Matches matches;
  stats.local_map_matches =
      MatchLocalMap(*frame, cam_from_odom_prediction, map,
                    radius_factor * options_.local_map_radius_px, &matches);
  optim::PoseRefinementResult result =
      Optimise(*frame, matches, cam_from_odom_prediction, &stats.pose_optimisation_ms);
  if (result.success) {
    // Second pass at the normal radius from the refined pose.
    Matches again;
    stats.local_map_matches = MatchLocalMap(*frame, result.cam_from_world, map,
                                            options_.local_map_radius_px, &again);
    optim::PoseRefinementResult second =
        Optimise(*frame, again, result.cam_from_world, &stats.pose_optimisation_ms);
    if (second.success) {
      result = second;
      matches = std::move(again);
    }
  }
  Finish(result, matches, frame, tracked);
  stats.num_inliers = result.success ? result.num_inliers : 0;
  stats.map_inliers = frame->num_tracked;
  stats.success = result.success && stats.num_inliers >= options_.min_inliers;
  if (!stats.success) frame->cam_from_odom = cam_from_odom_prediction;
  return stats;
}

std::vector<TrackedPoint> FrameTracker::BackProjectedPoints(const TrackingFrame& frame) const {
  std::vector<TrackedPoint> points;
  const Rigid3d odom_from_cam = frame.cam_from_odom.Inverse();
  for (size_t i = 0; i < frame.size(); ++i) {
    if (!frame.has_depth(i)) continue;
    points.push_back({static_cast<int>(i), odom_from_cam * frame.PointInCam(i, camera_.intrinsics)});
  }
  return points;
}

}  // namespace vloc::tracking
