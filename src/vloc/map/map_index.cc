#include "vloc/map/map_index.h"

#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>
#include <unordered_map>

namespace vloc {

// nanoflann adaptor over keyframe centres.
struct MapIndex::KdTree {
  struct Centres {
    std::vector<Eigen::Vector3d> points;
    size_t kdtree_get_point_count() const { return points.size(); }
    double kdtree_get_pt(size_t index, size_t dim) const {
      return points[index][static_cast<int>(dim)];
    }
    template <class Box>
    bool kdtree_get_bbox(Box& /*box*/) const {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Centres>,
                                                   Centres, 3>;
  Centres centres;
  std::unique_ptr<Tree> tree;
};

Status VisibilityOptions::Validate() const {
  if (!(search_radius_m > 0)) return InvalidArgument("visibility: search_radius_m must be > 0");
  if (max_keyframes == 0) return InvalidArgument("visibility: max_keyframes must be > 0");
  if (!(max_viewing_angle_deg > 0 && max_viewing_angle_deg <= 180)) {
    return InvalidArgument("visibility: max_viewing_angle_deg must be in (0, 180]");
  }
  if (!(distance_margin >= 0)) return InvalidArgument("visibility: distance_margin must be >= 0");
  return Status::Ok();
}

MapIndex::MapIndex(const PriorMap& map) : map_(map), tree_(std::make_unique<KdTree>()) {
  const auto& keyframes = map.keyframes();
  for (const MapKeyframe& k : keyframes) tree_->centres.points.push_back(k.center_in_map());
  tree_->tree = std::make_unique<KdTree::Tree>(3, tree_->centres,
                                               nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree_->tree->buildIndex();

  std::unordered_map<MapKeyframeId, size_t> index_of;
  for (size_t i = 0; i < keyframes.size(); ++i) index_of[keyframes[i].id] = i;
  std::vector<std::unordered_map<size_t, int>> shared(keyframes.size());
  for (const MapPoint& point : map.points()) {
    for (size_t a = 0; a < point.observations.size(); ++a) {
      for (size_t b = a + 1; b < point.observations.size(); ++b) {
        const size_t ka = index_of.at(point.observations[a].keyframe);
        const size_t kb = index_of.at(point.observations[b].keyframe);
        if (ka == kb) continue;
        ++shared[ka][kb];
        ++shared[kb][ka];
      }
    }
  }
  covisibility_.resize(keyframes.size());
  for (size_t i = 0; i < keyframes.size(); ++i) {
    covisibility_[i].assign(shared[i].begin(), shared[i].end());
    std::sort(covisibility_[i].begin(), covisibility_[i].end(), [](const auto& a, const auto& b) {
      return a.second != b.second ? a.second > b.second : a.first < b.first;
    });
  }

  size_t dim = 0;
  for (const MapKeyframe& k : keyframes) dim = std::max(dim, k.global_descriptor.size());
  for (size_t i = 0; i < keyframes.size(); ++i) {
    if (dim > 0 && keyframes[i].global_descriptor.size() == dim) global_rows_.push_back(i);
  }
  global_descriptors_.resize(static_cast<Eigen::Index>(global_rows_.size()),
                             static_cast<Eigen::Index>(dim));
  for (size_t r = 0; r < global_rows_.size(); ++r) {
    const std::vector<float>& d = keyframes[global_rows_[r]].global_descriptor;
    global_descriptors_.row(static_cast<Eigen::Index>(r)) =
        Eigen::Map<const Eigen::RowVectorXf>(d.data(), static_cast<Eigen::Index>(dim));
  }
}

MapIndex::~MapIndex() = default;
MapIndex::MapIndex(MapIndex&&) noexcept = default;

std::vector<MapKeyframeId> MapIndex::KeyframesNear(const Eigen::Vector3d& position_in_map,
                                                   double radius_m, size_t max_count) const {
  std::vector<MapKeyframeId> result;
  if (map_.keyframes().empty() || max_count == 0) return result;
  std::vector<std::pair<unsigned int, double>> matches;  // nanoflann 1.4 index type
  nanoflann::SearchParams params;
  params.sorted = true;
  tree_->tree->radiusSearch(position_in_map.data(), radius_m * radius_m, matches, params);
  for (size_t i = 0; i < matches.size() && result.size() < max_count; ++i) {
    result.push_back(map_.keyframes()[matches[i].first].id);
  }
  return result;
}

std::vector<std::pair<MapKeyframeId, int>> MapIndex::CovisibleKeyframes(MapKeyframeId id,
                                                                        size_t max_count) const {
  std::vector<std::pair<MapKeyframeId, int>> result;
  const MapKeyframe* keyframe = map_.FindKeyframe(id);
  if (keyframe == nullptr) return result;
  const size_t index = static_cast<size_t>(keyframe - map_.keyframes().data());
  for (const auto& [other, count] : covisibility_[index]) {
    if (result.size() >= max_count) break;
    result.emplace_back(map_.keyframes()[other].id, count);
  }
  return result;
}

std::vector<int> MapIndex::PointsVisibleFrom(const Rigid3d& cam_from_map, const Camera& camera,
                                             const VisibilityOptions& options) const {
  VLOC_CHECK(options.Validate().ok()) << options.Validate().ToString();
  const Rigid3d map_from_cam = cam_from_map.Inverse();
  const Eigen::Vector3d center = map_from_cam.translation;
  std::vector<char> seed(map_.keyframes().size(), 0);
  std::vector<size_t> keyframes;
  for (MapKeyframeId id : KeyframesNear(center, options.search_radius_m, options.max_keyframes)) {
    const size_t index = static_cast<size_t>(map_.FindKeyframe(id) - map_.keyframes().data());
    if (!seed[index]) keyframes.push_back(index);
    seed[index] = 1;
    for (size_t c = 0; c < covisibility_[index].size() && c < options.covisible_per_keyframe; ++c) {
      const size_t other = covisibility_[index][c].first;
      if (!seed[other]) keyframes.push_back(other);
      seed[other] = 1;
    }
  }
  const double cos_limit = std::cos(options.max_viewing_angle_deg * M_PI / 180.0);
  std::vector<char> taken(map_.points().size(), 0);
  std::vector<int> visible;
  for (size_t k : keyframes) {
    for (MapPointId point_id : map_.keyframes()[k].point_ids) {
      if (!point_id.valid()) continue;
      const int index = map_.PointIndex(point_id);
      if (index < 0 || taken[static_cast<size_t>(index)]) continue;
      taken[static_cast<size_t>(index)] = 1;
      const MapPoint& point = map_.points()[static_cast<size_t>(index)];
      const Eigen::Vector3d to_camera = center - point.position_in_map;
      const double distance = to_camera.norm();
      if (point.max_distance_m > 0 &&
          (distance < point.min_distance_m / (1 + options.distance_margin) ||
           distance > point.max_distance_m * (1 + options.distance_margin))) {
        continue;
      }
      if (to_camera.dot(point.mean_viewing_direction.cast<double>()) < cos_limit * distance) {
        continue;
      }
      Eigen::Vector2d pixel;
      if (camera.Project(cam_from_map * point.position_in_map, &pixel) !=
              ProjectionStatus::kSuccessful ||
          !camera.IsInside(pixel, options.image_margin_px)) {
        continue;
      }
      visible.push_back(index);
    }
  }
  std::sort(visible.begin(), visible.end());
  return visible;
}

std::vector<RetrievedKeyframe> MapIndex::Retrieve(const std::vector<float>& query, size_t k) const {
  std::vector<RetrievedKeyframe> result;
  if (global_rows_.empty() ||
      static_cast<Eigen::Index>(query.size()) != global_descriptors_.cols()) {
    return result;
  }
  const Eigen::VectorXf similarities =
      global_descriptors_ *
      Eigen::Map<const Eigen::VectorXf>(query.data(), static_cast<Eigen::Index>(query.size()));
  std::vector<size_t> order(global_rows_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const size_t count = std::min(k, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(count), order.end(),
                    [&](size_t a, size_t b) {
                      return similarities[static_cast<Eigen::Index>(a)] >
                             similarities[static_cast<Eigen::Index>(b)];
                    });
  for (size_t i = 0; i < count; ++i) {
    result.push_back({map_.keyframes()[global_rows_[order[i]]].id,
                      similarities[static_cast<Eigen::Index>(order[i])]});
  }
  return result;
}

}  // namespace vloc
