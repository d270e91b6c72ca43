// `vloc map ...`: build, inspect, export and import prior maps (issue 6, paper Sec. III-A).
//   vloc map build --sequence DIR [--sequence DIR2 ...] --features NAME --out MAP [--poses FILE]
//                  [--model-dir D] [--triangulator colmap|builtin] [--keep-work DIR]
//                  [--max-keyframes N] [--keyframe-distance M] [--keyframe-angle DEG]
//                  [--refine-poses]  (poses refined too, with the reference poses as priors)
//                  [--config FILE]   (YAML, keys in mapping/map_build_config.h; flags win)
//   vloc map info MAP [--json]
//   vloc map export-ply MAP OUT.ply [--ascii]
//   vloc map import-colmap --model DIR --images DIR --features NAME --out MAP [--model-dir D]
// NAME is `orb` (the handcrafted baseline map) or a learned model (xfeat, superpoint, ...).

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command_table.h"
#include "extractor_by_name.h"
#include "vloc/dataset/image_file.h"
#include "vloc/dataset/open_sequence.h"
#include "vloc/dataset/trajectory_io.h"
#include "vloc/map/map_io.h"
#include "vloc/mapping/colmap_model.h"
#include "vloc/mapping/map_build_config.h"
#include "vloc/mapping/sequence_mapper.h"
#include "vloc/util/file.h"
#include "vloc/util/progress.h"
#include "vloc/util/timer.h"

