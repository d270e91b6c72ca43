#include "vloc/mapping/map_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "vloc/map/global_descriptor.h"
#include "vloc/mapping/builtin_triangulator.h"
#include "vloc/mapping/colmap_triangulator.h"
#include "vloc/mapping/internal/viewing_geometry.h"
#include "vloc/mapping/keyframe_pairs.h"
#include "vloc/matching/descriptor_matcher.h"

namespace vloc {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

float DescriptorDistance(const cv::Mat& descriptors, int a, int b, DescriptorType type) {
  if (type == DescriptorType::kBinary) {
    return static_cast<float>(
        HammingDistance(descriptors.ptr<uchar>(a), descriptors.ptr<uchar>(b), descriptors.cols));
  }
  return static_cast<float>(cv::norm(descriptors.row(a), descriptors.row(b), cv::NORM_L2));
}

}  // namespace

Status MapBuildOptions::Validate() const {
  if (association_window < 1) return InvalidArgument("map build: association_window must be >= 1");
  if (!(projection_radius_px > 0)) return InvalidArgument("map build: projection_radius_px must be > 0");
  if (!(ratio > 0 && ratio <= 1)) return InvalidArgument("map build: ratio must be in (0, 1]");
  if (!(epipolar_max_px > 0)) return InvalidArgument("map build: epipolar_max_px must be > 0");
  if (min_views < 2) return InvalidArgument("map build: min_views must be >= 2");
  if (!(min_parallax_deg >= 0)) return InvalidArgument("map build: min_parallax_deg must be >= 0");
  if (!(max_reprojection_error_px > 0))
    return InvalidArgument("map build: max_reprojection_error_px must be > 0");
  if (!(pixel_sigma_px > 0)) return InvalidArgument("map build: pixel_sigma_px must be > 0");
  if (!(virtual_baseline_m > 0)) return InvalidArgument("map build: virtual_baseline_m must be > 0");
  if (!(max_depth_m > 0)) return InvalidArgument("map build: max_depth_m must be > 0");
  if (min_redundancy_with_depth < 0)
    return InvalidArgument("map build: min_redundancy_with_depth must be >= 0");
  if (!(max_position_sigma_m >= 0))
    return InvalidArgument("map build: max_position_sigma_m must be >= 0");
  if (!(max_point_distance_m >= 0))
    return InvalidArgument("map build: max_point_distance_m must be >= 0");
  if (!(max_depth_disagreement >= 0))
    return InvalidArgument("map build: max_depth_disagreement must be >= 0");
  if (refine_poses && !(pose_prior_sigma_rotation_rad > 0 && pose_prior_sigma_translation_m > 0))
    return InvalidArgument("map build: pose prior sigmas must be > 0");
  if (!(overlap_distance_m >= 0)) return InvalidArgument("map build: overlap_distance_m must be >= 0");
  if (!(overlap_angle_deg >= 0 && overlap_angle_deg <= 180))
    return InvalidArgument("map build: overlap_angle_deg must be in [0, 180]");
  if (max_overlap_pairs < 0) return InvalidArgument("map build: max_overlap_pairs must be >= 0");
  VLOC_RETURN_IF_ERROR(colmap.Validate());
  return subpixel.Validate();
}

Result<PriorMap> BuildMap(const Camera& camera, const std::vector<MappingKeyframe>& keyframes,
                          const MapBuildOptions& options, MapBuildStats* stats) {
  return BuildMap(std::vector<Camera>{camera}, keyframes, options, stats);
}

