#include "vloc/dataset/kitti_reader.h"

#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "vloc/dataset/image_file.h"
#include "vloc/dataset/internal/text_parsing.h"
#include "vloc/dataset/trajectory_io.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

using internal::LineError;

// calib.txt: "NAME: 12 numbers" lines -> NAME -> 3x4 matrix.
Result<std::map<std::string, Matrix3x4d>> ReadCalib(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  std::map<std::string, Matrix3x4d> matrices;
  std::vector<double> v;
  std::string bad;
  for (const TextLine& line : lines) {
    const size_t colon = line.text.find(':');
    if (colon == std::string::npos) return LineError(path, line.number, "expected 'NAME: numbers'");
    const std::vector<std::string> fields = SplitFields(line.text.substr(colon + 1), " \t");
    if (fields.size() != 12) {
      return LineError(path, line.number,
                       "expected 12 numbers (3x4 matrix), got " + std::to_string(fields.size()));
    }
    if (!internal::ParseFiniteDoubles(fields, 0, 12, &v, &bad)) {
      return LineError(path, line.number, "'" + bad + "' is not a finite number");
    }
    Matrix3x4d m;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<size_t>(4 * r + c)];
    }
    matrices[line.text.substr(0, colon)] = m;
  }
  return matrices;
}

Result<std::vector<double>> ReadTimes(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  std::vector<double> times;
  times.reserve(lines.size());
  for (const TextLine& line : lines) {
    double t = 0.0;
    const std::vector<std::string> fields = SplitFields(line.text, " \t");
    if (fields.size() != 1 || !internal::ParseFiniteDouble(fields[0], &t)) {
      return LineError(path, line.number, "expected one timestamp in seconds");
    }
    if (!times.empty() && t < times.back()) {
      return LineError(path, line.number, "timestamp is before the previous one");
    }
    times.push_back(t);
  }
  return times;
}

std::string ImagePath(const std::string& dir, const char* folder, size_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.png", index);
  return JoinPath(dir, std::string(folder) + "/" + name);
}

std::string PosesPath(const std::string& dir) {
  const std::string inside = JoinPath(dir, "poses.txt");
  if (FileExists(inside)) return inside;
  const std::filesystem::path normal = std::filesystem::path(dir).lexically_normal();
  const std::string sequence = normal.filename().string();
  const std::filesystem::path beside =
      normal.parent_path().parent_path() / "poses" / (sequence + ".txt");
  return FileExists(beside.string()) ? beside.string() : std::string();
}

}  // namespace

bool LooksLikeKitti(const std::string& dir) {
  return FileExists(JoinPath(dir, "calib.txt")) && FileExists(JoinPath(dir, "times.txt")) &&
         IsDirectory(JoinPath(dir, "image_0"));
}

Result<Sequence> ReadKittiSequence(const std::string& dir) {
  if (!IsDirectory(dir)) return NotFound(dir + ": no such folder");
  const std::string calib_path = JoinPath(dir, "calib.txt");
  VLOC_ASSIGN_OR_RETURN(const auto matrices, ReadCalib(calib_path));
  VLOC_ASSIGN_OR_RETURN(const std::vector<double> times, ReadTimes(JoinPath(dir, "times.txt")));
  if (matrices.count("P0") == 0) return ParseError(calib_path + ": missing P0");
  const bool stereo = IsDirectory(JoinPath(dir, "image_1"));
  if (stereo && matrices.count("P1") == 0) return ParseError(calib_path + ": missing P1");
  if (times.empty()) return ParseError(JoinPath(dir, "times.txt") + ": no frames");

  // The image size is not in calib.txt: read it from the first image.
  const std::string first = ImagePath(dir, "image_0", 0);
  VLOC_ASSIGN_OR_RETURN(const cv::Mat image, ReadImageFile(first, cv::IMREAD_UNCHANGED));

  const Matrix3x4d& p0 = matrices.at("P0");
  SequenceCalibration calibration;
  Result<Camera> camera = Camera::Create(CameraModelId::kPinhole, image.cols, image.rows,
                                         {p0(0, 0), p0(1, 1), p0(0, 2), p0(1, 2)});
  if (!camera.ok()) return camera.status().WithContext(calib_path + ": P0");
  calibration.camera = *camera;

  SequenceInfo info;
  info.name = std::filesystem::path(dir).lexically_normal().filename().string();
  info.directory = dir;
  info.format = SequenceFormat::kKitti;
  info.sensor = stereo ? SensorType::kStereo : SensorType::kMono;
  if (stereo) {
    const Matrix3x4d& p1 = matrices.at("P1");
    calibration.right_camera = calibration.camera;
    calibration.baseline_m = p1(0, 0) != 0.0 ? -p1(0, 3) / p1(0, 0) : 0.0;
    if (!(calibration.baseline_m > 0.0)) {
      return InvalidArgument(calib_path + ": P1 gives a non-positive baseline");
    }
  }

  std::vector<FrameRecord> frames;
  frames.reserve(times.size());
  for (size_t i = 0; i < times.size(); ++i) {
    frames.push_back({times[i], ImagePath(dir, "image_0", i),
                      stereo ? ImagePath(dir, "image_1", i) : std::string(), ""});
  }
  Trajectory reference;
  const std::string poses = PosesPath(dir);
  if (!poses.empty()) {
    VLOC_ASSIGN_OR_RETURN(reference, ReadTrajectory(poses, TrajectoryFormat::kKitti));
    if (reference.size() != times.size()) {
      return ParseError(poses + ": " + std::to_string(reference.size()) + " poses for " +
                        std::to_string(times.size()) + " frames");
    }
    for (size_t i = 0; i < times.size(); ++i) reference[i].timestamp_s = times[i];
  }
  return Sequence::Create(std::move(info), std::move(calibration), std::move(frames),
                          std::move(reference));
}

}  // namespace vloc
