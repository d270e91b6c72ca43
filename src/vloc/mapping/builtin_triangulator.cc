#include "vloc/mapping/builtin_triangulator.h"

#include <algorithm>
#include <cmath>
#include <Eigen/Eigenvalues>
#include <numeric>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "vloc/geometry/triangulation.h"
#include "vloc/mapping/internal/pair_geometry.h"
#include "vloc/mapping/internal/track_sets.h"
#include "vloc/mapping/internal/viewing_geometry.h"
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

using Observation = TrackObservation;
using internal::Undistort;
using internal::UndistortedKeyframe;

}  // namespace

Result<TriangulatedTracks> TriangulateBuiltin(const std::vector<Camera>& cameras,
                                              const std::vector<MappingKeyframe>& keyframes,
                                              const std::vector<std::pair<int, int>>& pairs,
                                              const MapBuildOptions& options, MapBuildStats* stats,
                                              const GivenTracks* given) {
  MapBuildStats& st = *stats;
  const DescriptorType type = keyframes.front().features.descriptor_type;
  const int dim = keyframes.front().features.descriptors.cols;
  const int cv_type = type == DescriptorType::kFloat ? CV_32FC1 : CV_8UC1;
  std::vector<size_t> offsets(keyframes.size() + 1, 0);
  for (size_t i = 0; i < keyframes.size(); ++i) offsets[i + 1] = offsets[i] + keyframes[i].features.size();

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
    if (d.empty() || !undistorted[i].valid[k] || (given && !given->use_depth)) return 0.0;
    const double z = d[k];
    return (z > 0 && z <= options.max_depth_m) ? z : 0.0;
  };

  for (size_t i = 0; i < keyframes.size(); ++i) {
    for (size_t k = 0; k < keyframes[i].features.size(); ++k) st.keypoints_with_depth += depth_of(i, k) > 0 ? 1 : 0;
  }

  // 1. Association (unless the tracks are given).
  std::vector<std::vector<Observation>> tracks;
  std::vector<Eigen::Vector3d> track_points;  // given tracks' positions, for the sub-pixel scale
  if (given) {
    for (const TriangulatedTrack& track : given->tracks) {
      if (static_cast<int>(track.observations.size()) < options.min_views) continue;
      tracks.push_back(track.observations);
      track_points.push_back(track.point_in_map);
    }
  } else {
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
    // Pairs in the order of the later keyframe, then the earlier one (the merge order of equal
    // descriptor distances depends on it).
    std::vector<std::pair<int, int>> ordered = pairs;
    std::sort(ordered.begin(), ordered.end(), [](const std::pair<int, int>& x, const std::pair<int, int>& y) {
      return std::make_pair(x.second, x.first) < std::make_pair(y.second, y.first);
    });
    for (const auto& [pair_j, pair_i] : ordered) {
      const size_t i = static_cast<size_t>(pair_i), j = static_cast<size_t>(pair_j);
      const FeatureSet& target = keyframes[i].features;
      if (target.empty()) continue;
      {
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
  }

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
    for (size_t t = 0; t < tracks.size(); ++t) {
      std::vector<Observation>& track = tracks[t];
      const Observation ref = track[track.size() / 2];
      if (gray[ref.keyframe].empty()) {
        aligned_tracks.push_back(std::move(track));
        continue;
      }
      const Keypoint& rk = keyframes[ref.keyframe].features.keypoints[ref.keypoint];
      // The point from the track's first depth, for the scale of each view relative to the
      // reference (1 without a depth).
      std::optional<Eigen::Vector3d> point_in_map;
      if (options.subpixel_scale && !track_points.empty()) {
        point_in_map = track_points[t];
      } else if (options.subpixel_scale) {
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

  // 3. Filtering.
  TriangulatedTracks out;
  out.keypoints = std::move(keypoints_out);
  out.cam_from_map = cam_from_map;
  std::vector<Eigen::Vector3d> centers;
  for (const Rigid3d& pose : cam_from_map) centers.push_back(pose.Inverse().translation);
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
    const internal::ViewingGeometry geometry = internal::ComputeViewingGeometry(x, centers, kept);
    if (!geometry.ok) continue;
    if (options.max_point_distance_m > 0 && geometry.min_distance_m > options.max_point_distance_m) {
      ++st.dropped_distance;
      continue;
    }
    if (!has_depth && geometry.parallax_rad * kRadToDeg < options.min_parallax_deg) {
      ++st.dropped_parallax;
      continue;
    }
    out.tracks.push_back({x, std::move(kept)});
  }
  return out;
}

}  // namespace vloc
