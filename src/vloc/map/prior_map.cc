#include "vloc/map/prior_map.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>
#include <utility>

namespace vloc {
namespace {

int DescriptorCvType(DescriptorType type) {
  return type == DescriptorType::kFloat ? CV_32F : CV_8U;
}

}  // namespace

PriorMap::PriorMap(MapMetadata metadata) : metadata_(std::move(metadata)) {
  descriptors_ = cv::Mat(0, metadata_.descriptor_dim, DescriptorCvType(metadata_.descriptor_type));
}

Status PriorMap::AddKeyframe(MapKeyframe keyframe) {
  if (!keyframe.id.valid()) return InvalidArgument("keyframe with an invalid id");
  if (keyframe_index_.count(keyframe.id) != 0) {
    return InvalidArgument("duplicate keyframe id " + std::to_string(keyframe.id.value));
  }
  keyframe.point_ids.assign(keyframe.keypoints.size(), MapPointId());
  keyframe_index_[keyframe.id] = keyframes_.size();
  keyframes_.push_back(std::move(keyframe));
  return Status::Ok();
}

void PriorMap::Reserve(size_t num_keyframes, size_t num_points) {
  keyframes_.reserve(num_keyframes);
  keyframe_index_.reserve(num_keyframes);
  points_.reserve(num_points);
  point_index_.reserve(num_points);
  if (descriptors_.empty() && metadata_.descriptor_dim > 0 && num_points > 0) {
    descriptors_.create(0, metadata_.descriptor_dim, DescriptorCvType(metadata_.descriptor_type));
    descriptors_.reserve(num_points);
  }
}

Status PriorMap::AddPoint(MapPoint point, const cv::Mat& descriptor) {
  if (!point.id.valid()) return InvalidArgument("point with an invalid id");
  if (point_index_.count(point.id) != 0) {
    return InvalidArgument("duplicate point id " + std::to_string(point.id.value));
  }
  if (descriptor.rows != 1 || descriptor.cols != metadata_.descriptor_dim ||
      descriptor.type() != DescriptorCvType(metadata_.descriptor_type)) {
    return InvalidArgument("point " + std::to_string(point.id.value) +
                           ": descriptor does not match the map's type and width");
  }
  point_index_[point.id] = points_.size();
  points_.push_back(std::move(point));
  descriptors_.push_back(descriptor);
  return Status::Ok();
}

Status PriorMap::LinkObservations() {
  for (MapKeyframe& keyframe : keyframes_) {
    keyframe.point_ids.assign(keyframe.keypoints.size(), MapPointId());
  }
  for (const MapPoint& point : points_) {
    for (const MapObservation& observation : point.observations) {
      const auto it = keyframe_index_.find(observation.keyframe);
      if (it == keyframe_index_.end()) {
        return DataLoss("point " + std::to_string(point.id.value) +
                        " observed by missing keyframe " +
                        std::to_string(observation.keyframe.value));
      }
      MapKeyframe& keyframe = keyframes_[it->second];
      if (observation.keypoint >= keyframe.keypoints.size()) {
        return DataLoss("point " + std::to_string(point.id.value) + " observed by keypoint " +
                        std::to_string(observation.keypoint) + " of keyframe " +
                        std::to_string(keyframe.id.value) + ", which has " +
                        std::to_string(keyframe.keypoints.size()));
      }
      keyframe.point_ids[observation.keypoint] = point.id;
    }
  }
  return Status::Ok();
}

void PriorMap::SetGlobalDescriptorModel(GlobalDescriptorModel model) {
  global_descriptor_model_ = std::move(model);
}

const MapKeyframe* PriorMap::FindKeyframe(MapKeyframeId id) const {
  const auto it = keyframe_index_.find(id);
  return it == keyframe_index_.end() ? nullptr : &keyframes_[it->second];
}

const MapPoint* PriorMap::FindPoint(MapPointId id) const {
  const int index = PointIndex(id);
  return index < 0 ? nullptr : &points_[static_cast<size_t>(index)];
}

int PriorMap::PointIndex(MapPointId id) const {
  const auto it = point_index_.find(id);
  return it == point_index_.end() ? -1 : static_cast<int>(it->second);
}

size_t PriorMap::num_observations() const {
  size_t count = 0;
  for (const MapPoint& point : points_) count += point.observations.size();
  return count;
}

Status PriorMap::Validate() const {
  if (metadata_.descriptor_dim <= 0) return DataLoss("descriptor width must be > 0");
  if (metadata_.cameras.empty()) return DataLoss("map has no camera");
  for (const Camera& camera : metadata_.cameras) VLOC_RETURN_IF_ERROR(camera.Validate());
  if (descriptors_.rows != static_cast<int>(points_.size())) {
    return DataLoss("descriptor rows do not match the point count");
  }
  const GlobalDescriptorModel& model = global_descriptor_model_;
  if (const Status valid = model.Validate(); !valid.ok()) return DataLoss(valid.message());
  if (!model.empty()) {
    const int input_dim = metadata_.descriptor_type == DescriptorType::kFloat
                              ? metadata_.descriptor_dim
                              : 8 * metadata_.descriptor_dim;
    if (model.descriptor_type != metadata_.descriptor_type || model.input_dim() != input_dim) {
      return DataLoss("global descriptor model does not fit the map's descriptor type and width");
    }
  }
  for (const MapKeyframe& keyframe : keyframes_) {
    if (!model.empty() && !keyframe.global_descriptor.empty() &&
        static_cast<int>(keyframe.global_descriptor.size()) != model.output_dim()) {
      return DataLoss("keyframe " + std::to_string(keyframe.id.value) +
                      " has a global descriptor of " +
                      std::to_string(keyframe.global_descriptor.size()) +
                      " values, the model gives " + std::to_string(model.output_dim()));
    }
    if (keyframe.camera >= metadata_.cameras.size()) {
      return DataLoss("keyframe " + std::to_string(keyframe.id.value) + " names camera " +
                      std::to_string(keyframe.camera) + " of " +
                      std::to_string(metadata_.cameras.size()));
    }
    if (!keyframe.cam_from_map.translation.allFinite() ||
        !keyframe.cam_from_map.rotation.coeffs().allFinite()) {
      return DataLoss("keyframe " + std::to_string(keyframe.id.value) + " has a non-finite pose");
    }
  }
  for (const MapPoint& point : points_) {
    if (!point.position_in_map.allFinite()) {
      return DataLoss("point " + std::to_string(point.id.value) + " has a non-finite position");
    }
    for (const MapObservation& observation : point.observations) {
      const MapKeyframe* keyframe = FindKeyframe(observation.keyframe);
      if (keyframe == nullptr || observation.keypoint >= keyframe->keypoints.size()) {
        return DataLoss("point " + std::to_string(point.id.value) + " has a dangling observation");
      }
    }
  }
  return Status::Ok();
}

Result<PriorMap> WithoutKeyframes(const PriorMap& map, size_t first, size_t last) {
  const size_t n = map.keyframes().size();
  if (first > last || last >= n) {
    return InvalidArgument("keyframes " + std::to_string(first) + "-" + std::to_string(last) +
                           " are outside the map's " + std::to_string(n));
  }
  std::unordered_set<MapKeyframeId> removed;
  for (size_t i = first; i <= last; ++i) removed.insert(map.keyframes()[i].id);
  PriorMap kept(map.metadata());
  kept.Reserve(n - removed.size(), map.points().size());
  for (const MapKeyframe& keyframe : map.keyframes()) {
    if (removed.count(keyframe.id) == 0) VLOC_RETURN_IF_ERROR(kept.AddKeyframe(keyframe));
  }
  for (size_t i = 0; i < map.points().size(); ++i) {
    const MapPoint& point = map.points()[i];
    const bool seen_in_hole =
        std::any_of(point.observations.begin(), point.observations.end(),
                    [&](const MapObservation& o) { return removed.count(o.keyframe) != 0; });
    if (!seen_in_hole) VLOC_RETURN_IF_ERROR(kept.AddPoint(point, map.descriptors().row(static_cast<int>(i))));
  }
  kept.SetGlobalDescriptorModel(map.global_descriptor_model());
  VLOC_RETURN_IF_ERROR(kept.LinkObservations());
  return kept;
}

}  // namespace vloc
