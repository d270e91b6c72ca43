#include "vloc/mapping/map_builder.h"

#include <algorithm>
#include <cmath>
#include <Eigen/Eigenvalues>
#include <numeric>
#include <optional>
#include <sstream>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "vloc/geometry/triangulation.h"
#include "vloc/map/global_descriptor.h"
#include "vloc/mapping/internal/track_sets.h"
#include "vloc/matching/descriptor_matcher.h"
#include "vloc/matching/keypoint_grid.h"
#include "vloc/matching/projection_matcher.h"
#include "vloc/optim/bundle_adjustment.h"
#include "vloc/optim/reprojection_costs.h"
#include "vloc/util/timer.h"

namespace vloc {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// A candidate association of keypoint a (global index) with keypoint b.
struct CandidateMatch {
  size_t a = 0, b = 0;
  float distance = 0.0F;  // descriptor distance; lower merges first
};

struct Observation {
  int keyframe = 0;
  int keypoint = 0;
};

// Undistorted pixel (pinhole part of the camera) and normalised coordinates of every keypoint.
struct UndistortedKeyframe {
  std::vector<Eigen::Vector2d> normalized;  // x/z, y/z of the ray
  std::vector<char> valid;                  // ray in front of the camera
};

UndistortedKeyframe Undistort(const Camera& camera, const FeatureSet& features) {
  UndistortedKeyframe out;
  out.normalized.resize(features.size());
  out.valid.assign(features.size(), 0);
  for (size_t k = 0; k < features.size(); ++k) {
    const Eigen::Vector3d ray =
        camera.Unproject(Eigen::Vector2d(features.keypoints[k].x, features.keypoints[k].y));
    if (ray.z() > 1e-6 && ray.allFinite()) {
      out.normalized[k] = ray.head<2>() / ray.z();
      out.valid[k] = 1;
    }
  }
  return out;
}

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

  // The refinement works in the pixels of the first camera's pinhole part: observations of
  // every keyframe are undistorted, mapped there and their sigma scaled by the focal ratio.
  const Camera& reference = cameras.front();
  const double fx = reference.fx(), fy = reference.fy(), cx = reference.cx(), cy = reference.cy();
  auto camera_of = [&](size_t i) -> const Camera& { return cameras[keyframes[i].camera]; };
  const bool is_binary = type == DescriptorType::kBinary;
  std::vector<UndistortedKeyframe> undistorted;
  undistorted.reserve(keyframes.size());
  for (size_t i = 0; i < keyframes.size(); ++i) {
    undistorted.push_back(Undistort(camera_of(i), keyframes[i].features));
  }
  st.keypoints = static_cast<long long>(offsets.back());
  auto depth_of = [&](size_t i, size_t k) -> double {
    const auto& d = keyframes[i].depth_m;
    if (d.empty() || !undistorted[i].valid[k]) return 0.0;
    const double z = d[k];
    return (z > 0 && z <= options.max_depth_m) ? z : 0.0;
  };

  for (size_t i = 0; i < keyframes.size(); ++i) {
    for (size_t k = 0; k < keyframes[i].features.size(); ++k) st.keypoints_with_depth += depth_of(i, k) > 0 ? 1 : 0;
  }

