#include "vloc/dataset/vloc_format.h"

#include <algorithm>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "vloc/dataset/internal/text_parsing.h"
#include "vloc/dataset/trajectory_io.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

constexpr const char* kYamlName = "sequence.yaml";
constexpr const char* kFramesName = "frames.txt";
constexpr const char* kGroundTruthName = "groundtruth.txt";

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

Status CheckKeys(const YAML::Node& node, const std::set<std::string>& allowed,
                 const std::string& where) {
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    if (allowed.count(key) == 0) return InvalidArgument(where + ": unknown key '" + key + "'");
  }
  return Status::Ok();
}

struct ParsedYaml {
  VlocSequenceHeader header;
  std::string frames;
  std::string groundtruth;
};

Result<ParsedYaml> ParseYaml(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  ParsedYaml parsed;
  VlocSequenceHeader& header = parsed.header;
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) return ParseError(path + ": expected a YAML map");
    VLOC_RETURN_IF_ERROR(CheckKeys(root,
                                   {"format", "version", "name", "sensor", "camera", "stereo",
                                    "depth", "rolling_shutter", "frames", "groundtruth"},
                                   path));
    if (!root["format"] || root["format"].as<std::string>() != "vloc-sequence") {
      return InvalidArgument(path + ": 'format' must be vloc-sequence");
    }
    if (!root["version"] || root["version"].as<int>() != 1) {
      return InvalidArgument(path + ": unsupported 'version' (expected 1)");
    }
    for (const char* key : {"sensor", "camera", "frames"}) {
      if (!root[key]) return InvalidArgument(path + ": missing '" + key + "'");
    }
    header.name = root["name"] ? root["name"].as<std::string>() : std::string();
    Result<SensorType> sensor = ParseSensorTypeName(root["sensor"].as<std::string>());
    if (!sensor.ok()) return sensor.status().WithContext(path);
    header.sensor = *sensor;

    const YAML::Node camera = root["camera"];
    VLOC_RETURN_IF_ERROR(
        CheckKeys(camera, {"model", "width", "height", "params"}, path + ": camera"));
    for (const char* key : {"model", "width", "height", "params"}) {
      if (!camera[key]) return InvalidArgument(path + ": camera: missing '" + key + "'");
    }
    Result<CameraModelId> model = ParseCameraModelName(camera["model"].as<std::string>());
    if (!model.ok()) return model.status().WithContext(path + ": camera");
    Result<Camera> created =
        Camera::Create(*model, camera["width"].as<int>(), camera["height"].as<int>(),
                       camera["params"].as<std::vector<double>>());
    if (!created.ok()) return created.status().WithContext(path + ": camera");
    header.camera = *created;

    if (const YAML::Node stereo = root["stereo"]) {
      VLOC_RETURN_IF_ERROR(CheckKeys(stereo, {"baseline_m"}, path + ": stereo"));
      if (stereo["baseline_m"]) header.baseline_m = stereo["baseline_m"].as<double>();
    }
    if (const YAML::Node depth = root["depth"]) {
      VLOC_RETURN_IF_ERROR(CheckKeys(depth, {"scale"}, path + ": depth"));
      if (depth["scale"]) header.depth_scale = depth["scale"].as<double>();
    }
    if (const YAML::Node shutter = root["rolling_shutter"]) {
      VLOC_RETURN_IF_ERROR(CheckKeys(shutter, {"readout_s"}, path + ": rolling_shutter"));
      if (shutter["readout_s"]) {
        header.rolling_shutter_readout_s = shutter["readout_s"].as<double>();
      }
    }
    parsed.frames = root["frames"].as<std::string>();
    if (root["groundtruth"]) parsed.groundtruth = root["groundtruth"].as<std::string>();
  } catch (const YAML::Exception& error) {
    return ParseError(path + ": " + error.what());
  }
  const Status valid = header.Validate();
  if (!valid.ok()) return valid.WithContext(path);
  return parsed;
}