Result<PriorMap> BuildMap(const std::vector<Camera>& cameras,
                          const std::vector<MappingKeyframe>& keyframes,
                          const MapBuildOptions& options, MapBuildStats* stats) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  if (cameras.empty()) return InvalidArgument("map build: no cameras");
  for (const Camera& camera : cameras) VLOC_RETURN_IF_ERROR(camera.Validate());
  if (keyframes.empty()) return InvalidArgument("map build: no keyframes");
  const FeatureSet& first = keyframes.front().features;
  const DescriptorType type = first.descriptor_type;
  const int dim = first.descriptors.cols;
  const int cv_type = type == DescriptorType::kFloat ? CV_32FC1 : CV_8UC1;
  std::vector<size_t> offsets(keyframes.size() + 1, 0);
  for (size_t i = 0; i < keyframes.size(); ++i) {
    const MappingKeyframe& kf = keyframes[i];
    const FeatureSet& f = kf.features;
    if (f.descriptor_type != type || f.model != first.model ||
        (f.size() > 0 && (f.descriptors.cols != dim || f.descriptors.type() != cv_type))) {
      return InvalidArgument("map build: keyframe " + std::to_string(i) + " (" + kf.name +
                             ") has features of another type or width than the first");
    }
    if (static_cast<size_t>(f.descriptors.rows) != f.size()) {
      return InvalidArgument("map build: keyframe " + std::to_string(i) +
                             ": descriptor rows differ from the keypoint count");
    }
    if (kf.camera >= cameras.size()) {
      return InvalidArgument("map build: keyframe " + std::to_string(i) + " (" + kf.name +
                             ") names camera " + std::to_string(kf.camera) + " of " +
                             std::to_string(cameras.size()));
    }
    if (!kf.depth_m.empty() && kf.depth_m.size() != f.size()) {
      return InvalidArgument("map build: keyframe " + std::to_string(i) +
                             ": depth_m must be empty or have one value per keypoint");
    }
    if (!kf.image.empty() && (kf.image.depth() != CV_8U || (kf.image.channels() != 1 && kf.image.channels() != 3))) {
      return InvalidArgument("map build: keyframe " + std::to_string(i) + " (" + kf.name +
                             "): image must be 8-bit with 1 or 3 channels");
    }
    offsets[i + 1] = offsets[i] + f.size();
  }
  MapBuildStats local_stats;
  MapBuildStats& st = stats ? *stats : local_stats;
  st = MapBuildStats();
  st.keyframes = static_cast<int>(keyframes.size());

  st.keypoints = static_cast<long long>(offsets.back());
  std::vector<Rigid3d> given_cam_from_map;
  std::vector<int> recording;
  for (const MappingKeyframe& kf : keyframes) {
    given_cam_from_map.push_back(kf.cam_from_map);
    recording.push_back(kf.recording);
  }
  KeyframePairOptions pair_options;
  pair_options.window = options.association_window;
  pair_options.overlap_distance_m = options.overlap_distance_m;
  pair_options.overlap_angle_deg = options.overlap_angle_deg;
  pair_options.max_overlap_pairs = options.max_overlap_pairs;
  const std::vector<std::pair<int, int>> pairs = SelectKeyframePairs(given_cam_from_map, recording, pair_options);
  st.pairs = static_cast<long long>(pairs.size());
  TriangulatedTracks triangulated;
  if (options.triangulator == MapTriangulator::kColmap) {
    VLOC_ASSIGN_OR_RETURN(triangulated, TriangulateWithColmap(cameras, keyframes, pairs, options, &st));
  } else {
    VLOC_ASSIGN_OR_RETURN(triangulated, TriangulateBuiltin(cameras, keyframes, pairs, options, &st));
  }
  std::vector<std::vector<Keypoint>>& keypoints_out = triangulated.keypoints;
  const std::vector<Rigid3d>& cam_from_map = triangulated.cam_from_map;

  // 4. The map: per point its medoid descriptor and viewing geometry; per keyframe its global
  // descriptor.
  MapMetadata metadata;
  metadata.feature_model = first.model;
  metadata.descriptor_type = type;
  metadata.descriptor_dim = dim;
  metadata.cameras = cameras;
  std::ostringstream build_options;
  build_options << "{\"builder\":\"vloc map build\",\"triangulator\":\""
                << (options.triangulator == MapTriangulator::kColmap ? "colmap" : "builtin")
                << "\",\"association_window\":" << options.association_window
                << ",\"overlap_distance_m\":" << options.overlap_distance_m
                << ",\"projection_radius_px\":" << options.projection_radius_px
                << ",\"min_views\":" << options.min_views
                << ",\"max_reprojection_error_px\":" << options.max_reprojection_error_px
                << ",\"refine_poses\":" << (options.refine_poses ? "true" : "false")
                << ",\"global_descriptor\":{\"method\":\""
                << GlobalDescriptorMethodName(options.global_descriptor.method)
                << "\",\"clusters\":" << options.global_descriptor.clusters
                << ",\"output_dims\":" << options.global_descriptor.output_dims << "}}";
  metadata.build_options = build_options.str();
  PriorMap map(metadata);
  {  // The global descriptor's vocabulary and PCA, trained on all keyframes' descriptors.
    std::vector<cv::Mat> keyframe_descriptors;
    for (const MappingKeyframe& kf : keyframes) keyframe_descriptors.push_back(kf.features.descriptors);
    VLOC_ASSIGN_OR_RETURN(GlobalDescriptorModel model,
                          TrainGlobalDescriptorModel(keyframe_descriptors, type, options.global_descriptor));
    map.SetGlobalDescriptorModel(std::move(model));
  }
  for (size_t i = 0; i < keyframes.size(); ++i) {
    MapKeyframe kf;
    kf.id = MapKeyframeId(static_cast<uint32_t>(i));
    kf.timestamp_s = keyframes[i].timestamp_s;
    kf.name = keyframes[i].name;
    kf.camera = keyframes[i].camera;
    kf.cam_from_map = cam_from_map[i];
    kf.keypoints = std::move(keypoints_out[i]);
    kf.global_descriptor =
        ComputeGlobalDescriptor(map.global_descriptor_model(), keyframes[i].features.descriptors, type);
    VLOC_RETURN_IF_ERROR(map.AddKeyframe(std::move(kf)));
  }
  std::vector<Eigen::Vector3d> centers;
  for (const Rigid3d& pose : cam_from_map) centers.push_back(pose.Inverse().translation);
  uint32_t next_id = 0;
  for (const TriangulatedTrack& track : triangulated.tracks) {
    const Eigen::Vector3d& x = track.point_in_map;
    const std::vector<TrackObservation>& kept = track.observations;
    if (!x.allFinite() || kept.empty()) continue;
    const internal::ViewingGeometry geometry = internal::ComputeViewingGeometry(x, centers, kept);
    if (!geometry.ok) continue;
    // Medoid descriptor (over at most 32 observations, evenly spaced, to bound the cost).
    const size_t n = kept.size();
    const size_t step = n > 32 ? (n + 31) / 32 : 1;
    std::vector<TrackObservation> sample;
    for (size_t s = 0; s < n; s += step) sample.push_back(kept[s]);
    cv::Mat rows(static_cast<int>(sample.size()), dim, cv_type);
    for (size_t s = 0; s < sample.size(); ++s) {
      keyframes[sample[s].keyframe].features.descriptors.row(sample[s].keypoint).copyTo(rows.row(static_cast<int>(s)));
    }
    int medoid = 0;
    float best_sum = std::numeric_limits<float>::infinity();
    for (int a = 0; a < rows.rows; ++a) {
      float sum = 0.0F;
      for (int b = 0; b < rows.rows; ++b) sum += a == b ? 0.0F : DescriptorDistance(rows, a, b, type);
      if (sum < best_sum) {
        best_sum = sum;
        medoid = a;
      }
    }
    MapPoint point;
    point.id = MapPointId(next_id++);
    point.position_in_map = x;
    point.mean_viewing_direction = geometry.mean_direction.cast<float>();
    point.max_viewing_angle_deg = static_cast<float>(geometry.max_angle_rad * kRadToDeg);
    point.min_distance_m = static_cast<float>(geometry.min_distance_m);
    point.max_distance_m = static_cast<float>(geometry.max_distance_m);
    for (const TrackObservation& o : kept) {
      point.observations.push_back({MapKeyframeId(static_cast<uint32_t>(o.keyframe)),
                                    static_cast<uint32_t>(o.keypoint)});
    }
    st.observations += static_cast<long long>(kept.size());
    VLOC_RETURN_IF_ERROR(map.AddPoint(std::move(point), rows.row(medoid)));
  }
  st.points = next_id;
  VLOC_RETURN_IF_ERROR(map.LinkObservations());
  return map;
}

}  // namespace vloc
