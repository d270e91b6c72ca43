#include "vloc/tracking/local_mapper.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "vloc/matching/descriptor_matcher.h"
#include "vloc/util/timer.h"

namespace vloc::tracking {

Status LocalMapperOptions::Validate() const {
  if (min_new_points < 0 || covisible_keyframes < 1 || min_shared_points < 1) {
    return InvalidArgument("mapper: need min_new_points >= 0, covisible_keyframes >= 1, "
                           "min_shared_points >= 1");
  }
  if (!(search_radius_px > 0.0F) || max_descriptor_bits <= 0) {
    return InvalidArgument("mapper: search_radius_px and max_descriptor_bits must be > 0");
  }
  if (max_keyframes < 2) return InvalidArgument("mapper: max_keyframes must be >= 2");
  if (max_fixed_keyframes < 0) return InvalidArgument("mapper: max_fixed_keyframes must be >= 0");
  if (!(redundant_fraction > 0.0 && redundant_fraction <= 1.0)) {
    return InvalidArgument("mapper: redundant_fraction must be in (0, 1]");
  }
  return bundle.Validate();
}

Eigen::Vector3d LocalMapper::PointInCamera(const MapKeyframe& keyframe, int keypoint) const {
  const Keypoint& kp = keyframe.features.keypoints[keypoint];
  const double depth = keyframe.depth_m[keypoint];
  const auto& k = camera_.intrinsics;
  return {(kp.x - k.cx) * depth / k.fx, (kp.y - k.cy) * depth / k.fy, depth};
}

LocalMapper::LocalMapper(const LocalMapperOptions& options, const TrackingCamera& camera,
                         std::vector<float> level_scales)
    : options_(options), camera_(camera), level_scales_(std::move(level_scales)) {
  if (level_scales_.empty()) level_scales_.push_back(1.0F);
}

std::shared_ptr<const LocalMapSnapshot> LocalMapper::Snapshot() const {
  std::shared_ptr<LocalMapSnapshot> snapshot = MakeSnapshot(map_, map_epoch_, newest_);
  snapshot->odom_from_map = odom_from_map_;
  snapshot->odom_from_map_generation = odom_from_map_generation_;
  return snapshot;
}

int LocalMapper::AddAlignment(KeyframeAlignment alignment) {
  if (alignment.reset_odom_from_map) {
    odom_from_map_ = *alignment.reset_odom_from_map;
    ++odom_from_map_generation_;
    prior_map_observations_.clear();
    alignment.reset_odom_from_map.reset();
  }
  if (!odom_from_map_ || alignment.observations.empty() || !alignment.keyframe.valid()) return 0;
  if (newest_ < alignment.keyframe) {
    // The aligner was faster than this mapper: the keyframe is still in its queue. Its
    // observations join it when it is inserted.
    waiting_alignments_[alignment.keyframe] = std::move(alignment.observations);
    return 0;
  }
  if (map_.keyframe(alignment.keyframe) == nullptr) return 0;  // culled or gone with a new map
  const int n = static_cast<int>(alignment.observations.size());
  prior_map_observations_[alignment.keyframe] = std::move(alignment.observations);
  return n;
}

std::vector<KeyframePose> LocalMapper::AllKeyframePoses() const {
  std::map<KeyframeId, KeyframePose> all = retired_;
  for (const auto& [id, kf] : map_.keyframes()) {
    all[id] = KeyframePose{id, kf.timestamp_s, kf.cam_from_odom, false};
  }
  std::vector<KeyframePose> out;
  out.reserve(all.size());
  for (const auto& [id, pose] : all) out.push_back(pose);
  return out;
}

void LocalMapper::Retire(KeyframeId id, bool culled) {
  const MapKeyframe* kf = map_.keyframe(id);
  if (kf == nullptr) return;
  if (keep_retired_) retired_[id] = KeyframePose{id, kf->timestamp_s, kf->cam_from_odom, culled};
  map_.RemoveKeyframe(id);
  prior_map_observations_.erase(id);
}

MapperStats LocalMapper::Process(KeyframeRequest request,
                                 const std::atomic<bool>* abort_bundle) {
  Stopwatch total;
  MapperStats stats;
  if (request.starts_new_map) {
    std::vector<KeyframeId> ids;
    for (const auto& [id, kf] : map_.keyframes()) ids.push_back(id);
    for (const KeyframeId id : ids) Retire(id, false);
    map_.Clear();
    recent_points_.clear();
    recent_created_at_.clear();
    map_epoch_ = request.map_epoch;
    oldest_of_map_ = request.id;
  } else if (request.map_epoch != map_epoch_) {
    return stats;  // a keyframe of a map that has been replaced
  }
  ++keyframes_processed_;
  constexpr int64_t kMergeMemoryKeyframes = 50;
  merged_.ForgetBefore(keyframes_processed_ - kMergeMemoryKeyframes);
  TrackingFrame& frame = request.frame;
  MapKeyframe kf;
  kf.id = request.id;
  kf.frame_index = frame.index;
  kf.timestamp_s = frame.timestamp_s;
  kf.cam_from_odom = frame.cam_from_odom;
  kf.features = std::move(frame.features);
  kf.right_u = std::move(frame.right_u);
  kf.depth_m = std::move(frame.depth_m);
  kf.grid = frame.grid;
  kf.detected_pixels = std::move(frame.detected_pixels);
  const KeyframeId id = kf.id;
  map_.AddKeyframe(std::move(kf));
  newest_ = id;
  if (auto waiting = waiting_alignments_.find(id); waiting != waiting_alignments_.end()) {
    if (odom_from_map_) prior_map_observations_[id] = std::move(waiting->second);
  }
  waiting_alignments_.erase(waiting_alignments_.begin(), waiting_alignments_.upper_bound(id));
  if (!oldest_of_map_.valid()) oldest_of_map_ = id;
  std::vector<char> is_new(frame.point_ids.size(), 0);
  for (const int i : request.new_point_keypoints) {
    if (i >= 0 && i < static_cast<int>(is_new.size())) is_new[i] = 1;
  }
  const MapKeyframe& inserted = *map_.keyframe(id);
  const Rigid3d odom_from_cam = inserted.cam_from_odom.Inverse();
  for (size_t i = 0; i < frame.point_ids.size(); ++i) {
    PointId pid = frame.point_ids[i];
    if (!pid.valid()) continue;
    pid = merged_.Resolve(pid);  // merged into another point since tracking saw it
    if (is_new[i] && inserted.depth_m[i] > 0.0F && map_.point(pid) == nullptr) {
      map_.AddPointWithId(pid, odom_from_cam * PointInCamera(inserted, static_cast<int>(i)), id,
                          static_cast<int>(i));
      map_.UpdatePointStats(pid, level_scales_);
      recent_points_.push_back(pid);
      recent_created_at_[pid] = id;
      ++stats.new_points;
      continue;
    }
    if (map_.point(pid) == nullptr) continue;  // culled in the meantime
    if (map_.AddObservation(pid, id, static_cast<int>(i))) {
      map_.UpdatePointStats(pid, level_scales_);
    }
  }
  if (!request.tracker_chose_new_points) stats.new_points = CreatePoints(*map_.keyframe(id));
  stats.new_observations = AssociateWithNeighbours(id);
  stats.culled_points = CullRecentPoints(id);
  RunLocalBundle(id, abort_bundle, &stats);
  if (options_.cull_keyframes) stats.culled_keyframes = CullKeyframes(id);
  while (static_cast<int>(map_.keyframes().size()) > options_.max_keyframes) {
    const KeyframeId oldest = map_.keyframes().begin()->first;
    Retire(oldest, false);
    oldest_of_map_ = map_.keyframes().begin()->first;
  }
  stats.total_ms = total.ElapsedMs();
  return stats;
}

int LocalMapper::CreatePoints(const MapKeyframe& keyframe) {
  std::vector<std::pair<float, int>> by_depth;
  for (size_t i = 0; i < keyframe.features.size(); ++i) {
    if (keyframe.depth_m[i] > 0.0F && !keyframe.point_ids[i].valid()) {
      by_depth.emplace_back(keyframe.depth_m[i], static_cast<int>(i));
    }
  }
  std::sort(by_depth.begin(), by_depth.end());
  const Rigid3d odom_from_cam = keyframe.cam_from_odom.Inverse();
  const KeyframeId id = keyframe.id;
  int created = 0;
  for (const auto& [depth, i] : by_depth) {
    if (depth > camera_.close_depth_m && created >= options_.min_new_points) break;
    const PointId pid = map_.AddPoint(odom_from_cam * PointInCamera(keyframe, i), id, i);
    map_.UpdatePointStats(pid, level_scales_);
    recent_points_.push_back(pid);
    recent_created_at_[pid] = id;
    ++created;
  }
  return created;
}

void MergedPoints::Add(PointId dropped, PointId kept, int64_t keyframe) {
  into_[dropped] = kept;
  order_.emplace_back(keyframe, dropped);
}

PointId MergedPoints::Resolve(PointId id) const {
  for (auto it = into_.find(id); it != into_.end(); it = into_.find(id)) id = it->second;
  return id;
}

void MergedPoints::ForgetBefore(int64_t keyframe) {
  while (!order_.empty() && order_.front().first < keyframe) {
    into_.erase(order_.front().second);
    order_.pop_front();
  }
}

namespace {

// Projects `points` into keyframe `target` and adds an observation at the free keypoint of least
// descriptor distance near the projection. Returns the number added.
int AssociateInto(LocalMap* map, const std::vector<PointId>& points, KeyframeId target,
                  const TrackingCamera& camera, const std::vector<float>& level_scales,
                  float radius_px, int max_bits, bool fuse, int64_t keyframe,
                  MergedPoints* merged) {
  const MapKeyframe* kf = map->keyframe(target);
  if (kf == nullptr) return 0;
  const Eigen::Vector3d centre = kf->CentreInOdom();
  const auto& k = camera.intrinsics;
  const int levels = static_cast<int>(level_scales.size());
  const float log_scale = levels > 1 ? std::log(level_scales[1]) : 1.0F;
  std::vector<int> candidates;
  std::vector<std::pair<PointId, int>> to_add;
  std::vector<std::pair<PointId, PointId>> to_merge;  // (point, the keypoint's point)
  std::set<int> taken;
  for (const PointId pid : points) {
    const MapPoint* p = map->point(pid);
    if (p == nullptr || p->KeypointIn(target) >= 0) continue;
    const Eigen::Vector3d in_cam = kf->cam_from_odom * p->point_in_odom;
    if (in_cam.z() <= 1e-3) continue;
    const double u = k.fx * in_cam.x() / in_cam.z() + k.cx;
    const double v = k.fy * in_cam.y() / in_cam.z() + k.cy;
    if (u < 0 || v < 0 || u > camera.width - 1 || v > camera.height - 1) continue;
    const Eigen::Vector3d ray = p->point_in_odom - centre;
    const double distance = ray.norm();
    if (p->max_distance_m > 0.0F &&
        (distance < 0.8 * p->min_distance_m || distance > 1.2 * p->max_distance_m)) {
      continue;
    }
    if (ray.dot(p->normal) < 0.5 * distance) continue;
    int octave = 0;
    if (p->max_distance_m > 0.0F && levels > 1) {
      octave = static_cast<int>(std::ceil(std::log(p->max_distance_m / distance) / log_scale));
      octave = std::clamp(octave, 0, levels - 1);
    }
    kf->grid->Query(static_cast<float>(u), static_cast<float>(v),
                    radius_px * level_scales[octave], octave - 1, octave + 1, &candidates);
    int best_bits = max_bits + 1;
    int best = -1;
    const double ur = u - k.fx * k.baseline_m / in_cam.z();
    for (const int c : candidates) {
      if (taken.count(c) > 0 || kf->point_ids[c] == pid) continue;
      if (kf->point_ids[c].valid() && !fuse) continue;
      // Reprojection test as ORB-SLAM's Fuse: chi-square 95 % of (u, v[, u_right]) at the
      // keypoint's octave sigma, so that depth must agree too.
      const Keypoint& key = kf->features.keypoints[c];
      const double du = u - key.x;
      const double dv = v - key.y;
      double e2 = du * du + dv * dv;
      double chi2 = 5.991;
      if (kf->depth_m[c] > 0.0F) {
        const double dr = ur - kf->right_u[c];
        e2 += dr * dr;
        chi2 = 7.815;
      }
      if (e2 > chi2 * key.scale * key.scale) continue;
      const int bits = HammingDistance(p->descriptor.ptr<uchar>(),
                                       kf->features.descriptors.ptr<uchar>(c), 32);
      if (bits < best_bits) {
        best_bits = bits;
        best = c;
      }
    }
    if (best < 0) continue;
    taken.insert(best);
    if (kf->point_ids[best].valid()) {
      to_merge.emplace_back(pid, kf->point_ids[best]);
    } else {
      to_add.emplace_back(pid, best);
    }
  }
  int added = 0;
  for (const auto& [pid, kp] : to_add) {
    if (map->AddObservation(pid, target, kp)) {
      map->UpdatePointStats(pid, level_scales);
      ++added;
    }
  }
  // A keypoint that already has a point: the two are one point; the one with fewer observations
  // goes (ORB-SLAM's Fuse).
  for (const auto& [a, b] : to_merge) {
    const MapPoint* pa = map->point(a);
    const MapPoint* pb = map->point(b);
    if (pa == nullptr || pb == nullptr || a == b) continue;
    const bool keep_a = pa->NumObservations() > pb->NumObservations();
    const PointId keep = keep_a ? a : b;
    const PointId drop = keep_a ? b : a;
    map->MergePoint(drop, keep);
    if (merged != nullptr) merged->Add(drop, keep, keyframe);
    map->UpdatePointStats(keep, level_scales);
    ++added;
  }
  return added;
}

std::vector<PointId> PointsOf(const MapKeyframe& kf) {
  std::vector<PointId> ids;
  for (const PointId& id : kf.point_ids) {
    if (id.valid()) ids.push_back(id);
  }
  return ids;
}

}  // namespace

int LocalMapper::AssociateWithNeighbours(KeyframeId id) {
  std::vector<KeyframeId> neighbours;
  for (const auto& [nb, n] : map_.Covisible(id, 1, options_.covisible_keyframes)) {
    neighbours.push_back(nb);
  }
  int added = 0;
  const std::vector<PointId> own = PointsOf(*map_.keyframe(id));
  for (const KeyframeId nb : neighbours) {
    added += AssociateInto(&map_, own, nb, camera_, level_scales_, options_.search_radius_px,
                           options_.max_descriptor_bits, options_.fuse_duplicates,
                           keyframes_processed_, &merged_);
  }
  for (const KeyframeId nb : neighbours) {
    const MapKeyframe* other = map_.keyframe(nb);
    if (other == nullptr) continue;
    added += AssociateInto(&map_, PointsOf(*other), id, camera_, level_scales_,
                           options_.search_radius_px, options_.max_descriptor_bits,
                           options_.fuse_duplicates, keyframes_processed_, &merged_);
  }
  return added;
}

int LocalMapper::CullRecentPoints(KeyframeId id) {
  int culled = 0;
  std::vector<PointId> keep;
  for (const PointId pid : recent_points_) {
    const MapPoint* p = map_.point(pid);
    if (p == nullptr) {
      recent_created_at_.erase(pid);
      continue;
    }
    // Keyframes inserted since the point's creation (ids grow with insertion order).
    int age = 0;
    const KeyframeId created = recent_created_at_[pid];
    for (auto it = map_.keyframes().upper_bound(created); it != map_.keyframes().end(); ++it) {
      ++age;
      if (it->first == id) break;
    }
    if (age >= 2 && p->NumObservations() < 2) {
      map_.RemovePoint(pid);
      recent_created_at_.erase(pid);
      ++culled;
    } else if (age >= 3) {
      recent_created_at_.erase(pid);
    } else {
      keep.push_back(pid);
    }
  }
  recent_points_ = std::move(keep);
  return culled;
}

void LocalMapper::RunLocalBundle(KeyframeId id, const std::atomic<bool>* abort,
                                 MapperStats* stats) {
  if (map_.keyframes().size() < 2) return;
  Stopwatch watch;
  std::vector<KeyframeId> free_ids = {id};
  for (const auto& [nb, n] : map_.Covisible(id, 1, options_.covisible_keyframes)) {
    free_ids.push_back(nb);
  }
  std::map<KeyframeId, int> kf_index;
  optim::BundleProblem problem;
  problem.intrinsics = camera_.intrinsics;
  for (const KeyframeId kid : free_ids) {
    kf_index[kid] = static_cast<int>(problem.keyframes.size());
    problem.keyframes.push_back({map_.keyframe(kid)->cam_from_odom, kid == oldest_of_map_});
  }
  std::map<PointId, int> point_index;
  std::vector<PointId> point_ids;
  for (const KeyframeId kid : free_ids) {
    for (const PointId pid : map_.keyframe(kid)->point_ids) {
      if (!pid.valid() || point_index.count(pid) > 0) continue;
      point_index[pid] = static_cast<int>(point_ids.size());
      point_ids.push_back(pid);
      problem.points.push_back({map_.point(pid)->point_in_odom, false});
    }
  }
  // Keyframes outside the window that observe its points are fixed; only the
  // max_fixed_keyframes of them that observe the most points take part (in a small room every
  // keyframe sees the window's points, and their observations would make the cost grow with the
  // map instead of the window).
  std::map<KeyframeId, int> outside;
  for (const PointId pid : point_ids) {
    for (const auto& [kid, kp] : map_.point(pid)->observations) {
      if (kf_index.count(kid) == 0) ++outside[kid];
    }
  }
  std::vector<std::pair<int, KeyframeId>> by_count;
  for (const auto& [kid, n] : outside) by_count.emplace_back(-n, kid);
  std::sort(by_count.begin(), by_count.end());
  if (static_cast<int>(by_count.size()) > options_.max_fixed_keyframes) {
    by_count.resize(options_.max_fixed_keyframes);
  }
  for (const auto& [n, kid] : by_count) {
    kf_index[kid] = static_cast<int>(problem.keyframes.size());
    problem.keyframes.push_back({map_.keyframe(kid)->cam_from_odom, true});
  }
  // A free keyframe that shares fewer than min_shared_points of its points with the others of
  // the problem (tracked mostly on the last frame's depth points: a stale or lost local map) is
  // held at its tracked pose: with a handful of links, its block of new points and pose would
  // float against the rest (seen on the test world as 0.5-1 m jumps of single keyframes).
  for (const KeyframeId kid : free_ids) {
    const MapKeyframe* kf = map_.keyframe(kid);
    int shared = 0;
    for (const PointId pid : kf->point_ids) {
      if (!pid.valid()) continue;
      for (const auto& [other, kp] : map_.point(pid)->observations) {
        if (other != kid && kf_index.count(other) > 0) {
          ++shared;
          break;
        }
      }
      if (shared >= options_.min_shared_points) break;
    }
    if (shared < options_.min_shared_points) problem.keyframes[kf_index[kid]].fixed = true;
  }
  std::vector<std::pair<PointId, KeyframeId>> observation_keys;
  // A point with one observation in the problem constrains no pose: the solve would only move it
  // onto that observation. It stays out (a third of the points on fr1_rpy: the newest
  // keyframes' depth points) and moves with its keyframe afterwards.
  std::vector<std::pair<int, KeyframeId>> single;  // (point index, its keyframe)
  bool any_fixed = false;
  for (size_t pi = 0; pi < point_ids.size(); ++pi) {
    const MapPoint* p = map_.point(point_ids[pi]);
    int in_problem = 0;
    KeyframeId only;
    for (const auto& [kid, kp] : p->observations) {
      if (kf_index.count(kid) > 0) {
        ++in_problem;
        only = kid;
      }
    }
    if (in_problem == 1) {
      single.emplace_back(static_cast<int>(pi), only);
      continue;
    }
    for (const auto& [kid, kp] : p->observations) {
      auto it = kf_index.find(kid);
      if (it == kf_index.end()) continue;  // beyond max_fixed_keyframes
      const MapKeyframe* kf = map_.keyframe(kid);
      optim::BundleObservation obs;
      obs.keyframe = it->second;
      obs.point = static_cast<int>(pi);
      const Keypoint& key = kf->features.keypoints[kp];
      obs.observation.pixel = Eigen::Vector2d(key.x, key.y);
      obs.observation.right_u = kf->depth_m[kp] > 0.0F ? kf->right_u[kp] : -1.0;
      obs.observation.sigma_px = key.scale;
      problem.observations.push_back(obs);
      observation_keys.emplace_back(point_ids[pi], kid);
    }
  }
  for (const auto& kf : problem.keyframes) any_fixed = any_fixed || kf.fixed;
  // No fixed keyframe (a young map): the oldest of the window pins the gauge.
  if (!any_fixed) problem.keyframes[kf_index.begin()->second].fixed = true;
  // The hierarchical term (DESIGN.md's formula): the prior-map associations of the free
  // keyframes, and those of the newest aligned keyframe wherever it is (joining as a fixed
  // keyframe when it is outside the window). Older fixed keyframes' associations stay out: they
  // hold odom_from_map at the drift of an older part of the trajectory (on the test world at
  // night the output's error then grew with the distance from the first alignment, 0.6 m after
  // 5 s). Without the newest one, a keyframe aligned after it had left the window (the aligner
  // is a few frames behind; at a corner the window turns over fast) never reached
  // odom_from_map: on the 600 m drive corrections of 0.5 m stood for 8 s.
  std::vector<std::pair<KeyframeId, int>> map_observation_keys;  // (keyframe, index in its list)
  if (odom_from_map_ && !prior_map_observations_.empty()) {
    const KeyframeId newest_aligned = prior_map_observations_.rbegin()->first;
    if (kf_index.count(newest_aligned) == 0) {
      kf_index[newest_aligned] = static_cast<int>(problem.keyframes.size());
      problem.keyframes.push_back({map_.keyframe(newest_aligned)->cam_from_odom, true});
    }
    for (const auto& [kid, index] : kf_index) {
      if (problem.keyframes[index].fixed && kid != newest_aligned) continue;
      auto it = prior_map_observations_.find(kid);
      if (it == prior_map_observations_.end()) continue;
      for (size_t o = 0; o < it->second.size(); ++o) {
        const PriorMapObservation& pm = it->second[o];
        optim::MapObservation m;
        m.keyframe = index;
        m.point_in_map = pm.point_in_map;
        m.observation.pixel = pm.pixel;
        m.observation.sigma_px = pm.sigma_px;
        problem.map_observations.push_back(m);
        map_observation_keys.emplace_back(kid, static_cast<int>(o));
      }
    }
    if (!problem.map_observations.empty()) {
      problem.odom_from_map = *odom_from_map_;
      problem.prior_anchor_from_odom = map_.keyframe(id)->cam_from_odom;  // the newest keyframe
    }
  }
  stats->prior_map_observations = static_cast<int>(problem.map_observations.size());
  optim::BundleOptions bundle_options = options_.bundle;
  bundle_options.abort = abort;
  const optim::BundleResult result = optim::SolveBundle(problem, bundle_options);
  stats->bundle_aborted = result.aborted;
  if (result.success) {
    stats->bundle_residuals = result.residuals;
    for (const auto& [kid, index] : kf_index) {
      if (!problem.keyframes[index].fixed) {
        map_.mutable_keyframe(kid)->cam_from_odom = result.cam_from_odom[index];
      }
    }
    for (size_t pi = 0; pi < point_ids.size(); ++pi) {
      map_.mutable_point(point_ids[pi])->point_in_odom = result.points_in_odom[pi];
    }
    for (const auto& [pi, kid] : single) {
      const int index = kf_index[kid];
      if (problem.keyframes[index].fixed) continue;
      Eigen::Vector3d& point = map_.mutable_point(point_ids[pi])->point_in_odom;
      point = result.cam_from_odom[index].Inverse() * (problem.keyframes[index].cam_from_odom * point);
    }
    for (size_t o = 0; o < observation_keys.size(); ++o) {
      if (!result.observation_inliers[o]) {
        map_.RemoveObservation(observation_keys[o].first, observation_keys[o].second);
        ++stats->bundle_outliers;
      }
    }
    for (const PointId pid : point_ids) map_.UpdatePointStats(pid, level_scales_);
    if (result.odom_from_map) odom_from_map_ = *result.odom_from_map;
    // Outlier prior-map observations leave their keyframe's list (erased from the back so that
    // the indices stay valid).
    for (size_t o = map_observation_keys.size(); o-- > 0;) {
      if (result.map_observation_inliers[o]) continue;
      std::vector<PriorMapObservation>& list =
          prior_map_observations_[map_observation_keys[o].first];
      list.erase(list.begin() + map_observation_keys[o].second);
      ++stats->prior_map_outliers;
    }
  }
  stats->local_ba_ms = watch.ElapsedMs();
}

namespace {

// Redundant keyframes (Mur-Artal, Montiel and Tardos, "ORB-SLAM", T-RO 2015, section VI-E): a
// keyframe whose close points are nearly all seen by at least kRedundantViews other keyframes
// adds nothing those do not. A view counts when its keypoint lies at most kCoarserOctaves above
// the keyframe's own, so that the other keyframes see the point at least about as finely.
constexpr int kRedundantViews = 3;
constexpr int kCoarserOctaves = 1;

// Keyframes other than `self` that see `point` at an octave <= max_octave, counted up to `enough`.
int ViewsAtOrBelowOctave(const LocalMap& map, const MapPoint& point, KeyframeId self,
                         int max_octave, int enough) {
  int views = 0;
  for (const auto& [keyframe, keypoint] : point.observations) {
    if (views >= enough) break;
    if (keyframe == self) continue;
    const MapKeyframe* other = map.keyframe(keyframe);
    if (other == nullptr) continue;
    if (other->features.keypoints[keypoint].octave <= max_octave) ++views;
  }
  return views;
}

struct PointCoverage {
  int close_points = 0;  // with a map point and a depth within close_depth_m
  int covered = 0;       // of those, seen by kRedundantViews others at a comparable scale
};

PointCoverage CoverageByOthers(const LocalMap& map, KeyframeId id, const MapKeyframe& keyframe,
                               double close_depth_m) {
  PointCoverage coverage;
  for (size_t i = 0; i < keyframe.point_ids.size(); ++i) {
    const float depth = keyframe.depth_m[i];
    if (!keyframe.point_ids[i].valid() || depth <= 0.0F || depth > close_depth_m) continue;
    ++coverage.close_points;
    const int max_octave = keyframe.features.keypoints[i].octave + kCoarserOctaves;
    const MapPoint& point = *map.point(keyframe.point_ids[i]);
    if (ViewsAtOrBelowOctave(map, point, id, max_octave, kRedundantViews) >= kRedundantViews) {
      ++coverage.covered;
    }
  }
  return coverage;
}

}  // namespace

int LocalMapper::CullKeyframes(KeyframeId id) {
  // Candidates are all keyframes covisible with the new one, not only the BA window: a redundant
  // keyframe is often not among those sharing most points with it. The map's first keyframe
  // (its origin) and keyframes holding prior-map evidence stay.
  int culled = 0;
  for (const auto& [candidate, shared] : map_.Covisible(id, 1, map_.keyframes().size())) {
    if (candidate == oldest_of_map_ || candidate == id) continue;
    if (prior_map_observations_.count(candidate) > 0) continue;
    const MapKeyframe* keyframe = map_.keyframe(candidate);
    if (keyframe == nullptr) continue;
    const PointCoverage coverage =
        CoverageByOthers(map_, candidate, *keyframe, camera_.close_depth_m);
    if (coverage.close_points > 0 &&
        coverage.covered > options_.redundant_fraction * coverage.close_points) {
      Retire(candidate, true);
      ++culled;
    }
  }
  return culled;
}

}  // namespace vloc::tracking