namespace vloc::apps {
namespace {

// The extractor flags (--features NAME, --max-keypoints, --model-dir, --backend, --threads), as
// the other commands that extract features register them (extractor_by_name.h).
ExtractorFlags MapExtractorFlags() {
  ExtractorFlags flags;
  flags.name = "xfeat";
  flags.flag = "--features";
  return flags;
}

// The extractor the flags name, as a FeatureFunction (holds the extractor).
Result<FeatureFunction> MakeFeatureFunction(const ExtractorFlags& flags) {
  VLOC_ASSIGN_OR_RETURN(ExtractorFunction extract, MakeExtractorByName(flags));
  return FeatureFunction(std::move(extract));
}

constexpr const char* kFeatureNames = "orb | xfeat | superpoint | alike_t | disk | d2net";

std::string FeatureTag(const std::string& name) {
  const size_t slash = name.find_last_of('/');
  return slash == std::string::npos ? name : name.substr(slash + 1);
}

Status SaveAndSummarize(const PriorMap& map, const std::string& out, const MapBuildStats& build,
                        double features_ms, double total_ms) {
  VLOC_RETURN_IF_ERROR(SaveMap(map, out));
  std::error_code error;
  const auto bytes = std::filesystem::file_size(out, error);
  const size_t keyframes = map.keyframes().size();
  std::printf("map: %zu keyframes, %zu points, %zu observations, %.1f KB (%.1f KB per keyframe) -> %s\n",
              keyframes, map.points().size(), map.num_observations(), bytes / 1024.0,
              keyframes ? bytes / 1024.0 / keyframes : 0.0, out.c_str());
  std::printf("points: %lld associated tracks, %lld triangulated, %lld kept (%.1f per keyframe); "
              "%.1f keypoints per keyframe with a map point, %.2f views per point; %lld keyframe pairs\n",
              build.tracks, build.triangulated, build.points,
              keyframes ? static_cast<double>(build.points) / keyframes : 0.0,
              keyframes ? static_cast<double>(map.num_observations()) / keyframes : 0.0,
              map.points().empty() ? 0.0 : static_cast<double>(map.num_observations()) / map.points().size(),
              build.pairs);
  std::printf("time: %.1f s total, %.0f ms per keyframe (features %.0f, association %.0f, "
              "triangulation %.0f, refinement %.0f ms in all)\n",
              total_ms / 1000.0, keyframes ? total_ms / keyframes : 0.0, features_ms,
              build.association_ms, build.triangulation_ms, build.refinement_ms);
  return Status::Ok();
}

struct BuildFlags {
  std::vector<std::string> sequences;  // one or more recordings of the same place
  std::string poses;
  std::string out;
  std::string config;
  // Unset: the config's value, else the default of SequenceMapOptions.
  std::optional<size_t> max_keyframes;
  std::optional<double> keyframe_distance_m;
  std::optional<double> keyframe_angle_deg;
  bool refine_poses = false;  // set: on whatever the config says
  std::string triangulator;   // empty: the config's, else the default
  std::string keep_work;      // the COLMAP back-end's work folder, kept
  ExtractorFlags features = MapExtractorFlags();
};

Status RunBuild(const BuildFlags& flags) {
  Stopwatch total;
  std::vector<Sequence> sequences;
  for (const std::string& dir : flags.sequences) {
    VLOC_ASSIGN_OR_RETURN(Sequence sequence, OpenSequence(dir));
    sequences.push_back(std::move(sequence));
  }
  std::optional<Trajectory> poses;
  if (!flags.poses.empty()) {
    if (sequences.size() != 1) return InvalidArgument("map build: --poses goes with one --sequence only");
    VLOC_ASSIGN_OR_RETURN(poses, ReadTrajectory(flags.poses));
  }
  VLOC_ASSIGN_OR_RETURN(SequenceMapOptions options,
                        LoadSequenceMapOptions(sequences.front().sensor(), flags.config));
  if (flags.max_keyframes) options.max_keyframes = *flags.max_keyframes;
  if (flags.keyframe_distance_m) options.keyframe_distance_m = *flags.keyframe_distance_m;
  if (flags.keyframe_angle_deg) options.keyframe_angle_deg = *flags.keyframe_angle_deg;
  if (flags.refine_poses) options.build.refine_poses = true;
  if (flags.triangulator == "colmap") {
    options.build.triangulator = MapTriangulator::kColmap;
  } else if (flags.triangulator == "builtin") {
    options.build.triangulator = MapTriangulator::kBuiltin;
  } else if (!flags.triangulator.empty()) {
    return InvalidArgument("--triangulator must be colmap or builtin, not '" + flags.triangulator + "'");
  }
  if (!flags.keep_work.empty()) options.build.colmap.work_dir = flags.keep_work;
  VLOC_RETURN_IF_ERROR(options.Validate());
  VLOC_ASSIGN_OR_RETURN(const FeatureFunction extract, MakeFeatureFunction(flags.features));
  std::unique_ptr<ProgressBar> bar;
  const ProgressFunction progress = [&bar](size_t done, size_t count) {
    if (!bar) bar = std::make_unique<ProgressBar>("map build", static_cast<long long>(count));
    bar->Update(static_cast<long long>(done));
    if (done == count) {
      bar->Finish();
      bar.reset();
    }
  };
  std::vector<const Sequence*> sequence_list;
  for (const Sequence& sequence : sequences) sequence_list.push_back(&sequence);
  std::vector<const Trajectory*> poses_list;
  if (poses) poses_list.push_back(&*poses);
  SequenceMapStats stats;
  VLOC_ASSIGN_OR_RETURN(PriorMap map, BuildMapFromSequences(sequence_list, poses_list, extract, options, progress,
                                                            &stats));
  return SaveAndSummarize(map, flags.out, stats.build, stats.features_ms, total.ElapsedMs());
}

struct ImportFlags {
  std::string model;
  std::string images;
  std::string out;
  ExtractorFlags features = MapExtractorFlags();
};

Status RunImportColmap(const ImportFlags& flags) {
  Stopwatch total;
  VLOC_ASSIGN_OR_RETURN(const ColmapModel model, ReadColmapModel(flags.model));
  if (model.images.empty()) return InvalidArgument(flags.model + ": the COLMAP model has no images");
  if (!IsDirectory(flags.images)) return NotFound("image folder " + flags.images + " does not exist");
  // The map's cameras: the COLMAP cameras the images use, in order of first use.
  std::vector<Camera> cameras;
  std::map<uint32_t, uint32_t> camera_index;
  for (const ColmapImage& image : model.images) {
    if (camera_index.count(image.camera_id) != 0) continue;
    const auto it = model.cameras.find(image.camera_id);
    if (it == model.cameras.end()) {
      return InvalidArgument(flags.model + ": image " + image.name + " uses camera " +
                             std::to_string(image.camera_id) + ", which the model does not define");
    }
    camera_index[image.camera_id] = static_cast<uint32_t>(cameras.size());
    cameras.push_back(it->second);
  }
  VLOC_ASSIGN_OR_RETURN(const FeatureFunction extract, MakeFeatureFunction(flags.features));
  std::vector<MappingKeyframe> keyframes;
  ProgressBar bar("import", static_cast<long long>(model.images.size()));
  Stopwatch features_clock;
  for (const ColmapImage& image : model.images) {
    const std::string path = JoinPath(flags.images, image.name);
    if (!FileExists(path)) return NotFound("image " + path + " (named in " + flags.model + ") not found");
    VLOC_ASSIGN_OR_RETURN(const cv::Mat pixels, ReadImageFile(path, cv::IMREAD_UNCHANGED));
    const uint32_t camera_number = camera_index.at(image.camera_id);
    const Camera& camera = cameras[camera_number];
    if (pixels.cols != camera.width() || pixels.rows != camera.height()) {
      return InvalidArgument(path + ": size " + std::to_string(pixels.cols) + "x" +
                             std::to_string(pixels.rows) + " differs from its COLMAP camera's " +
                             std::to_string(camera.width()) + "x" + std::to_string(camera.height()));
    }
    MappingKeyframe kf;
    kf.timestamp_s = image.image_id;
    kf.name = image.name;
    kf.cam_from_map = image.cam_from_world;
    kf.camera = camera_number;
    VLOC_ASSIGN_OR_RETURN(kf.features, extract(pixels));
    keyframes.push_back(std::move(kf));
    bar.Update(static_cast<long long>(keyframes.size()));
  }
  bar.Finish();
  const double features_ms = features_clock.ElapsedMs();
  MapBuildStats stats;
  MapBuildOptions options;
  options.association_window = 10;
  VLOC_ASSIGN_OR_RETURN(PriorMap map, BuildMap(cameras, keyframes, options, &stats));
  return SaveAndSummarize(map, flags.out, stats, features_ms, total.ElapsedMs());
}

Status RunInfo(const std::string& path, bool json) {
  Stopwatch clock;
  VLOC_ASSIGN_OR_RETURN(const PriorMap map, LoadMap(path));
  const double load_ms = clock.ElapsedMs();
  std::error_code error;
  const double bytes = static_cast<double>(std::filesystem::file_size(path, error));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const MapPoint& p : map.points()) {
    lo = lo.cwiseMin(p.position_in_map);
    hi = hi.cwiseMax(p.position_in_map);
  }
  for (const MapKeyframe& kf : map.keyframes()) {
    lo = lo.cwiseMin(kf.center_in_map());
    hi = hi.cwiseMax(kf.center_in_map());
  }
  const size_t keyframes = map.keyframes().size(), points = map.points().size();
  const MapMetadata& meta = map.metadata();
  const std::string type = meta.descriptor_type == DescriptorType::kFloat ? "float" : "binary";
  const bool empty = keyframes == 0 && points == 0;
  if (json) {
    nlohmann::json j;
    j["file"] = path;
    j["keyframes"] = keyframes;
    j["points"] = points;
    j["observations"] = map.num_observations();
    j["file_bytes"] = static_cast<long long>(bytes);
    j["feature"] = meta.feature_model;
    j["descriptor_type"] = type;
    j["descriptor_dim"] = meta.descriptor_dim;
    j["cameras"] = meta.cameras.size();
    j["bytes_per_keyframe"] = keyframes ? bytes / keyframes : 0.0;
    j["bytes_per_point"] = points ? bytes / points : 0.0;
    j["extent_min"] = empty ? std::vector<double>{} : std::vector<double>{lo.x(), lo.y(), lo.z()};
    j["extent_max"] = empty ? std::vector<double>{} : std::vector<double>{hi.x(), hi.y(), hi.z()};
    j["load_ms"] = load_ms;
    j["build_options"] = meta.build_options;
    std::printf("%s\n", j.dump(2).c_str());
    return Status::Ok();
  }
  std::printf("map %s\n", path.c_str());
  std::printf("  feature      %s (%s, %d)\n", meta.feature_model.c_str(), type.c_str(), meta.descriptor_dim);
  std::printf("  keyframes    %zu\n  points       %zu\n  observations %zu\n", keyframes, points,
              map.num_observations());
  std::printf("  file         %.0f bytes (%.1f KB per keyframe, %.0f bytes per point)\n", bytes,
              keyframes ? bytes / 1024.0 / keyframes : 0.0, points ? bytes / points : 0.0);
  if (!empty) {
    std::printf("  extent       [%.2f %.2f %.2f] .. [%.2f %.2f %.2f] m\n", lo.x(), lo.y(), lo.z(),
                hi.x(), hi.y(), hi.z());
  }
  for (const Camera& camera : meta.cameras) std::printf("  camera       %s\n", camera.ToString().c_str());
  std::printf("  loaded in    %.1f ms\n", load_ms);
  return Status::Ok();
}

// Points in grey (tinted by height), camera centres in red; binary little-endian unless ascii.
Status RunExportPly(const std::string& map_path, const std::string& out, bool ascii) {
  VLOC_ASSIGN_OR_RETURN(const PriorMap map, LoadMap(map_path));
  struct Vertex {
    float x, y, z;
    uint8_t r, g, b;
  };
  std::vector<Vertex> vertices;
  double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
  for (const MapPoint& p : map.points()) {
    z_lo = std::min(z_lo, p.position_in_map.z());
    z_hi = std::max(z_hi, p.position_in_map.z());
  }
  for (const MapPoint& p : map.points()) {
    const double t = z_hi > z_lo ? (p.position_in_map.z() - z_lo) / (z_hi - z_lo) : 0.5;
    const auto level = static_cast<uint8_t>(90 + 140 * t);
    vertices.push_back({static_cast<float>(p.position_in_map.x()), static_cast<float>(p.position_in_map.y()),
                        static_cast<float>(p.position_in_map.z()), level, level, static_cast<uint8_t>(255 - level / 2)});
  }
  for (const MapKeyframe& kf : map.keyframes()) {
    const Eigen::Vector3d c = kf.center_in_map();
    vertices.push_back({static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()), 255, 0, 0});
  }
  std::ostringstream ply;
  ply << "ply\nformat " << (ascii ? "ascii" : "binary_little_endian") << " 1.0\n"
      << "comment vloc map " << FeatureTag(map_path) << ": " << map.points().size()
      << " points, then " << map.keyframes().size() << " camera centres (red)\n"
      << "element vertex " << vertices.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  std::string contents = ply.str();
  for (const Vertex& v : vertices) {
    if (ascii) {
      char line[128];
      std::snprintf(line, sizeof(line), "%.6g %.6g %.6g %d %d %d\n", v.x, v.y, v.z, v.r, v.g, v.b);
      contents += line;
    } else {
      contents.append(reinterpret_cast<const char*>(&v.x), 12);
      contents.append(reinterpret_cast<const char*>(&v.r), 3);
    }
  }
  VLOC_RETURN_IF_ERROR(WriteFileAtomically(out, contents));
  std::printf("wrote %s: %zu points and %zu camera centres\n", out.c_str(), map.points().size(),
              map.keyframes().size());
  return Status::Ok();
}

}  // namespace

