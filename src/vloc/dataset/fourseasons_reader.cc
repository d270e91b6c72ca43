#include "vloc/dataset/fourseasons_reader.h"

#include <filesystem>
#include <map>

#include "vloc/dataset/image_file.h"
#include "vloc/dataset/internal/text_parsing.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

using internal::LineError;

// "recording_*" subfolder when `dir` holds exactly one and has no times.txt itself.
std::string RecordingDir(const std::string& dir) {
  if (FileExists(JoinPath(dir, "times.txt"))) return dir;
  std::string found;
  int count = 0;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    if (entry.is_directory() && entry.path().filename().string().rfind("recording_", 0) == 0 &&
        FileExists((entry.path() / "times.txt").string())) {
      found = entry.path().string();
      ++count;
    }
  }
  return count == 1 ? found : dir;
}

std::string CalibrationDir(const std::string& recording) {
  const std::string inside = JoinPath(recording, "calibration");
  if (IsDirectory(inside)) return inside;
  return (std::filesystem::path(recording).lexically_normal().parent_path() / "calibration")
      .string();
}

Result<Camera> ReadUndistortedCalib(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  if (lines.size() < 4) {
    return ParseError(path +
                      ": expected 4 lines (model and parameters, input size, crop, output size)");
  }
  const std::vector<std::string> first = SplitFields(lines[0].text, " \t");
  if (first.empty() || first[0] != "Pinhole") {
    return LineError(path, lines[0].number, "expected a 'Pinhole' undistorted calibration");
  }
  std::vector<double> params;
  std::string bad;
  if (first.size() < 5 || !internal::ParseFiniteDoubles(first, 1, 4, &params, &bad)) {
    return LineError(path, lines[0].number, "expected 'Pinhole fx fy cx cy ...' numbers");
  }
  const std::vector<std::string> size = SplitFields(lines[3].text, " \t");
  long long width = 0, height = 0;
  if (size.size() != 2 || !ParseInt64(size[0], &width) || !ParseInt64(size[1], &height)) {
    return LineError(path, lines[3].number, "expected the output image size 'width height'");
  }
  // Before the cast to int, which would wrap a size beyond int into a plausible one.
  const Status size_ok = CheckImageSize(width, height, "output image size");
  if (!size_ok.ok()) return LineError(path, lines[3].number, size_ok.message());
  Result<Camera> camera = Camera::Create(CameraModelId::kPinhole, static_cast<int>(width),
                                         static_cast<int>(height), params);
  if (!camera.ok()) return camera.status().WithContext(path);
  return camera;
}

Result<Matrix3x4d> ReadMatrix4(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  if (lines.size() < 3) return ParseError(path + ": expected a 4x4 matrix");
  Matrix3x4d matrix;
  std::vector<double> row;
  std::string bad;
  for (int r = 0; r < 3; ++r) {
    const TextLine& line = lines[static_cast<size_t>(r)];
    const std::vector<std::string> fields = SplitFields(line.text, " \t,");
    if (fields.size() != 4 || !internal::ParseFiniteDoubles(fields, 0, 4, &row, &bad)) {
      return LineError(path, line.number, "expected 4 numbers");
    }
    for (int c = 0; c < 4; ++c) matrix(r, c) = row[static_cast<size_t>(c)];
  }
  return matrix;
}

// times.txt: "frame_id_ns timestamp_s exposure_ms".
Result<std::vector<int64_t>> ReadFrameIds(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  std::vector<int64_t> ids;
  ids.reserve(lines.size());
  for (const TextLine& line : lines) {
    const std::vector<std::string> fields = SplitFields(line.text, " \t,");
    if (fields.size() < 2) {
      return LineError(path, line.number,
                       "expected 'frame_id_ns timestamp_s [exposure_ms]', got " +
                           std::to_string(fields.size()) + " fields");
    }
    int64_t id = 0;
    if (!internal::ParseTimestampNs(fields[0], &id)) {
      return LineError(path, line.number, "'" + fields[0] + "' is not an integer nanosecond id");
    }
    if (!ids.empty() && id <= ids.back()) {
      return LineError(path, line.number, "timestamp is not after the previous one");
    }
    ids.push_back(id);
  }
  return ids;
}

