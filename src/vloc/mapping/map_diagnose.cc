// vloc_mapping_diagnose SYNTH_DIR SESSION CONFIG... | --rgbd SEQUENCE MAP...: where map building on a session of the
// synthetic world (`vloc synth`) loses keypoints and where its errors come from, against the
// world's exact geometry (synth/world.h). A measurement tool, not a test.
//
// Features are extracted once (XFeat, 1000 keypoints, $VLOC_MODEL_DIR or the default model
// folder); then for every CONFIG (a `vloc map build --config` YAML file, or "-" for the defaults;
// its keyframe keys are ignored after the first) the depths are recomputed, the map is built and
// it prints:
//   - the stereo depths' error against the ray-cast true depth (first config only);
//   - the builder's funnel (keypoints, with depth, tracks, triangulated, each filter's drops);
//   - the points' distance to the true surface (RMS, median, p90), points per keyframe, ms per
//     keyframe;
//   - the surface error binned by per-point attributes (views, parallax, distance, reprojection
//     RMS, position sigma, stereo-vs-point depth disagreement, association spread = how far apart
//     the true surface points behind the observations are) to see which predict the outliers.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "vloc/dataset/open_sequence.h"
#include "vloc/features/model_registry.h"
#include "vloc/map/map_io.h"
#include "vloc/mapping/internal/error_summary.h"
#include "vloc/mapping/internal/session_world.h"
#include "vloc/mapping/map_build_config.h"
#include "vloc/mapping/sequence_mapper.h"
#include "vloc/optim/reprojection_costs.h"
#include "vloc/synth/world.h"
#include "vloc/util/timer.h"

namespace {

using vloc::synth::Triangle;

using vloc::internal::ErrorSummary;
using vloc::internal::SummarizeErrors;

struct PointInfo {
  double error = 0;        // distance to the true surface
  double views = 0;
  double parallax_deg = 0;
  double distance_m = 0;   // to the nearest observing camera
  double reprojection_px = 0;
  double sigma_m = 0;
  double depth_disagreement = 0;  // max |stereo depth - point depth| / depth over observations with depth
  double spread_m = 0;     // max distance between true surface points behind the observations
  double with_depth = 0;   // observations with a depth
  int redundancy = 0;      // residual rows - 3
};

void PrintBins(const std::vector<PointInfo>& points, const char* name,
               const std::function<double(const PointInfo&)>& attribute, const std::vector<double>& edges) {
  std::printf("  by %-18s", name);
  for (size_t b = 0; b + 1 < edges.size(); ++b) {
    std::vector<double> errors;
    for (const PointInfo& p : points) {
      const double a = attribute(p);
      if (a >= edges[b] && a < edges[b + 1]) errors.push_back(p.error);
    }
    const ErrorSummary s = SummarizeErrors(errors);
    std::printf(" [%g,%g): %zu rms %.3f med %.3f |", edges[b], edges[b + 1], s.n, s.rms, s.median);
  }
  std::printf("\n");
}

// --rgbd SEQUENCE MAP...: the maps' points against the depth images of the keyframes that do not
// observe them (independent of the depths a point was built from): per map, the median |depth
// image - point depth| and the fractions within 2 and 5 cm, over projections into keyframes
// where the point is inside the image and the depth is valid and within 0.3 m (nearer depths are
// taken as occlusions).
int RgbdCheck(int argc, char** argv) {
  const auto sequence = vloc::OpenSequence(argv[2]);
  if (!sequence.ok()) return std::fprintf(stderr, "%s\n", sequence.status().ToString().c_str()), 3;
  for (int m = 3; m < argc; ++m) {
    const auto map = vloc::LoadMap(argv[m]);
    if (!map.ok()) return std::fprintf(stderr, "%s\n", map.status().ToString().c_str()), 3;
    const vloc::Camera& camera = map->metadata().cameras.front();
    std::vector<cv::Mat> depth;
    for (const vloc::MapKeyframe& kf : map->keyframes()) {
      size_t best = 0;
      for (size_t i = 0; i < sequence->size(); ++i) {
        if (std::abs(sequence->timestamp_s(i) - kf.timestamp_s) < std::abs(sequence->timestamp_s(best) - kf.timestamp_s)) best = i;
      }
      auto frame = sequence->LoadFrame(best);
      if (!frame.ok()) return std::fprintf(stderr, "%s\n", frame.status().ToString().c_str()), 3;
      depth.push_back(frame->depth);
    }
    std::vector<double> errors;
    for (const vloc::MapPoint& p : map->points()) {
      std::vector<char> observes(map->keyframes().size(), 0);
      for (const vloc::MapObservation& o : p.observations) observes[o.keyframe.value] = 1;
      for (size_t k = 0; k < map->keyframes().size(); ++k) {
        if (observes[k] || depth[k].empty()) continue;
        const Eigen::Vector3d in_cam = map->keyframes()[k].cam_from_map * p.position_in_map;
        Eigen::Vector2d pixel;
        if (camera.Project(in_cam, &pixel) != vloc::ProjectionStatus::kSuccessful) continue;
        const int x = static_cast<int>(std::lround(pixel.x())), y = static_cast<int>(std::lround(pixel.y()));
        if (x < 0 || y < 0 || x >= depth[k].cols || y >= depth[k].rows) continue;
        const float z = depth[k].at<float>(y, x);
        if (!(z > 0)) continue;
        const double e = z - in_cam.z();
        if (std::abs(e) <= 0.3) errors.push_back(std::abs(e));
      }
    }
    std::sort(errors.begin(), errors.end());
    size_t within2 = 0, within5 = 0;
    for (double e : errors) {
      within2 += e <= 0.02 ? 1 : 0;
      within5 += e <= 0.05 ? 1 : 0;
    }
    const double n = std::max<double>(1.0, static_cast<double>(errors.size()));
    std::printf("RGBD %s: %zu points, %zu projections; |depth error| median %.4f m, within 2 cm %.1f %%, "
                "within 5 cm %.1f %%\n", argv[m], map->points().size(), errors.size(),
                errors.empty() ? 0.0 : errors[errors.size() / 2], 100.0 * within2 / n, 100.0 * within5 / n);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 4 && std::string(argv[1]) == "--rgbd") return RgbdCheck(argc, argv);
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s SYNTH_DIR SESSION CONFIG... (CONFIG '-' = defaults)\n", argv[0]);
    return 2;
  }
  const auto session_world = vloc::internal::SessionWorld(argv[1], argv[2]);
  if (!session_world.ok()) {
    return std::fprintf(stderr, "%s\n", session_world.status().ToString().c_str()), 3;
  }
  const auto sequence = vloc::OpenSequence(std::string(argv[1]) + "/" + argv[2]);
  if (!sequence.ok()) return std::fprintf(stderr, "%s\n", sequence.status().ToString().c_str()), 3;
  const vloc::synth::World& world = *session_world;
  const std::vector<Triangle> triangles = world.Triangles();

