#pragma once

// The local ORB map of the odometry as plain data: keyframes, points and their observations, in
// the `odom` frame (DESIGN.md). Keyframe poses are cam_from_odom, points point_in_odom. Entities
// are keyed by typed ids in ordered containers (iteration in id order, hence deterministic).
// Observations are stored on both sides (keyframe keypoint -> point, point -> keyframe keypoint)
// and kept consistent by the methods; no locking inside: one thread owns a LocalMap (the local
// mapper), others see immutable snapshots (LocalMapSnapshot).

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <map>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "vloc/features/types.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/matching/keypoint_grid.h"
#include "vloc/tracking/ids.h"

namespace vloc::tracking {

struct MapKeyframe {
  KeyframeId id;
  size_t frame_index = 0;
  double timestamp_s = 0.0;
  Rigid3d cam_from_odom;
  FeatureSet features;
  std::vector<float> right_u;  // per keypoint, < 0 without depth
  std::vector<float> depth_m;  // per keypoint, <= 0 without depth
  std::shared_ptr<const KeypointGrid> grid;
  std::vector<PointId> point_ids;  // per keypoint; invalid when the keypoint has no point
  // Rolling shutter: the keypoint positions as detected, before CompensateRollingShutter moved
  // them (TrackingFrame::detected_pixels); empty when the keypoints are as detected.
  std::vector<cv::Point2f> detected_pixels;

  Eigen::Vector3d CentreInOdom() const { return cam_from_odom.Inverse().translation; }
  int NumPoints() const;
};

struct MapPoint {
  PointId id;
  Eigen::Vector3d point_in_odom = Eigen::Vector3d::Zero();
  cv::Mat descriptor;  // 1 x 32 CV_8U, the observation with the least median distance to the others
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // mean viewing direction (point - centre)
  float min_distance_m = 0.0F;  // scale-invariance range of the descriptor (ORB-SLAM)
  float max_distance_m = 0.0F;
  KeyframeId first_keyframe;
  std::vector<std::pair<KeyframeId, int>> observations;  // (keyframe, keypoint index)

  int NumObservations() const { return static_cast<int>(observations.size()); }
  int KeypointIn(KeyframeId keyframe) const;  // -1 when not observed by it
};

class LocalMap {
 public:
  // Inserts a keyframe (its id must be valid and new, checked). point_ids of the keyframe are
  // ignored: observations are added with AddObservation.
  void AddKeyframe(MapKeyframe keyframe);
  // A new point first observed by keypoint `keypoint` of `keyframe`.
  PointId AddPoint(const Eigen::Vector3d& point_in_odom, KeyframeId keyframe, int keypoint);
  // The same with an id chosen by the caller (the tracker assigns the ids of a keyframe's new
  // points so that the frames after it track them before the mapper has run). The id must be
  // valid and new (checked); later automatic ids are larger.
  void AddPointWithId(PointId id, const Eigen::Vector3d& point_in_odom, KeyframeId keyframe,
                      int keypoint);
  // False (and nothing changes) when the keyframe already observes the point or its keypoint
  // already has a point.
  bool AddObservation(PointId point, KeyframeId keyframe, int keypoint);
  void RemoveObservation(PointId point, KeyframeId keyframe);
  void RemovePoint(PointId point);
  // Two points found to be one (ORB-SLAM's MapPoint::Replace): the observations of `drop` move to
  // `keep` (except in keyframes that already observe `keep`, where they are dropped) and `drop`
  // is removed. Nothing happens when either is unknown or they are the same.
  void MergePoint(PointId drop, PointId keep);
  // Removes the keyframe and its observations; points left without observations are removed.
  void RemoveKeyframe(KeyframeId keyframe);
  void Clear();

  // Descriptor, normal and distance range from the current observations (ORB-SLAM's
  // ComputeDistinctiveDescriptors and UpdateNormalAndDepth). level_scales[o] = scale of octave o.
  void UpdatePointStats(PointId point, const std::vector<float>& level_scales);

  const MapKeyframe* keyframe(KeyframeId id) const;
  MapKeyframe* mutable_keyframe(KeyframeId id);
  const MapPoint* point(PointId id) const;
  MapPoint* mutable_point(PointId id);
  const std::map<KeyframeId, MapKeyframe>& keyframes() const { return keyframes_; }
  const std::map<PointId, MapPoint>& points() const { return points_; }

  // Keyframes sharing at least `min_shared` points with `keyframe`, most shared first (ties by
  // id), at most `max_count`.
  std::vector<std::pair<KeyframeId, int>> Covisible(KeyframeId keyframe, int min_shared,
                                                    size_t max_count) const;

 private:
  std::map<KeyframeId, MapKeyframe> keyframes_;
  std::map<PointId, MapPoint> points_;
  int64_t next_point_id_ = 0;
};

// What the tracker sees of the local map: an immutable copy of its points and keyframe poses.
struct SnapshotPoint {
  PointId id;
  Eigen::Vector3d point_in_odom;
  Eigen::Vector3d normal;
  float min_distance_m = 0.0F;
  float max_distance_m = 0.0F;
  int num_observations = 0;
};

struct LocalMapSnapshot {
  uint64_t map_epoch = 0;  // incremented by every new map (after a tracking loss)
  KeyframeId newest_keyframe;
  // Points of the newest keyframe seen by at least two keyframes (one when the map has at most
  // two): ORB-SLAM's reference count for the keyframe decision.
  int newest_keyframe_points = 0;
  std::vector<SnapshotPoint> points;
  cv::Mat descriptors;  // row i: descriptor of points[i]
  std::vector<std::pair<KeyframeId, Rigid3d>> keyframe_poses;  // cam_from_odom, by id
  // Index of a point id in `points`, -1 when absent.
  std::map<PointId, int> index;
  // The localizer's drift transform (DESIGN.md: the paper's T_map), as the local mapper holds it
  // after its last local BA; empty before the first prior-map association (odometry alone).
  // `odom_from_map_generation` counts the times it was set anew (cold start, relocalization),
  // not the BA's refinements.
  std::optional<Rigid3d> odom_from_map;
  uint64_t odom_from_map_generation = 0;

  int IndexOf(PointId id) const;
};

std::shared_ptr<LocalMapSnapshot> MakeSnapshot(const LocalMap& map, uint64_t map_epoch,
                                                     KeyframeId newest_keyframe);

}  // namespace vloc::tracking
