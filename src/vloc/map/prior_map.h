#pragma once

// PriorMap: the offline map that later sessions localize against (paper Sec. III-A, "Mapping").
// Keyframes with their keypoints and poses, 3D points in the map frame with one representative
// descriptor each, and the observations linking them. Built once (by map building or by loading a
// file), then read-only: the localizer shares it between threads without locks.
//
// Frames: cam_from_map maps points in the map frame into a keyframe's camera; point positions are
// point_in_map. Descriptors are one row per point, in the order of points(): CV_32F L2-normalised
// rows for learned features, CV_8U rows for ORB.

#include <opencv2/core.hpp>
#include <string>
#include <unordered_map>
#include <vector>

#include "vloc/camera/camera.h"
#include "vloc/features/types.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/map/global_descriptor.h"
#include "vloc/map/ids.h"
#include "vloc/util/status.h"

namespace vloc {

struct MapMetadata {
  std::string feature_model;  // "xfeat", "superpoint", "orb", ...
  DescriptorType descriptor_type = DescriptorType::kFloat;
  int descriptor_dim = 0;  // floats per row (kFloat) or bytes per row (kBinary)
  std::vector<Camera> cameras;
  std::string build_options;  // free text (JSON) describing how the map was built
};

struct MapObservation {
  MapKeyframeId keyframe;
  uint32_t keypoint = 0;  // index into that keyframe's keypoints
};

struct MapKeyframe {
  MapKeyframeId id;
  double timestamp_s = 0.0;
  std::string name;     // image file name or frame label
  uint32_t camera = 0;  // index into MapMetadata::cameras
  Rigid3d cam_from_map;
  std::vector<Keypoint> keypoints;
  std::vector<MapPointId> point_ids;     // per keypoint; invalid where no point was made
  // L2-normalised, for retrieval; may be empty. Computed with the map's global descriptor model
  // (global_descriptor.h), so a query computed with the same model compares with it.
  std::vector<float> global_descriptor;

  Eigen::Vector3d center_in_map() const { return cam_from_map.Inverse().translation; }
};

struct MapPoint {
  MapPointId id;
  Eigen::Vector3d position_in_map = Eigen::Vector3d::Zero();
  // Unit mean of the directions from the point towards the observing cameras, and the largest
  // angle between one of them and the mean: a query camera far outside that cone sees the point
  // from a side the map never did.
  Eigen::Vector3f mean_viewing_direction = Eigen::Vector3f::UnitZ();
  float max_viewing_angle_deg = 0.0F;
  // Range of camera distances over which the point was observed.
  float min_distance_m = 0.0F;
  float max_distance_m = 0.0F;
  std::vector<MapObservation> observations;
};

class PriorMap {
 public:
  PriorMap() = default;
  explicit PriorMap(MapMetadata metadata);

  const MapMetadata& metadata() const { return metadata_; }

  // Add entities; ids must be valid and unique. For AddPoint, `descriptor` is one row of the
  // metadata's type and width. Keypoint/point links are set with LinkObservations().
  Status AddKeyframe(MapKeyframe keyframe);
  // Optional: room for this many keyframes and points, so that loading a large map does not
  // reallocate and copy the containers and the descriptor matrix as they grow.
  void Reserve(size_t num_keyframes, size_t num_points);
  Status AddPoint(MapPoint point, const cv::Mat& descriptor);
  // Sets every keyframe's point_ids from the points' observations (the file stores them once).
  Status LinkObservations();

  const std::vector<MapKeyframe>& keyframes() const { return keyframes_; }
  const std::vector<MapPoint>& points() const { return points_; }
  // Row i describes points()[i].
  const cv::Mat& descriptors() const { return descriptors_; }

  // nullptr when absent.
  const MapKeyframe* FindKeyframe(MapKeyframeId id) const;
  const MapPoint* FindPoint(MapPointId id) const;
  // Index of a point in points() and descriptors(); -1 when absent.
  int PointIndex(MapPointId id) const;

  size_t num_observations() const;

  // The model the keyframes' global descriptors were computed with, and with which a query's
  // must be computed (ComputeGlobalDescriptor). Empty (the mean descriptor) unless set.
  const GlobalDescriptorModel& global_descriptor_model() const { return global_descriptor_model_; }
  void SetGlobalDescriptorModel(GlobalDescriptorModel model);

  // Every reference resolves: observations name existing keyframes and keypoints, camera indices
  // exist, positions are finite, descriptors match the metadata, the global descriptor model is
  // of the map's descriptor type and width and every keyframe's global descriptor is of its
  // length (or empty). The first problem found.
  Status Validate() const;

 private:
  MapMetadata metadata_;
  std::vector<MapKeyframe> keyframes_;
  std::vector<MapPoint> points_;
  cv::Mat descriptors_;
  GlobalDescriptorModel global_descriptor_model_;
  std::unordered_map<MapKeyframeId, size_t> keyframe_index_;
  std::unordered_map<MapPointId, size_t> point_index_;
};

// `map` without the keyframes keyframes()[first..last] and every point one of them observes: a
// map with a hole where that stretch was (the fault suite's deleted map region). Points kept
// lose no observation. InvalidArgument when the range is outside the map's keyframes.
Result<PriorMap> WithoutKeyframes(const PriorMap& map, size_t first, size_t last);

}  // namespace vloc