Result<std::vector<FrameRecord>> ReadFrames(const std::string& dir, const std::string& path,
                                            SensorType sensor) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  const size_t expected = sensor == SensorType::kMono ? 2 : 3;
  std::vector<FrameRecord> frames;
  frames.reserve(lines.size());
  for (const TextLine& line : lines) {
    const std::vector<std::string> fields = SplitFields(line.text, " \t");
    if (fields.size() != expected) {
      return internal::LineError(path, line.number,
                                 "expected " + std::to_string(expected) + " fields for a " +
                                     SensorTypeName(sensor) + " frame, got " +
                                     std::to_string(fields.size()));
    }
    FrameRecord frame;
    if (!internal::ParseFiniteDouble(fields[0], &frame.timestamp_s)) {
      return internal::LineError(path, line.number, "'" + fields[0] + "' is not a finite number");
    }
    if (!frames.empty() && frame.timestamp_s < frames.back().timestamp_s) {
      return internal::LineError(path, line.number, "timestamp is before the previous one");
    }
    frame.left_path = JoinPath(dir, fields[1]);
    if (sensor == SensorType::kStereo) frame.right_path = JoinPath(dir, fields[2]);
    if (sensor == SensorType::kRgbd) frame.depth_path = JoinPath(dir, fields[2]);
    frames.push_back(std::move(frame));
  }
  return frames;
}

std::string CameraYaml(const Camera& camera) {
  std::string params;
  for (const double p : camera.params()) {
    params += (params.empty() ? "" : ", ") + Format("%.17g", p);
  }
  return std::string("{model: ") + camera.model_name() +
         ", width: " + std::to_string(camera.width()) +
         ", height: " + std::to_string(camera.height()) + ", params: [" + params + "]}";
}

// Metres (CV_32FC1) to raw 16-bit units; invalid or out-of-range depths become 0.
cv::Mat DepthToRaw(const cv::Mat& metres, double scale) {
  cv::Mat raw(metres.size(), CV_16UC1);
  for (int r = 0; r < metres.rows; ++r) {
    const float* in = metres.ptr<float>(r);
    uint16_t* out = raw.ptr<uint16_t>(r);
    for (int c = 0; c < metres.cols; ++c) {
      const double value = std::round(static_cast<double>(in[c]) * scale);
      out[c] = (std::isfinite(value) && value > 0.0 && value <= 65535.0)
                   ? static_cast<uint16_t>(value)
                   : uint16_t{0};
    }
  }
  return raw;
}

}  // namespace

Status VlocSequenceHeader::Validate() const {
  VLOC_RETURN_IF_ERROR(camera.Validate());
  if (sensor == SensorType::kStereo && !(baseline_m > 0.0 && std::isfinite(baseline_m))) {
    return InvalidArgument("stereo: baseline_m must be > 0");
  }
  if (sensor == SensorType::kRgbd && !(depth_scale > 0.0 && std::isfinite(depth_scale))) {
    return InvalidArgument("depth: scale must be > 0");
  }
  if (!(rolling_shutter_readout_s >= 0.0 && rolling_shutter_readout_s < 1.0)) {
    return InvalidArgument("rolling_shutter: readout_s must be in [0, 1) seconds");
  }
  return Status::Ok();
}

bool LooksLikeVlocSequence(const std::string& dir) { return FileExists(JoinPath(dir, kYamlName)); }

Result<Sequence> ReadVlocSequence(const std::string& dir) {
  if (!IsDirectory(dir)) return NotFound(dir + ": no such folder");
  VLOC_ASSIGN_OR_RETURN(const ParsedYaml parsed, ParseYaml(JoinPath(dir, kYamlName)));
  const VlocSequenceHeader& header = parsed.header;
  VLOC_ASSIGN_OR_RETURN(std::vector<FrameRecord> frames,
                        ReadFrames(dir, JoinPath(dir, parsed.frames), header.sensor));
  Trajectory reference;
  if (!parsed.groundtruth.empty()) {
    VLOC_ASSIGN_OR_RETURN(
        reference, ReadTrajectory(JoinPath(dir, parsed.groundtruth), TrajectoryFormat::kTum));
  }
  SequenceInfo info;
  info.name = header.name.empty()
                  ? std::filesystem::path(dir).lexically_normal().filename().string()
                  : header.name;
  info.directory = dir;
  info.format = SequenceFormat::kVloc;
  info.sensor = header.sensor;
  SequenceCalibration calibration;
  calibration.camera = header.camera;
  if (header.sensor == SensorType::kStereo) {
    calibration.right_camera = header.camera;
    calibration.baseline_m = header.baseline_m;
  }
  if (header.sensor == SensorType::kRgbd) calibration.depth_scale = header.depth_scale;
  calibration.rolling_shutter_readout_s = header.rolling_shutter_readout_s;
  return Sequence::Create(std::move(info), std::move(calibration), std::move(frames),
                          std::move(reference));
}