void RegisterMapCommands(CLI::App& root, CommandTable& table) {
  CLI::App* group = root.add_subcommand("map", "Build, inspect, export and import prior maps");
  group->require_subcommand(1);

  auto build = std::make_shared<BuildFlags>();
  CLI::App* b = table.Add(*group, "build", "Build a prior map from a posed sequence",
                          [build] { return RunBuild(*build); });
  b->add_option("--sequence", build->sequences,
                "Sequence folder; repeat it for several recordings of one place whose poses share a frame")
      ->required();
  b->add_option("--out", build->out, "Output map file (.vmap)")->required();
  b->add_option("--poses", build->poses, "Poses file (TUM/EuRoC/KITTI) instead of the reference poses");
  b->add_option("--config", build->config,
                "YAML options over the sensor's defaults (vloc config map prints them); flags "
                "override it");
  b->add_option("--max-keyframes", build->max_keyframes, "Keep at most N keyframes (default 0: all)");
  b->add_option("--keyframe-distance", build->keyframe_distance_m,
                "New keyframe after this many metres (default 0.3)");
  b->add_option("--keyframe-angle", build->keyframe_angle_deg,
                "... or this many degrees of rotation (default 8)");
  b->add_flag("--refine-poses", build->refine_poses,
              "Refine the keyframe poses too, with the reference poses as priors (build.refine_poses)");
  b->add_option("--triangulator", build->triangulator,
                "colmap (colmap point_triangulator on vloc's features and matches) or builtin "
                "(build.triangulator)");
  b->add_option("--keep-work", build->keep_work,
                "Keep the COLMAP back-end's database, models and log in this folder");
  AddExtractorOptions(b, &build->features, kFeatureNames);

  auto info = std::make_shared<std::pair<std::string, bool>>("", false);
  CLI::App* i = table.Add(*group, "info", "Counts, size and extent of a map",
                          [info] { return RunInfo(info->first, info->second); });
  i->add_option("map", info->first, "Map file")->required();
  i->add_flag("--json", info->second, "Print JSON");

  auto ply = std::make_shared<std::tuple<std::string, std::string, bool>>();
  CLI::App* e = table.Add(*group, "export-ply", "Write points and camera centres as a PLY file",
                          [ply] { return RunExportPly(std::get<0>(*ply), std::get<1>(*ply), std::get<2>(*ply)); });
  e->add_option("map", std::get<0>(*ply), "Map file")->required();
  e->add_option("out", std::get<1>(*ply), "Output .ply")->required();
  e->add_flag("--ascii", std::get<2>(*ply), "ASCII PLY instead of binary");

  auto import = std::make_shared<ImportFlags>();
  CLI::App* c = table.Add(*group, "import-colmap",
                          "Triangulate features on the cameras and poses of a COLMAP sparse model",
                          [import] { return RunImportColmap(*import); });
  c->add_option("--model", import->model, "COLMAP sparse model folder (text or binary)")->required();
  c->add_option("--images", import->images, "Image folder")->required();
  c->add_option("--out", import->out, "Output map file (.vmap)")->required();
  AddExtractorOptions(c, &import->features, kFeatureNames);
  RegisterMapRetrievalCommand(*group, table);  // map_retrieval_command.cc
}

}  // namespace vloc::apps
