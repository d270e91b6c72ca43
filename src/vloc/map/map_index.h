#pragma once

// Queries the localizer makes against a prior map, answered fast:
//   - keyframes near a position (a k-d tree over keyframe centres, nanoflann);
//   - keyframes that share points with a keyframe (covisibility, counted once at construction);
//   - map points a camera can see: points of the keyframes near it and of their covisible ones,
//     in front of the camera, inside the image, within the distance range and viewing cone they
//     were mapped from (paper Sec. III-C: candidate points filtered by viewing angle);
//   - the top-k keyframes by global descriptor (cosine similarity as one matrix product).
// The index refers to the map it was built from, which must outlive it and not change.

#include <Eigen/Core>
#include <memory>
#include <utility>
#include <vector>

#include "vloc/map/prior_map.h"

namespace vloc {

struct VisibilityOptions {
  double search_radius_m = 15.0;      // keyframes whose centre is this close to the camera
  size_t max_keyframes = 10;          // nearest keyframes used as seeds
  size_t covisible_per_keyframe = 5;  // strongest covisible keyframes added per seed
  double max_viewing_angle_deg = 60;  // between the mapped mean direction and the query ray
  double distance_margin = 0.5;       // accepted distances [min / (1 + m), max * (1 + m)]
  double image_margin_px = 0;
  Status Validate() const;
};

struct RetrievedKeyframe {
  MapKeyframeId id;
  float similarity = 0;  // cosine of the global descriptors
};

class MapIndex {
 public:
  explicit MapIndex(const PriorMap& map);
  ~MapIndex();
  MapIndex(MapIndex&&) noexcept;
  MapIndex& operator=(MapIndex&&) = delete;
  MapIndex(const MapIndex&) = delete;

  // Up to max_count keyframes whose centre lies within radius_m of position_in_map, nearest first.
  std::vector<MapKeyframeId> KeyframesNear(const Eigen::Vector3d& position_in_map, double radius_m,
                                           size_t max_count) const;

  // Keyframes sharing points with `id`, most shared first, with the count; at most max_count.
  std::vector<std::pair<MapKeyframeId, int>> CovisibleKeyframes(MapKeyframeId id,
                                                                size_t max_count) const;

  // Indices into map.points() of points that a camera with this pose and model can see.
  std::vector<int> PointsVisibleFrom(const Rigid3d& cam_from_map, const Camera& camera,
                                     const VisibilityOptions& options = {}) const;

  // The k keyframes whose global descriptor is most similar to `query`, most similar first, by
  // cosine similarity (one matrix product over the keyframes' descriptors). The query must be
  // computed with the map's model (ComputeGlobalDescriptor(map.global_descriptor_model(), ...)),
  // so that it has the keyframes' length; keyframes without a descriptor are skipped. Empty when
  // the query has the wrong length.
  std::vector<RetrievedKeyframe> Retrieve(const std::vector<float>& query, size_t k) const;

 private:
  struct KdTree;
  const PriorMap& map_;
  std::unique_ptr<KdTree> tree_;
  // covisibility_[keyframe index]: (other keyframe index, shared points), most shared first.
  std::vector<std::vector<std::pair<size_t, int>>> covisibility_;
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> global_descriptors_;
  std::vector<size_t> global_rows_;  // keyframe index of each row
};

}  // namespace vloc