Result<VlocSequenceWriter> VlocSequenceWriter::Create(const std::string& dir,
                                                      VlocSequenceHeader header) {
  const Status valid = header.Validate();
  if (!valid.ok()) return valid.WithContext(dir);
  std::vector<std::string> folders = {"left"};
  if (header.sensor == SensorType::kStereo) folders.push_back("right");
  if (header.sensor == SensorType::kRgbd) folders.push_back("depth");
  for (const std::string& folder : folders) {
    std::error_code error;
    std::filesystem::create_directories(JoinPath(dir, folder), error);
    if (error) return NotFound(JoinPath(dir, folder) + ": cannot create (" + error.message() + ")");
  }
  VlocSequenceWriter writer;
  writer.dir_ = dir;
  writer.header_ = std::move(header);
  return writer;
}

Status VlocSequenceWriter::WriteImage(const std::string& relative, const cv::Mat& image) const {
  const std::string path = JoinPath(dir_, relative);
  bool written = false;
  try {
    written = cv::imwrite(path, image);
  } catch (const cv::Exception& error) {
    return DataLoss(path + ": cannot write image (" + error.err + ")");
  }
  return written ? Status::Ok() : DataLoss(path + ": cannot write image");
}

Status VlocSequenceWriter::AddFrame(const Frame& frame) {
  if (finished_) return InvalidArgument(dir_ + ": AddFrame after Finish");
  if (!std::isfinite(frame.timestamp_s) ||
      (last_timestamp_s_ && frame.timestamp_s < *last_timestamp_s_)) {
    return InvalidArgument(dir_ + ": frame timestamp " + Format("%.9f", frame.timestamp_s) +
                           " is not finite or before the previous frame");
  }
  const Camera& camera = header_.camera;
  auto check_intensity = [&](const cv::Mat& image, const char* what) {
    if (image.empty() || image.depth() != CV_8U ||
        (image.channels() != 1 && image.channels() != 3) || image.cols != camera.width() ||
        image.rows != camera.height()) {
      return InvalidArgument(dir_ + ": " + what + " image of frame " +
                             std::to_string(frame_lines_.size()) + " must be 8-bit gray or BGR, " +
                             std::to_string(camera.width()) + "x" +
                             std::to_string(camera.height()));
    }
    return Status::Ok();
  };
  VLOC_RETURN_IF_ERROR(check_intensity(frame.left, "left"));
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.png", frame_lines_.size());
  std::string line = Format("%.9f", frame.timestamp_s) + " left/" + name;
  if (header_.sensor == SensorType::kStereo) {
    VLOC_RETURN_IF_ERROR(check_intensity(frame.right, "right"));
    line += std::string(" right/") + name;
  }
  cv::Mat depth_raw;
  if (header_.sensor == SensorType::kRgbd) {
    const cv::Mat& depth = frame.depth;
    if (depth.cols != camera.width() || depth.rows != camera.height() ||
        (depth.type() != CV_32FC1 && depth.type() != CV_16UC1)) {
      return InvalidArgument(dir_ + ": depth image of frame " +
                             std::to_string(frame_lines_.size()) +
                             " must be CV_32FC1 metres or CV_16UC1 raw of the camera's size");
    }
    depth_raw = depth.type() == CV_16UC1 ? depth : DepthToRaw(depth, header_.depth_scale);
    line += std::string(" depth/") + name;
  }
  VLOC_RETURN_IF_ERROR(WriteImage(std::string("left/") + name, frame.left));
  if (header_.sensor == SensorType::kStereo) {
    VLOC_RETURN_IF_ERROR(WriteImage(std::string("right/") + name, frame.right));
  }
  if (header_.sensor == SensorType::kRgbd) {
    VLOC_RETURN_IF_ERROR(WriteImage(std::string("depth/") + name, depth_raw));
  }
  frame_lines_.push_back(std::move(line));
  last_timestamp_s_ = frame.timestamp_s;
  return Status::Ok();
}

