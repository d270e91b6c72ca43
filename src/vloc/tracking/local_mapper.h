#pragma once

// The local mapper's algorithm, one keyframe at a time, as a plain class a test can drive on one
// thread (the pipeline runs it on its own thread). Per keyframe (ORB-SLAM's LocalMapping, with
// stereo/RGB-D points, Mur-Artal and Tardos, T-RO 2017):
//   1. insert the keyframe with the associations tracking found (points that were removed in the
//      meantime are skipped);
//   2. new points from stereo/depth for keypoints without one: those the tracker chose, or all
//      within close_depth_m and the nearest ones up to min_new_points;
//   3. multi-view association: the keyframe's points are projected into its covisible keyframes
//      and matched to their keypoints (descriptor distance and a chi-square test of the
//      reprojection, depth included), and theirs into it (paper Sec. III-D: "each keypoint is
//      matched with the corresponding keypoints in adjacent frames"); a keypoint that has
//      another point merges the two (fuse_duplicates);
//   4. culling of recent points seen by fewer than two keyframes two keyframes after creation;
//   5. local BA (optim/bundle_adjustment.h; paper eq. 4-5 for the points, with the window's
//      poses): the keyframe and its covisible keyframes are free, other keyframes observing their
//      points are fixed, and the oldest keyframe of a map is always fixed (it pins the odom
//      frame), as is a window keyframe sharing fewer than min_shared_points of its points with
//      the others; outlier observations are removed;
//      With prior-map associations (the localizer's aligner, AddAlignment) the BA is the
//      hierarchical one of the paper (Sec. III-E, DESIGN.md's formula): the window's keyframes
//      that hold associations add reprojection terms of the prior map's points through
//      cam_j_from_odom * odom_from_map * point_in_map, and odom_from_map is optimised with them
//      under a weak prior on its previous value; the keyframe poses move with that evidence;
//   6. culling of redundant keyframes among all covisible ones of the new keyframe (90 % of
//      their close points seen by >= 3 other keyframes at most one octave coarser), and of
//      keyframes beyond the window size (oldest first).

#include <atomic>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "vloc/optim/bundle_adjustment.h"
#include "vloc/tracking/local_map.h"
#include "vloc/tracking/tracking_frame.h"

namespace vloc::tracking {

// A keyframe as tracking hands it to the mapper.
struct KeyframeRequest {
  KeyframeId id;               // assigned by the tracker
  bool starts_new_map = false; // first keyframe, or the first after a tracking loss
  uint64_t map_epoch = 0;
  TrackingFrame frame;         // with cam_from_odom and point_ids of the tracked inliers
  // True: the tracker chose the keyframe's new stereo/depth points (ORB-SLAM2 creates them in
  // CreateNewKeyFrame): their keypoints are listed here and their new ids are already in
  // frame.point_ids. False (a test driving the mapper alone): the mapper chooses (step 2).
  bool tracker_chose_new_points = false;
  std::vector<int> new_point_keypoints;
};

// One 2D-3D association of a keyframe with the prior map: a learned keypoint of the keyframe
// (pixel of the tracking camera) and the prior-map point it was matched to.
struct PriorMapObservation {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector3d point_in_map = Eigen::Vector3d::Zero();
  double sigma_px = 1.0;
};

// What the aligner hands the mapper for one keyframe.
struct KeyframeAlignment {
  KeyframeId keyframe;  // keyframe ids are unique across tracking losses
  std::vector<PriorMapObservation> observations;
  // Set: odom_from_map starts anew at this value (cold start, relocalization) and the earlier
  // prior-map observations are dropped. Empty: the observations join the current estimate.
  std::optional<Rigid3d> reset_odom_from_map;
};

struct LocalMapperOptions {
  int min_new_points = 100;
  int covisible_keyframes = 10;   // neighbours for the association and the BA window
  // A keyframe of the BA window sharing fewer of its points with the others stays fixed.
  int min_shared_points = 15;
  float search_radius_px = 3.0F;  // multi-view association, octave 0
  int max_descriptor_bits = 50;   // ORB-SLAM's TH_LOW for fusing
  // A point projected onto a keypoint that has another point merges the two (ORB-SLAM's Fuse).
  bool fuse_duplicates = true;
  int max_keyframes = 200;        // window of the local map; older keyframes leave it
  int max_fixed_keyframes = 10;   // fixed keyframes of the local BA (those sharing most points)
  bool cull_keyframes = true;
  // Threaded pipeline: a keyframe arriving during a local BA stops it early (ORB-SLAM's abort
  // flag). Off by default: on the test world (a keyframe nearly every frame) the BA then hardly
  // ever finishes and the drift grows (ATE 0.06 -> 0.18 m), and on fr1_rpy it did not help.
  bool abort_bundle_for_new_keyframe = false;
  double redundant_fraction = 0.9;
  optim::BundleOptions bundle;
  Status Validate() const;
};

struct MapperStats {
  int new_points = 0;
  int new_observations = 0;  // multi-view association
  int culled_points = 0;
  int culled_keyframes = 0;
  int bundle_outliers = 0;
  double local_ba_ms = 0.0;
  bool bundle_aborted = false;
  int prior_map_observations = 0;  // in the local BA
  int prior_map_outliers = 0;      // of those, removed as outliers
  // The local BA's fit to the local map's observations at its final estimate (truncated at the
  // chi-square bounds, optim/bundle_adjustment.h); empty when no BA ran or it failed.
  optim::BundleResidualStats bundle_residuals;
  double total_ms = 0.0;
};

// Final pose of a keyframe that left the map (culled or beyond the window) or is still in it.
struct KeyframePose {
  KeyframeId id;
  double timestamp_s = 0.0;
  Rigid3d cam_from_odom;
  bool culled = false;  // removed as redundant (not a keyframe of the output)
};

// Points merged into others (ORB-SLAM's Fuse), so that a keyframe whose tracking saw a point
// before it was merged finds the point it became. Only recent merges are remembered: a keyframe
// reaches the mapper a few keyframes after the snapshot it was tracked against, and over a long
// run the merges (about 3,500 per 1,000 frames on the test world) were the mapper's one record
// that grew without bound.
class MergedPoints {
 public:
  void Add(PointId dropped, PointId kept, int64_t keyframe);
  // The point `id` became (itself when it was not merged, or merged too long ago).
  PointId Resolve(PointId id) const;
  // Forgets the merges made before `keyframe`.
  void ForgetBefore(int64_t keyframe);
  size_t size() const { return into_.size(); }

