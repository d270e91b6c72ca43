#include "vloc/mapping/colmap_triangulator.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "vloc/mapping/builtin_triangulator.h"
#include "vloc/mapping/colmap_database.h"
#include "vloc/mapping/colmap_model.h"
#include "vloc/mapping/colmap_runner.h"
#include "vloc/mapping/internal/pair_geometry.h"
#include "vloc/matching/descriptor_matcher.h"
#include "vloc/util/file.h"
#include "vloc/util/timer.h"

namespace vloc {
namespace {

namespace fs = std::filesystem;

// The work folder: the given one (created, kept) or a new temporary one (removed on scope exit).
class WorkFolder {
 public:
  static Result<WorkFolder> Open(const std::string& given) {
    WorkFolder folder;
    std::error_code error;
    if (!given.empty()) {
      fs::create_directories(given, error);
      if (error || !IsDirectory(given)) {
        return InvalidArgument("work folder " + given + ": cannot create it (" +
                               (error ? error.message() : "not a folder") + ")");
      }
      folder.path_ = given;
    } else {
      std::string pattern = (fs::temp_directory_path(error) / "vloc-colmap-XXXXXX").string();
      if (error || mkdtemp(pattern.data()) == nullptr) {
        return InvalidArgument("cannot create a temporary work folder for COLMAP (" + pattern + ")");
      }
      folder.path_ = pattern;
      folder.remove_ = true;
    }
    for (const char* sub : {"input", "output", "images"}) {
      fs::create_directories(fs::path(folder.path_) / sub, error);
      if (error) {
        return InvalidArgument("work folder " + folder.path_ + ": cannot create " + sub + "/ (" +
                               error.message() + ")");
      }
    }
    return folder;
  }
  WorkFolder() = default;
  WorkFolder(WorkFolder&& other) noexcept : path_(std::move(other.path_)), remove_(other.remove_) {
    other.remove_ = false;
  }
  WorkFolder& operator=(WorkFolder&&) = delete;
  WorkFolder(const WorkFolder&) = delete;
  ~WorkFolder() {
    if (remove_) {
      std::error_code error;
      fs::remove_all(path_, error);
    }
  }
  std::string operator/(const std::string& name) const { return (fs::path(path_) / name).string(); }

 private:
  std::string path_;
  bool remove_ = false;
};

std::string ImageName(size_t keyframe) {
  char name[32];
  std::snprintf(name, sizeof(name), "kf%06zu", keyframe);
  return name;
}

// Verified matches of one pair (keypoint of the earlier keyframe j, keypoint of i).
Result<std::vector<std::pair<uint32_t, uint32_t>>> MatchPair(
    const MappingKeyframe& kf_j, const MappingKeyframe& kf_i, const internal::UndistortedKeyframe& u_j,
    const internal::UndistortedKeyframe& u_i, double focal_px, const DescriptorMatchOptions& match_options,
    double epipolar_max_px) {
  std::vector<std::pair<uint32_t, uint32_t>> out;
  if (kf_j.features.empty() || kf_i.features.empty()) return out;
  VLOC_ASSIGN_OR_RETURN(const std::vector<Match> matches, MatchFeatures(kf_j.features, kf_i.features, match_options));
  const Rigid3d i_from_j = kf_i.cam_from_map * kf_j.cam_from_map.Inverse();
  const Eigen::Matrix3d essential = Skew(i_from_j.translation) * i_from_j.rotation.toRotationMatrix();
  for (const Match& m : matches) {
    if (!u_j.valid[m.query] || !u_i.valid[m.train]) continue;
    if (internal::EpipolarDistancePx(essential, u_j.normalized[m.query], u_i.normalized[m.train], focal_px) <=
        epipolar_max_px) {
      out.emplace_back(static_cast<uint32_t>(m.query), static_cast<uint32_t>(m.train));
    }
  }
  return out;
}

std::string Number(double value) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.10g", value);
  return text;
}

}  // namespace