Result<Rigid3d> ParsePoseFields(const std::vector<std::string>& fields, size_t begin,
                                const std::string& path, int line) {
  std::vector<double> v;
  std::string bad;
  if (!internal::ParseFiniteDoubles(fields, begin, 7, &v, &bad)) {
    return LineError(path, line, "'" + bad + "' is not a finite number");
  }
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (!(q.norm() > 1e-6)) return LineError(path, line, "quaternion has zero norm");
  return Rigid3d(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
}

// GNSSPoses.txt -> gpsw_from_cam0 (see the header for the derivation).
Result<Trajectory> ReadGnssPoses(const std::string& path,
                                 const FourSeasonsTransformations& frames) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  const Rigid3d gpsw_from_w_metric = frames.w_from_gpsw.Inverse() * frames.s_from_as;
  Trajectory trajectory;
  trajectory.reserve(lines.size());
  for (const TextLine& line : lines) {
    const std::vector<std::string> fields = SplitFields(line.text, ", \t");
    if (fields.size() < 9) {
      return LineError(path, line.number,
                       "expected at least 9 fields (ns, tx,ty,tz, qx,qy,qz,qw, scale), got " +
                           std::to_string(fields.size()));
    }
    int64_t ns = 0;
    if (!internal::ParseTimestampNs(fields[0], &ns)) {
      return LineError(path, line.number, "'" + fields[0] + "' is not an integer nanosecond id");
    }
    VLOC_ASSIGN_OR_RETURN(Rigid3d w_from_cam, ParsePoseFields(fields, 1, path, line.number));
    double scale = 0.0;
    if (!internal::ParseFiniteDouble(fields[8], &scale) || !(scale > 0.0)) {
      return LineError(path, line.number, "scale '" + fields[8] + "' is not a positive number");
    }
    w_from_cam.translation *= scale;
    const double t = internal::NanosecondsToSeconds(ns);
    if (!trajectory.empty() && t < trajectory.back().timestamp_s) {
      return LineError(path, line.number, "timestamp is before the previous one");
    }
    trajectory.push_back({t, gpsw_from_w_metric * w_from_cam});
  }
  return trajectory;
}

}  // namespace

Result<FourSeasonsTransformations> ReadFourSeasonsTransformations(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  // Each "# name: ..." comment line names the value on the next non-empty line.
  std::map<std::string, std::pair<int, std::vector<std::string>>> values;
  std::string name;
  int number = 0;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    start = end + 1;
    ++number;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      name = line.substr(
          1, line.find(':') == std::string::npos ? std::string::npos : line.find(':') - 1);
      name.erase(0, name.find_first_not_of(' '));
      continue;
    }
    if (name.empty()) return LineError(path, number, "value without a '# name:' line before it");
    values[name] = {number, SplitFields(line, ", \t")};
    name.clear();
  }
  FourSeasonsTransformations frames;
  const std::pair<const char*, Rigid3d*> poses[] = {{"transform_S_AS", &frames.s_from_as},
                                                    {"TS_cam_imu", &frames.cam_from_imu},
                                                    {"transform_w_gpsw", &frames.w_from_gpsw},
                                                    {"transform_gps_imu", &frames.gps_from_imu},
                                                    {"transform_e_gpsw", &frames.ecef_from_gpsw}};
  for (const auto& [key, target] : poses) {
    const auto it = values.find(key);
    if (it == values.end()) return ParseError(path + ": missing '" + key + "'");
    if (it->second.second.size() != 7) {
      return LineError(path, it->second.first, std::string(key) + ": expected 7 numbers");
    }
    VLOC_ASSIGN_OR_RETURN(*target, ParsePoseFields(it->second.second, 0, path, it->second.first));
  }
  const auto scale = values.find("GNSS scale");
  if (scale == values.end()) return ParseError(path + ": missing 'GNSS scale'");
  if (scale->second.second.size() != 1 ||
      !internal::ParseFiniteDouble(scale->second.second[0], &frames.gnss_scale) ||
      !(frames.gnss_scale > 0.0)) {
    return LineError(path, scale->second.first, "GNSS scale must be one positive number");
  }
  return frames;
}