  // 1. Association.
  Stopwatch association_clock;
  std::vector<CandidateMatch> candidates;
  std::vector<KeypointGrid> grids;
  grids.reserve(keyframes.size());
  for (const MappingKeyframe& kf : keyframes) grids.emplace_back(kf.features.keypoints, 16.0F);
  ProjectionMatchOptions projection_options;
  projection_options.radius_px = static_cast<float>(options.projection_radius_px);
  projection_options.ratio = options.ratio;
  projection_options.scale_factor = is_binary ? 1.2F : 1.0F;
  projection_options.max_distance = is_binary ? options.max_binary_distance : options.max_float_distance;
  DescriptorMatchOptions descriptor_options;
  descriptor_options.ratio = options.ratio;
  descriptor_options.mutual = true;
  descriptor_options.max_distance = projection_options.max_distance;
  for (size_t i = 1; i < keyframes.size(); ++i) {
    const FeatureSet& target = keyframes[i].features;
    if (target.empty()) continue;
    const size_t j_begin = i > static_cast<size_t>(options.association_window)
                               ? i - options.association_window : 0;
    for (size_t j = j_begin; j < i; ++j) {
      const FeatureSet& source = keyframes[j].features;
      if (source.empty()) continue;
      const Rigid3d i_from_j = keyframes[i].cam_from_map * keyframes[j].cam_from_map.Inverse();
      std::vector<int> lifted;
      std::vector<ProjectedPoint> predictions;
      for (size_t k = 0; k < source.size(); ++k) {
        const double z = depth_of(j, k);
        if (z <= 0) continue;
        const Eigen::Vector3d p_j(undistorted[j].normalized[k].x() * z,
                                  undistorted[j].normalized[k].y() * z, z);
        Eigen::Vector2d pixel;
        if (camera_of(i).Project(i_from_j * p_j, &pixel) != ProjectionStatus::kSuccessful) continue;
        lifted.push_back(static_cast<int>(k));
        predictions.push_back({static_cast<float>(pixel.x()), static_cast<float>(pixel.y()),
                               is_binary ? source.keypoints[k].octave : -1});
      }
      if (!lifted.empty()) {
        cv::Mat query(static_cast<int>(lifted.size()), dim, cv_type);
        for (size_t q = 0; q < lifted.size(); ++q) source.descriptors.row(lifted[q]).copyTo(query.row(static_cast<int>(q)));
        VLOC_ASSIGN_OR_RETURN(const std::vector<Match> matches,
                              MatchByProjection(query, predictions, target, grids[i], projection_options));
        for (const Match& m : matches) {
          candidates.push_back({offsets[j] + lifted[m.query], offsets[i] + m.train, m.distance});
        }
        st.projection_matches += static_cast<long long>(matches.size());
      }
      if (!keyframes[j].depth_m.empty() && !options.epipolar_matching_with_depth) continue;
      // Descriptor matches that satisfy the epipolar constraint: the only association of
      // monocular keyframes, and the one of keypoints without a depth in the others.
      VLOC_ASSIGN_OR_RETURN(const std::vector<Match> matches,
                            MatchFeatures(source, target, descriptor_options));
      const Eigen::Matrix3d essential = Skew(i_from_j.translation) * i_from_j.rotation.toRotationMatrix();
      for (const Match& m : matches) {
        if (!undistorted[j].valid[m.query] || !undistorted[i].valid[m.train]) continue;
        const Eigen::Vector3d xj = undistorted[j].normalized[m.query].homogeneous();
        const Eigen::Vector3d xi = undistorted[i].normalized[m.train].homogeneous();
        const Eigen::Vector3d line = essential * xj;
        const double norm = line.head<2>().norm();
        if (!(norm > 0)) continue;
        const double distance_px =
            std::abs(xi.dot(line)) / norm * 0.5 * (camera_of(i).fx() + camera_of(i).fy());
        if (distance_px <= options.epipolar_max_px) {
          candidates.push_back({offsets[j] + m.query, offsets[i] + m.train, m.distance});
          ++st.epipolar_matches;
        }
      }
    }
  }
  // Tracks: candidates merged best first, never two keypoints of one keyframe in a track.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const CandidateMatch& x, const CandidateMatch& y) { return x.distance < y.distance; });
  internal::TrackSets sets(offsets);
  for (const CandidateMatch& c : candidates) {
    if (!sets.TryUnion(c.a, c.b)) ++st.conflicting_matches;
  }
  std::unordered_map<size_t, std::vector<Observation>> by_root;
  for (size_t i = 0; i < keyframes.size(); ++i) {
    for (size_t k = 0; k < keyframes[i].features.size(); ++k) {
      const size_t g = offsets[i] + k;
      by_root[sets.Find(g)].push_back({static_cast<int>(i), static_cast<int>(k)});
    }
  }
  std::vector<std::vector<Observation>> tracks;
  std::vector<size_t> roots;
  for (const auto& entry : by_root) {
    if (entry.second.size() < 2) continue;
    roots.push_back(entry.first);
  }
  std::sort(roots.begin(), roots.end());  // deterministic order
  for (size_t root : roots) {
    const std::vector<Observation>& all = by_root[root];
    std::vector<Observation> track;
    for (const Observation& o : all) {
      if (undistorted[o.keyframe].valid[o.keypoint]) track.push_back(o);
    }
    if (static_cast<int>(track.size()) >= options.min_views) tracks.push_back(std::move(track));
  }
  st.association_ms = association_clock.ElapsedMs();