  vloc::LearnedExtractorOptions extractor_options;
  extractor_options.model = vloc::LearnedModel::kXFeat;
  extractor_options.selection.max_keypoints = 1000;
  vloc::BackendOptions backend_options;
  backend_options.num_threads = 2;
  auto extractor = vloc::CreateLearnedExtractor(extractor_options, vloc::BackendType::kOnnxRuntime, backend_options);
  if (!extractor.ok()) return std::fprintf(stderr, "%s\n", extractor.status().ToString().c_str()), 3;
  vloc::FeatureFunction extract = [&](const cv::Mat& image) -> vloc::Result<vloc::FeatureSet> {
    return (*extractor)->Extract(image);
  };

  std::vector<vloc::MappingKeyframe> base;
  vloc::SequenceMapStats load_stats;
  const vloc::Camera& camera = sequence->calibration().camera;
  const double baseline = sequence->calibration().baseline_m;
  for (int c = 3; c < argc; ++c) {
    vloc::SequenceMapOptions options;
    if (std::string(argv[c]) != "-") {
      auto config = vloc::ConfigFile::Load(argv[c]);
      if (!config.ok()) return std::fprintf(stderr, "%s\n", config.status().ToString().c_str()), 3;
      const vloc::Status status = vloc::ReadSequenceMapOptions(*config, &options);
      if (!status.ok()) return std::fprintf(stderr, "%s\n", status.ToString().c_str()), 3;
    }
    options.build.virtual_baseline_m = baseline;
    if (base.empty()) {
      vloc::SequenceMapOptions load = options;
      load.build.subpixel_refinement = true;  // keep the images
      auto keyframes = vloc::LoadMappingKeyframes(*sequence, nullptr, extract, load, nullptr, &load_stats);
      if (!keyframes.ok()) return std::fprintf(stderr, "%s\n", keyframes.status().ToString().c_str()), 3;
      base = std::move(*keyframes);
    }
    std::vector<vloc::MappingKeyframe> keyframes = base;
    vloc::Stopwatch depth_clock;
    for (size_t k = 0; k < keyframes.size(); ++k) {
      auto frame = sequence->LoadFrame(load_stats.keyframe_frames[k]);
      if (!frame.ok()) return std::fprintf(stderr, "%s\n", frame.status().ToString().c_str()), 3;
      const vloc::Status status = vloc::ComputeKeyframeDepth(*sequence, *frame, extract, options, &keyframes[k]);
      if (!status.ok()) return std::fprintf(stderr, "%s\n", status.ToString().c_str()), 3;
      if (!options.build.subpixel_refinement) keyframes[k].image = cv::Mat();
    }
    const double depth_ms = depth_clock.ElapsedMs();
    std::printf("== %s (%zu keyframes)\n", argv[c], keyframes.size());
    if (c == 3) {
      // Stereo depth against the true depth (every 5th keyframe to bound the ray casts).
      std::vector<double> relative;
      size_t with = 0, all = 0, gross = 0;
      for (size_t k = 0; k < keyframes.size(); k += 5) {
        const vloc::Rigid3d world_from_cam = keyframes[k].cam_from_map.Inverse();
        for (size_t i = 0; i < keyframes[k].features.size(); ++i) {
          ++all;
          const float z = keyframes[k].depth_m.empty() ? 0.F : keyframes[k].depth_m[i];
          if (!(z > 0)) continue;
          ++with;
          const vloc::Keypoint& kp = keyframes[k].features.keypoints[i];
          const Eigen::Vector3d ray = camera.Unproject(Eigen::Vector2d(kp.x, kp.y));
          const auto hit = world.RayCast(world_from_cam.translation, world_from_cam.rotation * ray.normalized());
          if (!hit) continue;
          const double true_z = hit->distance * ray.normalized().z();
          relative.push_back(std::abs(z - true_z) / true_z);
          if (relative.back() > 0.1) ++gross;
        }
      }
      const ErrorSummary s = SummarizeErrors(relative);
      std::printf("stereo depth: %zu of %zu keypoints (%.1f %%); relative error rms %.4f median %.4f p90 %.4f; "
                  "> 10 %%: %zu\n", with, all, 100.0 * with / std::max<size_t>(all, 1), s.rms, s.median, s.p90,
                  gross);
    }
    vloc::MapBuildStats st;
    vloc::Stopwatch build_clock;
    auto map = vloc::BuildMap(camera, keyframes, options.build, &st);
    const double build_ms = build_clock.ElapsedMs();
    if (!map.ok()) return std::fprintf(stderr, "%s\n", map.status().ToString().c_str()), 3;
    const double n_kf = static_cast<double>(keyframes.size());
    std::printf("association: %lld projection matches, %lld epipolar matches, %lld conflicting matches\n",
                st.projection_matches, st.epipolar_matches, st.conflicting_matches);
    std::printf("funnel: %lld keypoints, %lld with depth, %lld tracks, %lld triangulated; dropped views %lld "
                "reprojection %lld redundancy %lld sigma %lld disagreement %lld distance %lld parallax %lld; %lld points (%.1f per kf), "
                "%lld obs\n",
                st.keypoints, st.keypoints_with_depth, st.tracks, st.triangulated, st.dropped_views,
                st.dropped_reprojection, st.dropped_redundancy, st.dropped_sigma, st.dropped_depth_disagreement, st.dropped_distance, st.dropped_parallax, st.points,
                st.points / n_kf, st.observations);
    std::printf("time per kf: depth %.1f ms, build %.1f ms (association %.1f, subpixel %.1f, refinement %.1f)\n",
                depth_ms / n_kf, build_ms / n_kf, st.association_ms / n_kf, st.subpixel_ms / n_kf,
                st.refinement_ms / n_kf);

    std::vector<PointInfo> infos;
    vloc::optim::PinholeIntrinsics intrinsics{camera.fx(), camera.fy(), camera.cx(), camera.cy(),
                                              options.build.virtual_baseline_m};
    for (const vloc::MapPoint& p : map->points()) {
      PointInfo info;
      const Eigen::Vector3d& x = p.position_in_map;
      info.error = vloc::synth::DistanceToSurface(x, triangles);
      info.views = static_cast<double>(p.observations.size());
      info.distance_m = p.min_distance_m;
      std::vector<Eigen::Vector3d> directions, truths;
      double squared = 0;
      Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
      for (const vloc::MapObservation& o : p.observations) {
        const vloc::MapKeyframe& kf = map->keyframes()[o.keyframe.value];
        const vloc::Keypoint& kp = kf.keypoints[o.keypoint];
        const Eigen::Vector3d in_cam = kf.cam_from_map * x;
        const Eigen::Vector3d center = kf.center_in_map();
        directions.push_back((center - x).normalized());
        const Eigen::Vector2d pixel(camera.fx() * in_cam.x() / in_cam.z() + camera.cx(),
                                    camera.fy() * in_cam.y() / in_cam.z() + camera.cy());
        squared += (pixel - Eigen::Vector2d(kp.x, kp.y)).squaredNorm();
        const float z = keyframes[o.keyframe.value].depth_m.empty() ? 0.F
                                                                    : keyframes[o.keyframe.value].depth_m[o.keypoint];
        vloc::optim::PixelObservation obs;
        obs.pixel = Eigen::Vector2d(kp.x, kp.y);
        obs.sigma_px = options.build.pixel_sigma_px;
        if (z > 0 && z <= options.build.max_depth_m) {
          info.with_depth += 1;
          info.depth_disagreement = std::max(info.depth_disagreement, std::abs(z - in_cam.z()) / in_cam.z());
          obs.right_u = kp.x - camera.fx() * options.build.virtual_baseline_m / z;
        }
        double residual[3];
        Eigen::Matrix3d d;
        if (vloc::optim::ProjectionResidual(intrinsics, obs, in_cam, residual, &d)) {
          info.redundancy += obs.residual_size();
          const Eigen::MatrixXd j = d.topRows(obs.residual_size()) * kf.cam_from_map.rotation.toRotationMatrix();
          information += j.transpose() * j;
        }
        const Eigen::Vector3d ray = kf.cam_from_map.rotation.inverse() *
                                    camera.Unproject(Eigen::Vector2d(kp.x, kp.y)).normalized();
        const auto hit = world.RayCast(center, ray);
        if (hit) truths.push_back(hit->point);
      }
      info.redundancy -= 3;
      info.reprojection_px = std::sqrt(squared / p.observations.size());
      const double min_eig =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(information, Eigen::EigenvaluesOnly).eigenvalues()(0);
      info.sigma_m = min_eig > 0 ? 1.0 / std::sqrt(min_eig) : 1e9;
      for (size_t a = 0; a < directions.size(); ++a) {
        for (size_t b = a + 1; b < directions.size(); ++b) {
          info.parallax_deg = std::max(info.parallax_deg,
                                       std::acos(std::clamp(directions[a].dot(directions[b]), -1.0, 1.0)) * 180 / M_PI);
        }
      }
      for (size_t a = 0; a < truths.size(); ++a) {
        for (size_t b = a + 1; b < truths.size(); ++b) {
          info.spread_m = std::max(info.spread_m, (truths[a] - truths[b]).norm());
        }
      }
      infos.push_back(info);
    }
    std::vector<double> errors;
    for (const PointInfo& i : infos) errors.push_back(i.error);
    const ErrorSummary s = SummarizeErrors(errors);
    std::printf("RESULT %s: points/kf %.1f  surface rms %.4f median %.4f p90 %.4f m  (%zu points)\n", argv[c],
                st.points / n_kf, s.rms, s.median, s.p90, s.n);
    PrintBins(infos, "views", [](const PointInfo& p) { return p.views; }, {2, 3, 4, 6, 10, 1000});
    PrintBins(infos, "with depth", [](const PointInfo& p) { return p.with_depth; }, {0, 1, 2, 3, 5, 1000});
    PrintBins(infos, "parallax deg", [](const PointInfo& p) { return p.parallax_deg; }, {0, 1, 2, 5, 10, 20, 180});
    PrintBins(infos, "distance m", [](const PointInfo& p) { return p.distance_m; }, {0, 2, 4, 6, 10, 20, 1000});
    PrintBins(infos, "reprojection px", [](const PointInfo& p) { return p.reprojection_px; },
              {0, 0.25, 0.5, 1, 2, 4, 1000});
    PrintBins(infos, "sigma m", [](const PointInfo& p) { return p.sigma_m; }, {0, 0.01, 0.02, 0.05, 0.1, 0.2, 1e10});
    PrintBins(infos, "depth disagreement", [](const PointInfo& p) { return p.depth_disagreement; },
              {0, 0.01, 0.02, 0.05, 0.1, 1e10});
    PrintBins(infos, "spread m", [](const PointInfo& p) { return p.spread_m; }, {0, 0.02, 0.05, 0.1, 0.3, 1, 1e10});
    // Trade-off of the post-refinement filters, applied to this map's points (build it with
    // the filters off to see the whole curve).
    for (double max_sigma : {0.2, 0.15, 0.12, 0.1}) {
      for (double max_disagreement : {1e9, 0.03, 0.02, 0.015}) {
        for (double max_distance : {1e9}) {
          std::vector<double> kept;
          for (const PointInfo& p : infos) {
            if (p.sigma_m > max_sigma || p.depth_disagreement > max_disagreement) continue;
            if (p.distance_m > max_distance) continue;
            if (p.with_depth > 0 && p.redundancy < 3) continue;
            kept.push_back(p.error);
          }
          const ErrorSummary k = SummarizeErrors(kept);
          std::printf("CURVE sigma<=%.1f disagreement<=%.3f distance<=%.0f: %.1f points/kf rms %.4f median %.4f "
                      "p90 %.4f\n", max_sigma, std::min(max_disagreement, 9.99), std::min(max_distance, 99.0), k.n / n_kf, k.rms,
                      k.median, k.p90);
        }
      }
    }
    std::fflush(stdout);
  }
  return 0;
}
