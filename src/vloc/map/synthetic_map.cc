#include "vloc/map/synthetic_map.h"

#include <algorithm>
#include <cmath>

namespace vloc {

PriorMap MakeSyntheticMap(const SyntheticMapOptions& options) {
  MapMetadata meta;
  meta.feature_model = "xfeat";
  meta.descriptor_type = DescriptorType::kFloat;
  meta.descriptor_dim = options.descriptor_dim;
  meta.cameras.push_back(Camera::Pinhole(640, 480, 450, 450, 319.5, 239.5));
  meta.build_options = R"({"source": "synthetic"})";
  PriorMap map(meta);
  const Camera& camera = meta.cameras[0];

  std::mt19937 rng(options.seed);
  std::normal_distribution<float> normal(0.0F, 1.0F);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = options.num_keyframes;
  constexpr double kRadius = 10.0;
  std::vector<MapKeyframe> keyframes;
  for (int k = 0; k < n; ++k) {
    const double angle = 2 * M_PI * k / n;
    // Camera at radius 10 m, looking outwards (z along the radial direction), y down (-world z).
    const Eigen::Vector3d z(std::cos(angle), std::sin(angle), 0);
    const Eigen::Vector3d y(0, 0, -1);
    const Eigen::Vector3d x = y.cross(z);
    Eigen::Matrix3d world_from_cam_rotation;
    world_from_cam_rotation << x, y, z;
    const Rigid3d world_from_cam(Eigen::Quaterniond(world_from_cam_rotation), kRadius * z);
    MapKeyframe keyframe;
    keyframe.id = MapKeyframeId(static_cast<uint32_t>(100 + k));
    keyframe.timestamp_s = 0.1 * k;
    keyframe.name = "frame_" + std::to_string(k) + ".png";
    keyframe.cam_from_map = world_from_cam.Inverse();
    for (int i = 0; i < options.keypoints_per_keyframe; ++i) {
      Keypoint kp;
      kp.x = static_cast<float>(320 + 300 * unit(rng));
      kp.y = static_cast<float>(240 + 220 * unit(rng));
      kp.score = static_cast<float>(0.5 + 0.5 * unit(rng));
      keyframe.keypoints.push_back(kp);
    }
    keyframe.global_descriptor.resize(static_cast<size_t>(options.global_descriptor_dim));
    float norm = 0;
    for (float& v : keyframe.global_descriptor) {
      v = normal(rng);
      norm += v * v;
    }
    for (float& v : keyframe.global_descriptor) v /= std::sqrt(norm);
    keyframes.push_back(keyframe);
  }
  uint32_t next_point = 1;
  std::vector<MapPoint> points;
  std::vector<cv::Mat> descriptors;
  std::vector<int> next_keypoint(static_cast<size_t>(n), 0);
  for (int k = 0; k < n; ++k) {
    const Rigid3d world_from_cam = keyframes[static_cast<size_t>(k)].cam_from_map.Inverse();
    for (int p = 0; p < options.points_per_keyframe; ++p) {
      const double depth = 4 + 3 * (unit(rng) + 1);
      // y before x, the order gcc evaluated the former one-call form in: a call's arguments
      // have no fixed order, and the map must be the same whichever compiler built it.
      const double y = unit(rng) * 0.4 * depth;
      const double x = unit(rng) * 0.5 * depth;
      const Eigen::Vector3d point_in_cam(x, y, depth);
      MapPoint point;
      point.id = MapPointId(next_point++);
      point.position_in_map = world_from_cam * point_in_cam;
      Eigen::Vector3d direction_sum = Eigen::Vector3d::Zero();
      double min_distance = 1e9;
      double max_distance = 0;
      for (int dk = -1; dk <= 1; ++dk) {
        const int other = (k + dk + n) % n;
        MapKeyframe& observer = keyframes[static_cast<size_t>(other)];
        Eigen::Vector2d pixel;
        if (camera.Project(observer.cam_from_map * point.position_in_map, &pixel) !=
            ProjectionStatus::kSuccessful) {
          continue;
        }
        int& slot = next_keypoint[static_cast<size_t>(other)];
        if (slot >= static_cast<int>(observer.keypoints.size())) continue;
        observer.keypoints[static_cast<size_t>(slot)].x = static_cast<float>(pixel.x());
        observer.keypoints[static_cast<size_t>(slot)].y = static_cast<float>(pixel.y());
        point.observations.push_back({observer.id, static_cast<uint32_t>(slot++)});
        const Eigen::Vector3d to_camera = observer.center_in_map() - point.position_in_map;
        direction_sum += to_camera.normalized();
        min_distance = std::min(min_distance, to_camera.norm());
        max_distance = std::max(max_distance, to_camera.norm());
      }
      if (point.observations.empty()) continue;
      point.mean_viewing_direction = direction_sum.normalized().cast<float>();
      point.max_viewing_angle_deg = 20.0F;
      point.min_distance_m = static_cast<float>(min_distance);
      point.max_distance_m = static_cast<float>(max_distance);
      cv::Mat descriptor(1, options.descriptor_dim, CV_32F);
      for (int d = 0; d < options.descriptor_dim; ++d) descriptor.at<float>(d) = normal(rng);
      descriptor /= cv::norm(descriptor);
      points.push_back(point);
      descriptors.push_back(descriptor);
    }
  }
  if (options.global_descriptor_clusters > 0) {
    std::mt19937 local_rng(options.seed + 1);  // apart, so that the rest of the map stays the same
    std::vector<cv::Mat> local(keyframes.size());
    for (cv::Mat& rows : local) {
      rows.create(std::max(1, options.keypoints_per_keyframe), options.descriptor_dim, CV_32F);
      for (int r = 0; r < rows.rows; ++r) {
        for (int d = 0; d < rows.cols; ++d) rows.at<float>(r, d) = normal(local_rng);
        rows.row(r) /= cv::norm(rows.row(r));
      }
    }
    GlobalDescriptorOptions global;
    global.clusters = options.global_descriptor_clusters;
    global.output_dims = options.global_descriptor_dim;
    Result<GlobalDescriptorModel> model =
        TrainGlobalDescriptorModel(local, DescriptorType::kFloat, global);
    VLOC_CHECK(model.ok()) << model.status().ToString();
    for (size_t k = 0; k < keyframes.size(); ++k) {
      keyframes[k].global_descriptor =
          ComputeGlobalDescriptor(*model, local[k], DescriptorType::kFloat);
    }
    map.SetGlobalDescriptorModel(std::move(*model));
  }
  for (MapKeyframe& keyframe : keyframes) VLOC_CHECK(map.AddKeyframe(std::move(keyframe)).ok());
  for (size_t i = 0; i < points.size(); ++i) {
    VLOC_CHECK(map.AddPoint(points[i], descriptors[i]).ok());
  }
  VLOC_CHECK(map.LinkObservations().ok());
  return map;
}

}  // namespace vloc