  // 1b. Sub-pixel alignment of every observation to its track's reference observation.
  std::vector<std::vector<Keypoint>> keypoints_out(keyframes.size());
  for (size_t i = 0; i < keyframes.size(); ++i) keypoints_out[i] = keyframes[i].features.keypoints;
  if (options.subpixel_refinement) {
    Stopwatch subpixel_clock;
    std::vector<cv::Mat> gray(keyframes.size());
    for (size_t i = 0; i < keyframes.size(); ++i) {
      const cv::Mat& image = keyframes[i].image;
      if (image.channels() == 3) {
        cv::cvtColor(image, gray[i], cv::COLOR_BGR2GRAY);
      } else {
        gray[i] = image;
      }
    }
    std::vector<std::vector<Observation>> aligned_tracks;
    aligned_tracks.reserve(tracks.size());
    for (std::vector<Observation>& track : tracks) {
      const Observation ref = track[track.size() / 2];
      if (gray[ref.keyframe].empty()) {
        aligned_tracks.push_back(std::move(track));
        continue;
      }
      const Keypoint& rk = keyframes[ref.keyframe].features.keypoints[ref.keypoint];
      // The point from the track's first depth, for the scale of each view relative to the
      // reference (1 without a depth).
      std::optional<Eigen::Vector3d> point_in_map;
      if (options.subpixel_scale) {
        for (const Observation& o : track) {
          const double z = depth_of(o.keyframe, o.keypoint);
          if (z <= 0) continue;
          const Eigen::Vector2d& n = undistorted[o.keyframe].normalized[o.keypoint];
          point_in_map = keyframes[o.keyframe].cam_from_map.Inverse() * Eigen::Vector3d(n.x() * z, n.y() * z, z);
          break;
        }
      }
      const double z_ref = point_in_map ? (keyframes[ref.keyframe].cam_from_map * *point_in_map).z() : 0.0;
      std::vector<Observation> kept;
      for (const Observation& o : track) {
        if (o.keyframe == ref.keyframe || gray[o.keyframe].empty()) {
          kept.push_back(o);
          continue;
        }
        Keypoint& k = keypoints_out[o.keyframe][o.keypoint];
        double scale = 1.0;
        if (z_ref > 0) {
          const double z = (keyframes[o.keyframe].cam_from_map * *point_in_map).z();
          if (z > 0) scale = std::clamp(z_ref / z, 0.5, 2.0);
        }
        const SubpixelAlignment a = AlignPatch(gray[ref.keyframe], cv::Point2d(rk.x, rk.y), gray[o.keyframe],
                                               cv::Point2d(k.x, k.y), options.subpixel, scale);
        if (!a.ok) {
          ++st.subpixel_rejected;
          continue;
        }
        const Eigen::Vector3d ray = camera_of(o.keyframe).Unproject(Eigen::Vector2d(a.position_px.x, a.position_px.y));
        if (!(ray.z() > 1e-6 && ray.allFinite())) {
          ++st.subpixel_rejected;
          continue;
        }
        undistorted[o.keyframe].normalized[o.keypoint] = ray.head<2>() / ray.z();
        k.x = static_cast<float>(a.position_px.x);
        k.y = static_cast<float>(a.position_px.y);
        ++st.subpixel_aligned;
        kept.push_back(o);
      }
      if (static_cast<int>(kept.size()) >= options.min_views) aligned_tracks.push_back(std::move(kept));
    }
    tracks = std::move(aligned_tracks);
    st.subpixel_ms = subpixel_clock.ElapsedMs();
  }
  st.tracks = static_cast<long long>(tracks.size());