Status ColmapTriangulatorOptions::Validate() const {
  if (executable.empty()) return InvalidArgument("map build: colmap.executable must not be empty");
  if (min_num_matches < 1) return InvalidArgument("map build: colmap.min_num_matches must be >= 1");
  for (double v : {tri_min_angle_deg, tri_create_max_angle_error_deg, tri_continue_max_angle_error_deg,
                   filter_min_tri_angle_deg}) {
    if (!(v >= 0 && v < 90)) return InvalidArgument("map build: colmap angles must be in [0, 90) degrees");
  }
  for (double v : {tri_merge_max_reproj_error_px, tri_complete_max_reproj_error_px, filter_max_reproj_error_px}) {
    if (!(v > 0)) return InvalidArgument("map build: colmap reprojection errors must be > 0");
  }
  if (!(max_position_sigma_m >= 0)) return InvalidArgument("map build: colmap.max_position_sigma_m must be >= 0");
  if (!(max_reprojection_error_px > 0))
    return InvalidArgument("map build: colmap.max_reprojection_error_px must be > 0");
  if (!(subpixel_min_score >= -1 && subpixel_min_score <= 1))
    return InvalidArgument("map build: colmap.subpixel_min_score must be in [-1, 1]");
  if (!(subpixel_min_stddev >= 0)) return InvalidArgument("map build: colmap.subpixel_min_stddev must be >= 0");
  return Status::Ok();
}

