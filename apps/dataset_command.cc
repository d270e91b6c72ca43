// vloc dataset: inspect and convert recordings (see src/vloc/dataset).
//
//   vloc dataset info --sequence DIR [--format auto|euroc|kitti|tum|4seasons|vloc] [--json FILE]
//       Prints the format, sensor, frame count, duration, frame rate, image size, camera,
//       baseline or depth scale and the ground-truth pose count. Nothing is decoded except the
//       first frame when --check-frame is given.
//   vloc dataset convert --sequence DIR --out DIR2 [--format ...] [--first-frame N] [--end-frame N]
//                        [--degrade night|GAMMA,GAIN,NOISE,BLUR] [--seed S]
//       Writes the sequence in vloc's own format (images as LoadFrame returns them: rectified
//       stereo, undistorted RGB-D) with its reference poses as groundtruth.txt; optionally only
//       frames [first, end) and with the images darkened and degraded (dataset/image_degradation.h).
//
// JSON written by --json:
//   { "name": s, "directory": s, "format": "euroc" | ..., "sensor": "stereo" | "rgbd" | "mono",
//     "frames": N, "duration_s": x, "fps": x (median frame interval),
//     "first_timestamp_s": x, "last_timestamp_s": x,
//     "camera": { "model": s, "width": w, "height": h, "params": [...] },
//     "baseline_m": x (stereo only), "depth_scale": x (rgbd only),
//     "rectified_from_raw": bool, "raw_opencv_distortion": [...] (only when non-empty),
//     "groundtruth_poses": N, "frames_with_groundtruth": N (a pose within 0.02 s),
//     "warnings": [s, ...] }

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "command_table.h"
#include "flag_parsing.h"
#include "vloc/dataset/open_sequence.h"
#include "vloc/dataset/vloc_format.h"
#include "vloc/util/file.h"