  // 2. Triangulation.
  Stopwatch triangulation_clock;
  TriangulationOptions tri_options;
  tri_options.min_parallax_deg = 0.0;  // checked below, only for points without depth
  optim::BundleProblem problem;
  problem.intrinsics = {fx, fy, cx, cy, options.virtual_baseline_m};
  for (size_t i = 0; i < keyframes.size(); ++i) {
    problem.keyframes.push_back({keyframes[i].cam_from_map, !options.refine_poses});
    if (options.refine_poses) {
      problem.pose_priors.push_back({static_cast<int>(i), keyframes[i].cam_from_map,
                                     options.pose_prior_sigma_rotation_rad, options.pose_prior_sigma_translation_m});
    }
  }
  std::vector<int> track_of_point;
  std::vector<size_t> first_observation;  // index into problem.observations per point
  for (size_t t = 0; t < tracks.size(); ++t) {
    const std::vector<Observation>& track = tracks[t];
    std::vector<Rigid3d> poses;
    std::vector<Eigen::Vector2d> rays;
    Eigen::Vector3d depth_point = Eigen::Vector3d::Zero();
    double best_depth = 0.0;
    for (const Observation& o : track) {
      poses.push_back(keyframes[o.keyframe].cam_from_map);
      rays.push_back(undistorted[o.keyframe].normalized[o.keypoint]);
      const double z = depth_of(o.keyframe, o.keypoint);
      if (z > 0 && (best_depth == 0.0 || z < best_depth)) {
        best_depth = z;
        const Eigen::Vector3d p_cam(rays.back().x() * z, rays.back().y() * z, z);
        depth_point = keyframes[o.keyframe].cam_from_map.Inverse() * p_cam;
      }
    }
    const TriangulationResult tri = TriangulateLinearNormalized(poses, rays, tri_options);
    Eigen::Vector3d point;
    if (best_depth > 0) {
      // A depth is a direct measurement; the linear solution is used only when it has parallax.
      point = (tri.ok() && tri.parallax_deg >= options.min_parallax_deg) ? tri.point_in_world : depth_point;
    } else {
      if (!tri.ok() || tri.parallax_deg < options.min_parallax_deg) continue;
      point = tri.point_in_world;
    }
    if (!point.allFinite()) continue;
    first_observation.push_back(problem.observations.size());
    track_of_point.push_back(static_cast<int>(t));
    const int point_index = static_cast<int>(problem.points.size());
    problem.points.push_back({point, false});
    for (const Observation& o : track) {
      optim::BundleObservation obs;
      obs.keyframe = o.keyframe;
      obs.point = point_index;
      const Eigen::Vector2d& n = undistorted[o.keyframe].normalized[o.keypoint];
      obs.observation.pixel = Eigen::Vector2d(fx * n.x() + cx, fy * n.y() + cy);
      obs.observation.sigma_px = options.pixel_sigma_px * fx / camera_of(o.keyframe).fx();
      const double z = depth_of(o.keyframe, o.keypoint);
      if (z > 0) obs.observation.right_u = obs.observation.pixel.x() - fx * options.virtual_baseline_m / z;
      if (obs.observation.right_u < 0 && z > 0) obs.observation.right_u = -1;  // off the image
      problem.observations.push_back(obs);
    }
  }
  first_observation.push_back(problem.observations.size());
  st.triangulated = static_cast<long long>(problem.points.size());
  st.triangulation_ms = triangulation_clock.ElapsedMs();

  // Refinement with the poses fixed (paper eq. 4).
  Stopwatch refinement_clock;
  std::vector<Eigen::Vector3d> refined(problem.points.size());
  std::vector<char> inlier(problem.observations.size(), 1);
  std::vector<Rigid3d> cam_from_map;  // the given poses, or refined around them
  for (const MappingKeyframe& kf : keyframes) cam_from_map.push_back(kf.cam_from_map);
  for (size_t p = 0; p < problem.points.size(); ++p) refined[p] = problem.points[p].point_in_odom;
  if ((options.refine_points || options.refine_poses) && !problem.points.empty()) {
    optim::BundleOptions bundle_options;
    // Free poses: the sparse Schur complement over hundreds of keyframes.
    if (options.refine_poses) bundle_options.linear_solver = optim::BundleLinearSolver::kSparseSchur;
    const optim::BundleResult result = optim::SolveBundle(problem, bundle_options);
    if (result.success) {
      refined = result.points_in_odom;
      inlier = result.observation_inliers;
      if (options.refine_poses) cam_from_map = result.cam_from_odom;
    }
  }
  st.refinement_ms = refinement_clock.ElapsedMs();

