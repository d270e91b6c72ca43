#include "vloc/tracking/local_map.h"

#include <algorithm>
#include <limits>

#include "vloc/matching/descriptor_matcher.h"
#include "vloc/util/check.h"

namespace vloc::tracking {

int MapKeyframe::NumPoints() const {
  int n = 0;
  for (const PointId& id : point_ids) n += id.valid() ? 1 : 0;
  return n;
}

int MapPoint::KeypointIn(KeyframeId keyframe) const {
  for (const auto& [kf, kp] : observations) {
    if (kf == keyframe) return kp;
  }
  return -1;
}

void LocalMap::AddKeyframe(MapKeyframe keyframe) {
  VLOC_CHECK(keyframe.id.valid()) << "keyframe without an id";
  VLOC_CHECK(keyframes_.count(keyframe.id) == 0) << "duplicate keyframe " << keyframe.id.value;
  keyframe.point_ids.assign(keyframe.features.size(), PointId());
  const KeyframeId id = keyframe.id;
  keyframes_.emplace(id, std::move(keyframe));
}

PointId LocalMap::AddPoint(const Eigen::Vector3d& point_in_odom, KeyframeId keyframe,
                           int keypoint) {
  const PointId id(next_point_id_);
  AddPointWithId(id, point_in_odom, keyframe, keypoint);
  return id;
}

void LocalMap::AddPointWithId(PointId id, const Eigen::Vector3d& point_in_odom,
                              KeyframeId keyframe, int keypoint) {
  VLOC_CHECK(id.valid() && points_.count(id) == 0) << "point id invalid or taken";
  MapKeyframe* kf = mutable_keyframe(keyframe);
  VLOC_CHECK(kf != nullptr) << "unknown keyframe " << keyframe.value;
  VLOC_CHECK(keypoint >= 0 && keypoint < static_cast<int>(kf->point_ids.size()));
  VLOC_CHECK(!kf->point_ids[keypoint].valid()) << "keypoint already has a point";
  MapPoint point;
  point.id = id;
  next_point_id_ = std::max(next_point_id_, id.value + 1);
  point.point_in_odom = point_in_odom;
  point.first_keyframe = keyframe;
  point.observations.emplace_back(keyframe, keypoint);
  point.descriptor = kf->features.descriptors.row(keypoint).clone();
  kf->point_ids[keypoint] = point.id;
  points_.emplace(id, std::move(point));
}

bool LocalMap::AddObservation(PointId point, KeyframeId keyframe, int keypoint) {
  MapPoint* p = mutable_point(point);
  MapKeyframe* kf = mutable_keyframe(keyframe);
  VLOC_CHECK(p != nullptr && kf != nullptr) << "unknown point or keyframe";
  VLOC_CHECK(keypoint >= 0 && keypoint < static_cast<int>(kf->point_ids.size()));
  if (kf->point_ids[keypoint].valid() || p->KeypointIn(keyframe) >= 0) return false;
  p->observations.emplace_back(keyframe, keypoint);
  kf->point_ids[keypoint] = point;
  return true;
}

void LocalMap::RemoveObservation(PointId point, KeyframeId keyframe) {
  MapPoint* p = mutable_point(point);
  if (p == nullptr) return;
  auto& obs = p->observations;
  for (auto it = obs.begin(); it != obs.end(); ++it) {
    if (it->first != keyframe) continue;
    if (MapKeyframe* kf = mutable_keyframe(keyframe)) kf->point_ids[it->second] = PointId();
    obs.erase(it);
    break;
  }
  if (obs.empty()) points_.erase(point);
}

void LocalMap::MergePoint(PointId drop, PointId keep) {
  MapPoint* d = mutable_point(drop);
  MapPoint* k = mutable_point(keep);
  if (d == nullptr || k == nullptr || drop == keep) return;
  for (const auto& [kf_id, kp] : d->observations) {
    MapKeyframe* kf = mutable_keyframe(kf_id);
    if (kf == nullptr) continue;
    kf->point_ids[kp] = PointId();
    if (k->KeypointIn(kf_id) < 0) {
      k->observations.emplace_back(kf_id, kp);
      kf->point_ids[kp] = keep;
    }
  }
  points_.erase(drop);
}

void LocalMap::RemovePoint(PointId point) {
  MapPoint* p = mutable_point(point);
  if (p == nullptr) return;
  for (const auto& [kf_id, kp] : p->observations) {
    if (MapKeyframe* kf = mutable_keyframe(kf_id)) kf->point_ids[kp] = PointId();
  }
  points_.erase(point);
}

void LocalMap::RemoveKeyframe(KeyframeId keyframe) {
  MapKeyframe* kf = mutable_keyframe(keyframe);
  if (kf == nullptr) return;
  const std::vector<PointId> ids = kf->point_ids;
  for (const PointId& id : ids) {
    if (id.valid()) RemoveObservation(id, keyframe);
  }
  keyframes_.erase(keyframe);
}

void LocalMap::Clear() {
  keyframes_.clear();
  points_.clear();
}

void LocalMap::UpdatePointStats(PointId point, const std::vector<float>& level_scales) {
  MapPoint* p = mutable_point(point);
  if (p == nullptr || p->observations.empty()) return;
  // Normal and distance range.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  const MapKeyframe* ref = nullptr;
  int ref_kp = -1;
  std::vector<const uchar*> descriptors;
  for (const auto& [kf_id, kp] : p->observations) {
    const MapKeyframe* kf = keyframe(kf_id);
    if (kf == nullptr) continue;
    const Eigen::Vector3d ray = p->point_in_odom - kf->CentreInOdom();
    if (ray.norm() > 0) normal += ray.normalized();
    if (kf_id == p->first_keyframe || ref == nullptr) {
      ref = kf;
      ref_kp = kp;
    }
    descriptors.push_back(kf->features.descriptors.ptr<uchar>(kp));
  }
  if (ref == nullptr) return;
  if (normal.norm() > 0) p->normal = normal.normalized();
  const double distance = (p->point_in_odom - ref->CentreInOdom()).norm();
  const int octave = ref->features.keypoints[ref_kp].octave;
  const float level_scale = level_scales.empty() ? 1.0F : level_scales[octave];
  const float top_scale = level_scales.empty() ? 1.0F : level_scales.back();
  p->max_distance_m = static_cast<float>(distance) * level_scale;
  p->min_distance_m = p->max_distance_m / top_scale;
  // Distinctive descriptor: least median Hamming distance to the others.
  const size_t n = descriptors.size();
  if (n <= 2) {
    p->descriptor = cv::Mat(1, 32, CV_8U, const_cast<uchar*>(descriptors.back())).clone();
    return;
  }
  int best_median = std::numeric_limits<int>::max();
  size_t best = 0;
  std::vector<int> row(n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) row[j] = HammingDistance(descriptors[i], descriptors[j], 32);
    std::nth_element(row.begin(), row.begin() + (n - 1) / 2, row.end());
    if (row[(n - 1) / 2] < best_median) {
      best_median = row[(n - 1) / 2];
      best = i;
    }
  }
  p->descriptor = cv::Mat(1, 32, CV_8U, const_cast<uchar*>(descriptors[best])).clone();
}