Status VlocSequenceWriter::AddReferencePose(const StampedPose& pose) {
  if (!reference_poses_.empty() && pose.timestamp_s < reference_poses_.back().timestamp_s) {
    return InvalidArgument(dir_ + ": reference pose at " + Format("%.9f", pose.timestamp_s) +
                           " is before the previous one");
  }
  reference_poses_.push_back(pose);
  return Status::Ok();
}

Status VlocSequenceWriter::Finish() {
  if (finished_) return InvalidArgument(dir_ + ": Finish called twice");
  std::string frames = "# timestamp_s left";
  if (header_.sensor == SensorType::kStereo) frames += " right";
  if (header_.sensor == SensorType::kRgbd) frames += " depth";
  frames += "\n";
  for (const std::string& line : frame_lines_) frames += line + "\n";
  VLOC_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(dir_, kFramesName), frames));
  if (!reference_poses_.empty()) {
    VLOC_RETURN_IF_ERROR(WriteTrajectory(JoinPath(dir_, kGroundTruthName), reference_poses_,
                                         TrajectoryFormat::kTum));
  }
  std::string yaml = "format: vloc-sequence\nversion: 1\n";
  // Quote the name so any characters survive YAML.
  std::string quoted;
  for (const char c : header_.name)
    quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  yaml += "name: \"" + quoted + "\"\n";
  yaml += std::string("sensor: ") + SensorTypeName(header_.sensor) + "\n";
  yaml += "camera: " + CameraYaml(header_.camera) + "\n";
  if (header_.sensor == SensorType::kStereo) {
    yaml += "stereo: {baseline_m: " + Format("%.17g", header_.baseline_m) + "}\n";
  }
  if (header_.sensor == SensorType::kRgbd) {
    yaml += "depth: {scale: " + Format("%.17g", header_.depth_scale) + "}\n";
  }
  if (header_.rolling_shutter_readout_s > 0.0) {
    yaml += "rolling_shutter: {readout_s: " + Format("%.17g", header_.rolling_shutter_readout_s) +
            "}\n";
  }
  yaml += std::string("frames: ") + kFramesName + "\n";
  if (!reference_poses_.empty()) yaml += std::string("groundtruth: ") + kGroundTruthName + "\n";
  VLOC_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(dir_, kYamlName), yaml));
  finished_ = true;
  return Status::Ok();
}

Status ConvertToVlocSequence(const Sequence& sequence, const std::string& dir,
                             const ConvertOptions& options) {
  const size_t end = std::min(options.end_frame, sequence.size());
  if (options.first_frame >= end) {
    return InvalidArgument("frames " + std::to_string(options.first_frame) + " to " +
                           std::to_string(options.end_frame) + " select none of the " +
                           std::to_string(sequence.size()) + " frames of " + sequence.info().name);
  }
  if (options.degradation) VLOC_RETURN_IF_ERROR(options.degradation->Validate());
  VlocSequenceHeader header;
  header.name = sequence.info().name;
  header.sensor = sequence.sensor();
  header.camera = sequence.calibration().camera;
  header.baseline_m = sequence.calibration().baseline_m;
  header.depth_scale = sequence.calibration().depth_scale;
  header.rolling_shutter_readout_s = sequence.calibration().rolling_shutter_readout_s;
  VLOC_ASSIGN_OR_RETURN(VlocSequenceWriter writer, VlocSequenceWriter::Create(dir, header));
  for (size_t i = options.first_frame; i < end; ++i) {
    VLOC_ASSIGN_OR_RETURN(Frame frame, sequence.LoadFrame(i));
    if (options.degradation) {
      frame.left = DegradeImage(frame.left, *options.degradation, 2 * i);
      if (!frame.right.empty()) frame.right = DegradeImage(frame.right, *options.degradation, 2 * i + 1);
    }
    VLOC_RETURN_IF_ERROR(writer.AddFrame(frame));
  }
  for (const StampedPose& pose : sequence.reference_poses()) {
    VLOC_RETURN_IF_ERROR(writer.AddReferencePose(pose));
  }
  return writer.Finish();
}

}  // namespace vloc