  // 3./4. Filtering and the map.
  MapMetadata metadata;
  metadata.feature_model = first.model;
  metadata.descriptor_type = type;
  metadata.descriptor_dim = dim;
  metadata.cameras = cameras;
  std::ostringstream build_options;
  build_options << "{\"builder\":\"vloc map build\",\"association_window\":" << options.association_window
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
  for (size_t p = 0; p < refined.size(); ++p) {
    const Eigen::Vector3d& x = refined[p];
    if (!x.allFinite()) continue;
    std::vector<Observation> kept;
    double squared_error = 0.0;
    bool has_depth = false;
    double max_disagreement = 0.0;  // relative, over the observations with a depth
    Eigen::Matrix3d information = Eigen::Matrix3d::Zero();  // of point_in_map, from whitened residuals
    int residual_rows = 0;
    for (size_t o = first_observation[p]; o < first_observation[p + 1]; ++o) {
      if (!inlier[o]) continue;
      const optim::BundleObservation& obs = problem.observations[o];
      const Eigen::Vector3d in_cam = cam_from_map[obs.keyframe] * x;
      if (in_cam.z() <= 0) continue;
      const Eigen::Vector2d pixel(fx * in_cam.x() / in_cam.z() + cx, fy * in_cam.y() / in_cam.z() + cy);
      squared_error += (pixel - obs.observation.pixel).squaredNorm();
      has_depth = has_depth || obs.observation.is_stereo();
      if (obs.observation.is_stereo()) {
        const double z = options.virtual_baseline_m * fx / (obs.observation.pixel.x() - obs.observation.right_u);
        max_disagreement = std::max(max_disagreement, std::abs(z - in_cam.z()) / in_cam.z());
      }
      double residual[3];
      Eigen::Matrix3d d_residual_d_point;
      if (optim::ProjectionResidual(problem.intrinsics, obs.observation, in_cam, residual, &d_residual_d_point)) {
        const int rows = obs.observation.residual_size();
        residual_rows += rows;
        const Eigen::MatrixXd j = d_residual_d_point.topRows(rows) *
                                  cam_from_map[obs.keyframe].rotation.toRotationMatrix();
        information += j.transpose() * j;
      }
      kept.push_back(tracks[track_of_point[p]][o - first_observation[p]]);
    }
    if (static_cast<int>(kept.size()) < options.min_views) {
      ++st.dropped_views;
      continue;
    }
    if (std::sqrt(squared_error / kept.size()) > options.max_reprojection_error_px) {
      ++st.dropped_reprojection;
      continue;
    }
    if (has_depth && residual_rows - 3 < options.min_redundancy_with_depth) {
      ++st.dropped_redundancy;
      continue;
    }
    if (options.max_depth_disagreement > 0 && max_disagreement > options.max_depth_disagreement) {
      ++st.dropped_depth_disagreement;
      continue;
    }
    // Position uncertainty: the largest standard deviation of the point under the pixel noise
    // (inverse of the smallest eigenvalue of the information matrix, poses taken as exact).
    if (options.max_position_sigma_m > 0) {
      const double min_eigenvalue = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
                                        information, Eigen::EigenvaluesOnly).eigenvalues()(0);
      if (!(min_eigenvalue > 0) ||
          1.0 / std::sqrt(min_eigenvalue) > options.max_position_sigma_m) {
        ++st.dropped_sigma;
        continue;
      }
    }
    // Viewing geometry.
    Eigen::Vector3d mean_direction = Eigen::Vector3d::Zero();
    double min_distance = std::numeric_limits<double>::infinity(), max_distance = 0.0;
    std::vector<Eigen::Vector3d> directions;
    for (const Observation& o : kept) {
      const Eigen::Vector3d d = centers[o.keyframe] - x;
      const double distance = d.norm();
      min_distance = std::min(min_distance, distance);
      max_distance = std::max(max_distance, distance);
      directions.push_back(d / distance);
      mean_direction += directions.back();
    }
    if (!(mean_direction.norm() > 0)) continue;
    mean_direction.normalize();
    double max_angle = 0.0, parallax = 0.0;
    for (size_t a = 0; a < directions.size(); ++a) {
      max_angle = std::max(max_angle, std::acos(std::clamp(directions[a].dot(mean_direction), -1.0, 1.0)));
      for (size_t b = a + 1; b < directions.size(); ++b) {
        parallax = std::max(parallax, std::acos(std::clamp(directions[a].dot(directions[b]), -1.0, 1.0)));
      }
    }
    if (options.max_point_distance_m > 0 && min_distance > options.max_point_distance_m) {
      ++st.dropped_distance;
      continue;
    }
    if (!has_depth && parallax * kRadToDeg < options.min_parallax_deg) {
      ++st.dropped_parallax;
      continue;
    }
    // Medoid descriptor (over at most 32 observations, evenly spaced, to bound the cost).
    const size_t n = kept.size();
    const size_t step = n > 32 ? (n + 31) / 32 : 1;
    std::vector<Observation> sample;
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
    point.mean_viewing_direction = mean_direction.cast<float>();
    point.max_viewing_angle_deg = static_cast<float>(max_angle * kRadToDeg);
    point.min_distance_m = static_cast<float>(min_distance);
    point.max_distance_m = static_cast<float>(max_distance);
    for (const Observation& o : kept) {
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