namespace vloc::apps {
namespace {

constexpr double kGroundTruthToleranceS = 0.02;

struct DatasetFlags {
  std::string sequence_dir;
  std::string format = "auto";
  std::string json_path;
  std::string out_dir;
  bool check_frame = false;
  // convert
  size_t first_frame = 0;
  size_t end_frame = static_cast<size_t>(-1);
  std::string degrade;  // "night" or "GAMMA,GAIN,NOISE,BLUR"
  uint64_t seed = 1;
};

// --degrade as DegradationOptions: "night" or four numbers.
Result<DegradationOptions> ParseDegradation(const std::string& text, uint64_t seed) {
  DegradationOptions options = NightDegradation();
  if (text != "night") {
    VLOC_ASSIGN_OR_RETURN(const std::vector<double> v,
                          ParseNumberList(text, 4, "--degrade", "night or GAMMA,GAIN,NOISE,BLUR"));
    options.gamma = v[0];
    options.gain = v[1];
    options.noise_sigma = v[2];
    options.blur_sigma_px = v[3];
  }
  options.seed = seed;
  Status status = options.Validate();
  if (!status.ok()) return InvalidArgument("--degrade " + text + ": " + status.message());
  return options;
}

Result<Sequence> Open(const DatasetFlags& flags) {
  VLOC_ASSIGN_OR_RETURN(const SequenceFormat format, ParseSequenceFormatName(flags.format));
  return OpenSequence(flags.sequence_dir, format);
}

nlohmann::ordered_json InfoJson(const Sequence& sequence) {
  const SequenceCalibration& calibration = sequence.calibration();
  const Camera& camera = calibration.camera;
  nlohmann::ordered_json json = {
      {"name", sequence.info().name},
      {"directory", sequence.info().directory},
      {"format", SequenceFormatName(sequence.info().format)},
      {"sensor", SensorTypeName(sequence.sensor())},
      {"frames", sequence.size()},
      {"duration_s", sequence.duration_s()},
      {"fps", sequence.median_fps()},
  };
  if (sequence.size() > 0) {
    json["first_timestamp_s"] = sequence.timestamp_s(0);
    json["last_timestamp_s"] = sequence.timestamp_s(sequence.size() - 1);
  }
  json["camera"] = {{"model", camera.model_name()},
                    {"width", camera.width()},
                    {"height", camera.height()},
                    {"params", camera.params()}};
  if (sequence.sensor() == SensorType::kStereo) json["baseline_m"] = calibration.baseline_m;
  if (sequence.sensor() == SensorType::kRgbd) json["depth_scale"] = calibration.depth_scale;
  json["rectified_from_raw"] = calibration.raw_rig.has_value();
  if (!calibration.raw_opencv_distortion.empty()) {
    json["raw_opencv_distortion"] = calibration.raw_opencv_distortion;
  }
  json["groundtruth_poses"] = sequence.reference_poses().size();
  json["frames_with_groundtruth"] = sequence.NumFramesWithReferencePose(kGroundTruthToleranceS);
  json["warnings"] = sequence.info().warnings;
  return json;
}

void PrintInfo(const Sequence& sequence) {
  const SequenceCalibration& calibration = sequence.calibration();
  std::printf("sequence:     %s (%s)\n", sequence.info().name.c_str(),
              sequence.info().directory.c_str());
  std::printf("format:       %s\n", SequenceFormatName(sequence.info().format));
  std::printf("sensor:       %s\n", SensorTypeName(sequence.sensor()));
  std::printf("frames:       %zu\n", sequence.size());
  std::printf("duration:     %.3f s\n", sequence.duration_s());
  std::printf("fps:          %.3f (median frame interval)\n", sequence.median_fps());
  std::printf("image size:   %dx%d\n", calibration.camera.width(), calibration.camera.height());
  std::printf("camera:       %s%s\n", calibration.camera.ToString().c_str(),
              calibration.raw_rig ? " (rectified from the raw stereo pair)" : "");
  if (calibration.raw_rig) {
    std::printf("raw left:     %s\n", calibration.raw_rig->left.ToString().c_str());
    std::printf("raw right:    %s\n", calibration.raw_rig->right.ToString().c_str());
  }
  if (!calibration.raw_opencv_distortion.empty()) {
    std::string values;
    for (const double d : calibration.raw_opencv_distortion) values += " " + std::to_string(d);
    std::printf("undistorted:  raw OpenCV distortion%s\n", values.c_str());
  }
  if (sequence.sensor() == SensorType::kStereo) {
    std::printf("baseline:     %.6f m\n", calibration.baseline_m);
  }
  if (sequence.sensor() == SensorType::kRgbd) {
    std::printf("depth scale:  %g units per metre\n", calibration.depth_scale);
  }
  std::printf("ground truth: %zu poses, %zu of %zu frames within %.2f s\n",
              sequence.reference_poses().size(),
              sequence.NumFramesWithReferencePose(kGroundTruthToleranceS), sequence.size(),
              kGroundTruthToleranceS);
}

Status RunInfo(const DatasetFlags& flags) {
  VLOC_ASSIGN_OR_RETURN(const Sequence sequence, Open(flags));
  for (const std::string& warning : sequence.info().warnings) spdlog::warn("{}", warning);
  if (flags.check_frame && sequence.size() > 0) {
    VLOC_ASSIGN_OR_RETURN(const Frame frame, sequence.LoadFrame(0));
    (void)frame;
  }
  PrintInfo(sequence);
  if (!flags.json_path.empty()) {
    VLOC_RETURN_IF_ERROR(WriteFileAtomically(flags.json_path, InfoJson(sequence).dump(2) + "\n"));
  }
  return Status::Ok();
}

Status RunConvert(const DatasetFlags& flags) {
  VLOC_ASSIGN_OR_RETURN(const Sequence sequence, Open(flags));
  for (const std::string& warning : sequence.info().warnings) spdlog::warn("{}", warning);
  ConvertOptions options;
  options.first_frame = flags.first_frame;
  options.end_frame = flags.end_frame;
  if (!flags.degrade.empty()) {
    VLOC_ASSIGN_OR_RETURN(options.degradation, ParseDegradation(flags.degrade, flags.seed));
  }
  const size_t count = std::min(flags.end_frame, sequence.size()) -
                       std::min(flags.first_frame, std::min(flags.end_frame, sequence.size()));
  spdlog::info("writing {} frames of {} to {}", count, sequence.info().name, flags.out_dir);
  VLOC_RETURN_IF_ERROR(ConvertToVlocSequence(sequence, flags.out_dir, options));
  std::printf("wrote %zu frames%s and %zu reference poses to %s\n", count,
              options.degradation ? " (degraded)" : "", sequence.reference_poses().size(),
              flags.out_dir.c_str());
  return Status::Ok();
}

void AddSequenceOptions(CLI::App* command, DatasetFlags& flags) {
  command->add_option("--sequence", flags.sequence_dir, "Sequence folder")->required();
  command->add_option("--format", flags.format,
                      "auto, euroc, kitti, tum, 4seasons or vloc (default auto: detect)");
}

}  // namespace

void RegisterDatasetCommands(CLI::App& root, CommandTable& table) {
  CLI::App* dataset = root.add_subcommand("dataset", "Inspect and convert recordings");
  dataset->require_subcommand(1);

  auto info_flags = std::make_shared<DatasetFlags>();
  CLI::App* info = table.Add(*dataset, "info", "Print what a sequence folder contains",
                             [info_flags]() { return RunInfo(*info_flags); });
  AddSequenceOptions(info, *info_flags);
  info->add_option("--json", info_flags->json_path, "Also write the information as JSON");
  info->add_flag("--check-frame", info_flags->check_frame,
                 "Also decode the first frame (fails when its images are missing or corrupt)");

  auto convert_flags = std::make_shared<DatasetFlags>();
  CLI::App* convert = table.Add(*dataset, "convert", "Write a sequence in vloc's own format",
                                [convert_flags]() { return RunConvert(*convert_flags); });
  AddSequenceOptions(convert, *convert_flags);
  convert->add_option("--out", convert_flags->out_dir, "Output folder")->required();
  convert->add_option("--first-frame", convert_flags->first_frame, "First frame written (0-based)");
  convert->add_option("--end-frame", convert_flags->end_frame, "Frames before this one are written");
  convert->add_option("--degrade", convert_flags->degrade,
                      "Darken and degrade the images: night (gamma 2.2, gain 0.35, noise 4, blur "
                      "1.2 px) or GAMMA,GAIN,NOISE,BLUR");
  convert->add_option("--seed", convert_flags->seed, "Seed of --degrade's noise")->capture_default_str();
}

}  // namespace vloc::apps