bool LooksLikeFourSeasons(const std::string& dir) {
  const std::string recording = RecordingDir(dir);
  return FileExists(JoinPath(recording, "times.txt")) &&
         (FileExists(JoinPath(recording, "GNSSPoses.txt")) ||
          IsDirectory(JoinPath(recording, "undistorted_images")));
}

Result<Sequence> ReadFourSeasonsSequence(const std::string& dir) {
  if (!IsDirectory(dir)) return NotFound(dir + ": no such folder");
  const std::string recording = RecordingDir(dir);
  const std::string calibration_dir = CalibrationDir(recording);
  if (!IsDirectory(calibration_dir)) {
    return NotFound(recording + ": no calibration folder inside or beside the recording");
  }
  SequenceCalibration calibration;
  VLOC_ASSIGN_OR_RETURN(calibration.camera,
                        ReadUndistortedCalib(JoinPath(calibration_dir, "undistorted_calib_0.txt")));
  VLOC_ASSIGN_OR_RETURN(calibration.right_camera,
                        ReadUndistortedCalib(JoinPath(calibration_dir, "undistorted_calib_1.txt")));
  const std::string stereo_path = JoinPath(calibration_dir, "undistorted_calib_stereo.txt");
  VLOC_ASSIGN_OR_RETURN(const Matrix3x4d right_from_left, ReadMatrix4(stereo_path));
  if (!right_from_left.leftCols<3>().isIdentity(1e-6) || std::abs(right_from_left(1, 3)) > 1e-6 ||
      std::abs(right_from_left(2, 3)) > 1e-6 || !(right_from_left(0, 3) < 0.0)) {
    return InvalidArgument(
        stereo_path + ": expected a rectified pair, [I | (-baseline, 0, 0)] with baseline > 0");
  }
  calibration.baseline_m = -right_from_left(0, 3);

  SequenceInfo info;
  info.name = std::filesystem::path(recording).lexically_normal().filename().string();
  info.directory = recording;
  info.format = SequenceFormat::kFourSeasons;
  info.sensor = SensorType::kStereo;

  VLOC_ASSIGN_OR_RETURN(const std::vector<int64_t> ids,
                        ReadFrameIds(JoinPath(recording, "times.txt")));
  const std::string images = JoinPath(recording, "undistorted_images");
  if (!IsDirectory(images)) {
    info.warnings.push_back(recording + ": no undistorted_images folder, metadata only");
  }
  std::vector<FrameRecord> frames;
  frames.reserve(ids.size());
  for (const int64_t id : ids) {
    const std::string file = std::to_string(id) + ".png";
    frames.push_back({internal::NanosecondsToSeconds(id), JoinPath(images, "cam0/" + file),
                      JoinPath(images, "cam1/" + file), ""});
  }

  Trajectory reference;
  const std::string gnss = JoinPath(recording, "GNSSPoses.txt");
  if (FileExists(gnss)) {
    VLOC_ASSIGN_OR_RETURN(
        const FourSeasonsTransformations transformations,
        ReadFourSeasonsTransformations(JoinPath(recording, "Transformations.txt")));
    VLOC_ASSIGN_OR_RETURN(reference, ReadGnssPoses(gnss, transformations));
  }
  return Sequence::Create(std::move(info), std::move(calibration), std::move(frames),
                          std::move(reference));
}

}  // namespace vloc
