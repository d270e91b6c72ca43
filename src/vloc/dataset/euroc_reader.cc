#include "vloc/dataset/euroc_reader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "vloc/dataset/image_file.h"
#include "vloc/dataset/internal/text_parsing.h"
#include "vloc/dataset/trajectory_io.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

struct EurocCamera {
  Camera camera;
  Rigid3d body_from_cam;
};

std::string MavDir(const std::string& dir) {
  if (IsDirectory(JoinPath(dir, "mav0"))) return JoinPath(dir, "mav0");
  return dir;
}

// Reads a list of numbers from a YAML node: a flat sequence or a sequence of rows.
bool ReadNumbers(const YAML::Node& node, std::vector<double>* values) {
  values->clear();
  if (!node.IsSequence()) return false;
  for (const YAML::Node& item : node) {
    if (item.IsSequence()) {
      for (const YAML::Node& inner : item) values->push_back(inner.as<double>());
    } else {
      values->push_back(item.as<double>());
    }
  }
  return true;
}

Result<EurocCamera> ReadSensorYaml(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  // OpenCV-style files start with "%YAML:1.0", which yaml-cpp rejects as a directive.
  if (text.rfind("%YAML", 0) == 0) text.erase(0, text.find('\n'));
  YAML::Node root;
  std::vector<double> t_bs, resolution, intrinsics, distortion;
  std::string model_name = "none";
  try {
    root = YAML::Load(text);
    const YAML::Node t_node = root["T_BS"];
    if (!t_node) return InvalidArgument(path + ": missing T_BS");
    if (!ReadNumbers(t_node.IsMap() ? t_node["data"] : t_node, &t_bs) || t_bs.size() != 16) {
      return InvalidArgument(path + ": T_BS must have 16 numbers (4x4 row-major)");
    }
    if (!ReadNumbers(root["resolution"], &resolution) || resolution.size() != 2) {
      return InvalidArgument(path + ": resolution must be [width, height]");
    }
    if (!ReadNumbers(root["intrinsics"], &intrinsics) || intrinsics.size() != 4) {
      return InvalidArgument(path + ": intrinsics must be [fu, fv, cu, cv]");
    }
    if (root["distortion_model"]) model_name = root["distortion_model"].as<std::string>();
    if (root["distortion_coefficients"] &&
        !ReadNumbers(root["distortion_coefficients"], &distortion)) {
      return InvalidArgument(path + ": distortion_coefficients must be a list");
    }
  } catch (const YAML::Exception& error) {
    return ParseError(path + ": " + error.what());
  }
  CameraModelId model = CameraModelId::kPinhole;
  if (model_name != "none" && model_name != "pinhole") {
    Result<CameraModelId> parsed = ParseCameraModelName(model_name);
    if (!parsed.ok()) return parsed.status().WithContext(path);
    model = *parsed;
  }
  std::vector<double> params = intrinsics;
  if (model != CameraModelId::kPinhole) {
    const size_t expected = static_cast<size_t>(CameraModelNumParams(model)) - 4;
    if (distortion.size() != expected) {
      return InvalidArgument(path + ": " + model_name + " needs " + std::to_string(expected) +
                             " distortion coefficients, got " + std::to_string(distortion.size()));
    }
    params.insert(params.end(), distortion.begin(), distortion.end());
  }
  // Checked as doubles before the cast: a value beyond int (or NaN) has no int to become.
  for (const double side : resolution) {
    if (!(side >= 1.0 && side <= static_cast<double>(kMaxImageSide)) || side != std::floor(side)) {
      return InvalidArgument(path + ": resolution must be whole numbers of pixels in [1, " +
                             std::to_string(kMaxImageSide) + "]");
    }
  }
  const int width = static_cast<int>(resolution[0]), height = static_cast<int>(resolution[1]);
  VLOC_RETURN_IF_ERROR(CheckImageSize(width, height, path + ": resolution"));
  Result<Camera> camera = Camera::Create(model, width, height, params);
  if (!camera.ok()) return camera.status().WithContext(path);
  Matrix3x4d matrix;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) matrix(r, c) = t_bs[static_cast<size_t>(4 * r + c)];
  }
  if (!(std::abs(matrix.leftCols<3>().determinant() - 1.0) < 1e-3)) {
    return InvalidArgument(path + ": T_BS rotation is not a rotation matrix");
  }
  return EurocCamera{*camera, Rigid3d::FromMatrix(matrix)};
}

// data.csv: "timestamp_ns,filename" -> map timestamp_ns -> absolute image path.
Result<std::map<int64_t, std::string>> ReadImageList(const std::string& cam_dir) {
  const std::string path = JoinPath(cam_dir, "data.csv");
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  std::map<int64_t, std::string> images;
  int64_t previous = -1;
  for (const TextLine& line : lines) {
    const std::vector<std::string> fields = SplitFields(line.text, ",");
    if (fields.size() != 2) {
      return internal::LineError(
          path, line.number,
          "expected 2 fields (timestamp_ns,filename), got " + std::to_string(fields.size()));
    }
    int64_t timestamp_ns = 0;
    if (!internal::ParseTimestampNs(fields[0], &timestamp_ns)) {
      return internal::LineError(path, line.number,
                                 "'" + fields[0] + "' is not a timestamp in integer nanoseconds");
    }
    if (timestamp_ns <= previous) {
      return internal::LineError(path, line.number, "timestamp is not after the previous one");
    }
    previous = timestamp_ns;
    std::string name = fields[1];
    name.erase(0, name.find_first_not_of(" \t"));
    images[timestamp_ns] = JoinPath(JoinPath(cam_dir, "data"), name);
  }
  return images;
}