const MapKeyframe* LocalMap::keyframe(KeyframeId id) const {
  auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : &it->second;
}
MapKeyframe* LocalMap::mutable_keyframe(KeyframeId id) {
  auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : &it->second;
}
const MapPoint* LocalMap::point(PointId id) const {
  auto it = points_.find(id);
  return it == points_.end() ? nullptr : &it->second;
}
MapPoint* LocalMap::mutable_point(PointId id) {
  auto it = points_.find(id);
  return it == points_.end() ? nullptr : &it->second;
}

std::vector<std::pair<KeyframeId, int>> LocalMap::Covisible(KeyframeId id, int min_shared,
                                                            size_t max_count) const {
  std::vector<std::pair<KeyframeId, int>> out;
  const MapKeyframe* kf = keyframe(id);
  if (kf == nullptr) return out;
  std::map<KeyframeId, int> counts;
  for (const PointId& pid : kf->point_ids) {
    if (!pid.valid()) continue;
    const MapPoint* p = point(pid);
    if (p == nullptr) continue;
    for (const auto& [other, kp] : p->observations) {
      if (other != id) ++counts[other];
    }
  }
  for (const auto& [other, n] : counts) {
    if (n >= min_shared) out.emplace_back(other, n);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  if (out.size() > max_count) out.resize(max_count);
  return out;
}

int LocalMapSnapshot::IndexOf(PointId id) const {
  auto it = index.find(id);
  return it == index.end() ? -1 : it->second;
}

std::shared_ptr<LocalMapSnapshot> MakeSnapshot(const LocalMap& map, uint64_t map_epoch,
                                                     KeyframeId newest_keyframe) {
  auto snapshot = std::make_shared<LocalMapSnapshot>();
  snapshot->map_epoch = map_epoch;
  snapshot->newest_keyframe = newest_keyframe;
  snapshot->points.reserve(map.points().size());
  snapshot->descriptors.create(static_cast<int>(map.points().size()), 32, CV_8U);
  int row = 0;
  for (const auto& [id, p] : map.points()) {
    SnapshotPoint sp;
    sp.id = id;
    sp.point_in_odom = p.point_in_odom;
    sp.normal = p.normal;
    sp.min_distance_m = p.min_distance_m;
    sp.max_distance_m = p.max_distance_m;
    sp.num_observations = p.NumObservations();
    snapshot->points.push_back(sp);
    p.descriptor.copyTo(snapshot->descriptors.row(row));
    snapshot->index.emplace(id, row);
    ++row;
  }
  if (const MapKeyframe* newest = map.keyframe(newest_keyframe)) {
    const int min_observations = map.keyframes().size() > 2 ? 2 : 1;
    for (const PointId& id : newest->point_ids) {
      const MapPoint* p = id.valid() ? map.point(id) : nullptr;
      if (p != nullptr && p->NumObservations() >= min_observations) {
        ++snapshot->newest_keyframe_points;
      }
    }
  }
  for (const auto& [id, kf] : map.keyframes()) {
    snapshot->keyframe_poses.emplace_back(id, kf.cam_from_odom);
  }
  return snapshot;
}

}  // namespace vloc::tracking