Result<TriangulatedTracks> TriangulateWithColmap(const std::vector<Camera>& cameras,
                                                 const std::vector<MappingKeyframe>& keyframes,
                                                 const std::vector<std::pair<int, int>>& pairs,
                                                 const MapBuildOptions& options, MapBuildStats* stats) {
  MapBuildStats& st = *stats;
  const ColmapTriangulatorOptions& colmap = options.colmap;
  VLOC_ASSIGN_OR_RETURN(const WorkFolder work, WorkFolder::Open(colmap.work_dir));

  // Matches.
  Stopwatch association_clock;
  std::vector<internal::UndistortedKeyframe> undistorted;
  undistorted.reserve(keyframes.size());
  for (const MappingKeyframe& kf : keyframes) undistorted.push_back(internal::Undistort(cameras[kf.camera], kf.features));
  const bool is_binary = keyframes.front().features.descriptor_type == DescriptorType::kBinary;
  DescriptorMatchOptions match_options;
  match_options.ratio = options.ratio;
  match_options.mutual = true;
  match_options.max_distance = is_binary ? options.max_binary_distance : options.max_float_distance;
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> pair_matches(pairs.size());
  for (size_t p = 0; p < pairs.size(); ++p) {
    const auto [j, i] = pairs[p];
    const Camera& camera = cameras[keyframes[i].camera];
    VLOC_ASSIGN_OR_RETURN(pair_matches[p],
                          MatchPair(keyframes[j], keyframes[i], undistorted[j], undistorted[i],
                                    0.5 * (camera.fx() + camera.fy()), match_options, options.epipolar_max_px));
    st.epipolar_matches += static_cast<long long>(pair_matches[p].size());
  }
  st.association_ms = association_clock.ElapsedMs();

  // Database and input model.
  Stopwatch triangulation_clock;
  const std::string database_path = work / "database.db";
  {
    VLOC_ASSIGN_OR_RETURN(ColmapDatabase database, ColmapDatabase::Create(database_path));
    VLOC_RETURN_IF_ERROR(database.Begin());
    for (size_t c = 0; c < cameras.size(); ++c) {
      VLOC_RETURN_IF_ERROR(database.AddCamera(static_cast<uint32_t>(c + 1), cameras[c]));
    }
    for (size_t k = 0; k < keyframes.size(); ++k) {
      const uint32_t id = static_cast<uint32_t>(k + 1);
      VLOC_RETURN_IF_ERROR(database.AddImage(id, ImageName(k), keyframes[k].camera + 1));
      VLOC_RETURN_IF_ERROR(database.AddKeypoints(id, keyframes[k].features.keypoints));
    }
    for (size_t p = 0; p < pairs.size(); ++p) {
      if (static_cast<int>(pair_matches[p].size()) < colmap.min_num_matches) continue;
      const auto [j, i] = pairs[p];
      const Rigid3d i_from_j = keyframes[i].cam_from_map * keyframes[j].cam_from_map.Inverse();
      const uint32_t id_j = static_cast<uint32_t>(j + 1), id_i = static_cast<uint32_t>(i + 1);
      VLOC_RETURN_IF_ERROR(database.AddMatches(id_j, id_i, pair_matches[p]));
      VLOC_RETURN_IF_ERROR(database.AddTwoViewGeometry(id_j, id_i, pair_matches[p], kColmapCalibrated,
                                                       i_from_j.rotation, i_from_j.translation));
    }
    VLOC_RETURN_IF_ERROR(database.Commit());
  }
  ColmapModel input;
  for (size_t c = 0; c < cameras.size(); ++c) input.cameras.emplace(static_cast<uint32_t>(c + 1), cameras[c]);
  for (size_t k = 0; k < keyframes.size(); ++k) {
    ColmapImage image;
    image.image_id = static_cast<uint32_t>(k + 1);
    image.camera_id = keyframes[k].camera + 1;
    image.name = ImageName(k);
    image.cam_from_world = keyframes[k].cam_from_map;
    input.images.push_back(std::move(image));
  }
  VLOC_RETURN_IF_ERROR(WriteColmapModelText(input, work / "input"));

  // point_triangulator with the poses and intrinsics fixed.
  const std::vector<std::string> args = {
      "point_triangulator",
      "--database_path", database_path,
      "--image_path", work / "images",
      "--input_path", work / "input",
      "--output_path", work / "output",
      "--Mapper.ba_refine_focal_length", "0",
      "--Mapper.ba_refine_principal_point", "0",
      "--Mapper.ba_refine_extra_params", "0",
      "--Mapper.min_num_matches", std::to_string(colmap.min_num_matches),
      "--Mapper.tri_min_angle", Number(colmap.tri_min_angle_deg),
      "--Mapper.tri_create_max_angle_error", Number(colmap.tri_create_max_angle_error_deg),
      "--Mapper.tri_continue_max_angle_error", Number(colmap.tri_continue_max_angle_error_deg),
      "--Mapper.tri_merge_max_reproj_error", Number(colmap.tri_merge_max_reproj_error_px),
      "--Mapper.tri_complete_max_reproj_error", Number(colmap.tri_complete_max_reproj_error_px),
      "--Mapper.filter_max_reproj_error", Number(colmap.filter_max_reproj_error_px),
      "--Mapper.filter_min_tri_angle", Number(colmap.filter_min_tri_angle_deg),
      "--Mapper.tri_ignore_two_view_tracks", colmap.tri_ignore_two_view_tracks ? "1" : "0",
      "--Mapper.num_threads", std::to_string(colmap.num_threads),
  };
  VLOC_RETURN_IF_ERROR(RunColmapCommand(colmap.executable, args, work / "colmap.log"));
  VLOC_ASSIGN_OR_RETURN(const ColmapModel output, ReadColmapModel(work / "output"));

  GivenTracks colmap_tracks;
  colmap_tracks.use_depth = colmap.use_depth;
  TriangulatedTracks out;
  for (const MappingKeyframe& kf : keyframes) {
    out.keypoints.push_back(kf.features.keypoints);
    out.cam_from_map.push_back(kf.cam_from_map);
  }
  for (const ColmapPoint& point : output.points) {
    TriangulatedTrack track;
    track.point_in_map = point.position;
    std::vector<char> seen(keyframes.size(), 0);
    for (const auto& [image_id, index] : point.track) {
      if (image_id < 1 || image_id > keyframes.size()) {
        return DataLoss(work / "output" + ": point " + std::to_string(point.point3d_id) + " names image " +
                        std::to_string(image_id) + " of " + std::to_string(keyframes.size()));
      }
      const size_t k = image_id - 1;
      if (index >= keyframes[k].features.size()) {
        return DataLoss(work / "output" + ": point " + std::to_string(point.point3d_id) + " names keypoint " +
                        std::to_string(index) + " of image " + std::to_string(image_id));
      }
      if (seen[k]) continue;  // one observation per keyframe
      seen[k] = 1;
      track.observations.push_back({static_cast<int>(k), static_cast<int>(index)});
    }
    if (static_cast<int>(track.observations.size()) < options.min_views) {
      ++st.dropped_views;
      continue;
    }
    if (colmap.refine_tracks) {
      colmap_tracks.tracks.push_back(std::move(track));
    } else {
      out.tracks.push_back(std::move(track));
    }
  }
  const double colmap_ms = triangulation_clock.ElapsedMs();
  if (colmap.refine_tracks) {
    const double association_ms = st.association_ms;
    MapBuildOptions refine = options;
    refine.max_position_sigma_m = colmap.max_position_sigma_m;
    refine.max_reprojection_error_px = colmap.max_reprojection_error_px;
    refine.subpixel.min_score = colmap.subpixel_min_score;
    refine.subpixel.min_stddev = colmap.subpixel_min_stddev;
    VLOC_ASSIGN_OR_RETURN(out, TriangulateBuiltin(cameras, keyframes, pairs, refine, &st, &colmap_tracks));
    st.association_ms = association_ms;
    st.triangulation_ms += colmap_ms;
    return out;
  }
  st.tracks = static_cast<long long>(output.points.size());
  st.triangulated = static_cast<long long>(output.points.size());
  st.points = static_cast<long long>(out.tracks.size());
  st.triangulation_ms = colmap_ms;
  return out;
}

}  // namespace vloc