 private:
  std::map<PointId, PointId> into_;
  std::deque<std::pair<int64_t, PointId>> order_;  // (keyframe, dropped), oldest first
};

class LocalMapper {
 public:
  LocalMapper(const LocalMapperOptions& options, const TrackingCamera& camera,
              std::vector<float> level_scales);

  // `abort_bundle` (may be null): set by another thread when a newer keyframe waits; the local BA
  // then stops early (the mapper keeps up instead of refining a window that is already old).
  MapperStats Process(KeyframeRequest request, const std::atomic<bool>* abort_bundle = nullptr);

  // Attaches prior-map associations to a keyframe of the map for the following local BAs (and
  // keeps that keyframe from being culled as redundant); to a keyframe not inserted yet (the
  // aligner overtook the mapper's queue) when it is inserted. A reset takes effect even when the
  // keyframe has left the map meanwhile; the observations then do not. Returns the number of
  // observations attached now.
  int AddAlignment(KeyframeAlignment alignment);
  const std::optional<Rigid3d>& odom_from_map() const { return odom_from_map_; }

  const LocalMap& map() const { return map_; }
  const TrackingCamera& camera() const { return camera_; }
  uint64_t map_epoch() const { return map_epoch_; }
  KeyframeId newest_keyframe() const { return newest_; }
  std::shared_ptr<const LocalMapSnapshot> Snapshot() const;

  // Poses of every keyframe ever inserted: the last estimate of those that left the map, the
  // current one of those in it. Ordered by id.
  std::vector<KeyframePose> AllKeyframePoses() const;
  // false: keyframes that leave the map are forgotten, so that a long run's memory stays
  // bounded; AllKeyframePoses then holds only those in the map. Before the first keyframe.
  void KeepRetiredPoses(bool keep) { keep_retired_ = keep; }

 private:
  int CreatePoints(const MapKeyframe& keyframe);
  Eigen::Vector3d PointInCamera(const MapKeyframe& keyframe, int keypoint) const;
  int AssociateWithNeighbours(KeyframeId keyframe);
  int CullRecentPoints(KeyframeId keyframe);
  void RunLocalBundle(KeyframeId keyframe, const std::atomic<bool>* abort, MapperStats* stats);
  int CullKeyframes(KeyframeId keyframe);
  void Retire(KeyframeId keyframe, bool culled);

  LocalMapperOptions options_;
  TrackingCamera camera_;
  std::vector<float> level_scales_;
  LocalMap map_;
  uint64_t map_epoch_ = 0;
  KeyframeId newest_;
  KeyframeId oldest_of_map_;
  std::vector<PointId> recent_points_;
  std::map<PointId, KeyframeId> recent_created_at_;
  std::map<KeyframeId, KeyframePose> retired_;
  bool keep_retired_ = true;
  MergedPoints merged_;
  int64_t keyframes_processed_ = 0;
  std::optional<Rigid3d> odom_from_map_;
  uint64_t odom_from_map_generation_ = 0;
  std::map<KeyframeId, std::vector<PriorMapObservation>> prior_map_observations_;
  // Alignments of keyframes still in this mapper's queue, by keyframe.
  std::map<KeyframeId, std::vector<PriorMapObservation>> waiting_alignments_;
};

}  // namespace vloc::tracking