// Ground truth as world_from_cam0 (raw left camera), or empty when there is none.
Result<Trajectory> ReadGroundTruth(const std::string& dir, const std::string& mav,
                                   const Rigid3d& body_from_cam0) {
  const std::string state = JoinPath(mav, "state_groundtruth_estimate0/data.csv");
  if (FileExists(state)) {
    VLOC_ASSIGN_OR_RETURN(Trajectory trajectory, ReadTrajectory(state, TrajectoryFormat::kEuroc));
    for (StampedPose& pose : trajectory) pose.world_from_cam = pose.world_from_cam * body_from_cam0;
    return trajectory;
  }
  // groundtruth*.csv beside mav0 (the parent of mav0 when `dir` is mav0 itself).
  const std::string parent = mav == dir ? std::filesystem::path(dir).parent_path().string() : dir;
  std::vector<std::string> candidates;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(parent, error)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.rfind("groundtruth", 0) == 0 &&
        entry.path().extension() == ".csv") {
      candidates.push_back(entry.path().string());
    }
  }
  if (candidates.empty()) return Trajectory{};
  std::sort(candidates.begin(), candidates.end());
  return ReadTrajectory(candidates.front(), TrajectoryFormat::kEuroc);
}

}  // namespace

bool LooksLikeEuroc(const std::string& dir) {
  return FileExists(JoinPath(MavDir(dir), "cam0/data.csv"));
}

Result<Sequence> ReadEurocSequence(const std::string& dir) {
  if (!IsDirectory(dir)) return NotFound(dir + ": no such folder");
  const std::string mav = MavDir(dir);
  const std::string cam0_dir = JoinPath(mav, "cam0");
  const std::string cam1_dir = JoinPath(mav, "cam1");
  if (!IsDirectory(cam0_dir))
    return NotFound(cam0_dir + ": no such folder (not an EuRoC sequence)");
  VLOC_ASSIGN_OR_RETURN(const EurocCamera cam0, ReadSensorYaml(JoinPath(cam0_dir, "sensor.yaml")));
  VLOC_ASSIGN_OR_RETURN(const auto left_images, ReadImageList(cam0_dir));
  const bool stereo = FileExists(JoinPath(cam1_dir, "data.csv"));

  SequenceInfo info;
  info.name =
      std::filesystem::path(mav == dir ? std::filesystem::path(dir).parent_path().string() : dir)
          .lexically_normal()
          .filename()
          .string();
  info.directory = dir;
  info.format = SequenceFormat::kEuroc;
  info.sensor = stereo ? SensorType::kStereo : SensorType::kMono;

  SequenceCalibration calibration;
  std::vector<FrameRecord> frames;
  std::optional<StereoRectifier> rectifier;
  if (stereo) {
    VLOC_ASSIGN_OR_RETURN(const EurocCamera cam1,
                          ReadSensorYaml(JoinPath(cam1_dir, "sensor.yaml")));
    VLOC_ASSIGN_OR_RETURN(const auto right_images, ReadImageList(cam1_dir));
    StereoRig rig{cam0.camera, cam1.camera, cam1.body_from_cam.Inverse() * cam0.body_from_cam};
    Result<StereoRectifier> created = StereoRectifier::Create(rig);
    if (!created.ok()) return created.status().WithContext(mav + ": stereo rectification");
    rectifier = std::move(created).value();
    calibration.camera = rectifier->rectified_camera();
    calibration.right_camera = rectifier->rectified_camera();
    calibration.baseline_m = rectifier->baseline_m();
    calibration.cam_from_raw_left = rectifier->rectified_from_left();
    calibration.raw_rig = rig;
    for (const auto& [timestamp_ns, left_path] : left_images) {
      const auto right = right_images.find(timestamp_ns);
      if (right == right_images.end()) continue;
      frames.push_back(
          {internal::NanosecondsToSeconds(timestamp_ns), left_path, right->second, ""});
    }
  } else {
    calibration.camera = cam0.camera;
    for (const auto& [timestamp_ns, left_path] : left_images) {
      frames.push_back({internal::NanosecondsToSeconds(timestamp_ns), left_path, "", ""});
    }
  }

  VLOC_ASSIGN_OR_RETURN(Trajectory reference, ReadGroundTruth(dir, mav, cam0.body_from_cam));
  const Rigid3d raw_left_from_cam = calibration.cam_from_raw_left.Inverse();
  for (StampedPose& pose : reference) pose.world_from_cam = pose.world_from_cam * raw_left_from_cam;
  return Sequence::Create(std::move(info), std::move(calibration), std::move(frames),
                          std::move(reference), std::move(rectifier));
}

}  // namespace vloc
