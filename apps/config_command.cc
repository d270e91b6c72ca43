// `vloc config map|odometry [--sensor stereo|rgbd|mono] [--config FILE]`: every option the command
// uses for a recording of that sensor, as YAML (the sensor's defaults, or a config file's keys over
// them), in the format --config reads. configs/*.yaml are these outputs with comments.

#include <cstdio>
#include <memory>
#include <string>

#include "command_table.h"
#include "vloc/dataset/sequence.h"
#include "vloc/mapping/map_build_config.h"
#include "vloc/pipeline/odometry_config.h"

namespace vloc::apps {
namespace {

struct ConfigFlags {
  std::string sensor = "stereo";
  std::string config;
};

Result<SensorType> ParseSensor(const std::string& name) {
  for (const SensorType sensor : {SensorType::kStereo, SensorType::kRgbd, SensorType::kMono}) {
    if (name == SensorTypeName(sensor)) return sensor;
  }
  return InvalidArgument("--sensor must be stereo, rgbd or mono, not '" + name + "'");
}

std::string Header(const std::string& command, const ConfigFlags& flags) {
  return "# vloc " + command + " options for a " + flags.sensor + " recording" +
         (flags.config.empty() ? " (the defaults)" : ", with " + flags.config + " over them") +
         "\n";
}

Status RunMapConfig(const ConfigFlags& flags) {
  VLOC_ASSIGN_OR_RETURN(const SensorType sensor, ParseSensor(flags.sensor));
  VLOC_ASSIGN_OR_RETURN(const SequenceMapOptions options,
                        LoadSequenceMapOptions(sensor, flags.config));
  std::printf("%s", WriteSequenceMapOptions(options).Yaml(Header("map build", flags)).c_str());
  return Status::Ok();
}

Status RunOdometryConfig(const ConfigFlags& flags) {
  VLOC_ASSIGN_OR_RETURN(const SensorType sensor, ParseSensor(flags.sensor));
  pipeline::OdometryOptions options = pipeline::OdometryOptions::ForSensor(sensor);
  if (!flags.config.empty()) {
    VLOC_RETURN_IF_ERROR(pipeline::LoadOdometryConfig(flags.config, &options));
  }
  std::printf("%s", pipeline::WriteOdometryOptions(options).Yaml(Header("odometry", flags)).c_str());
  return Status::Ok();
}

void AddConfigOptions(CLI::App* command, ConfigFlags* flags) {
  command->add_option("--sensor", flags->sensor,
                      "stereo, rgbd or mono (the command itself takes the recording's)")
      ->capture_default_str();
  command->add_option("--config", flags->config, "A --config file to read over the defaults");
}

}  // namespace

void RegisterConfigCommands(CLI::App& root, CommandTable& table) {
  CLI::App* group = root.add_subcommand(
      "config", "Print every option a command uses, as YAML (defaults of a sensor, or with a file)");
  group->require_subcommand(1);
  auto map = std::make_shared<ConfigFlags>();
  AddConfigOptions(table.Add(*group, "map", "The options of vloc map build",
                             [map] { return RunMapConfig(*map); }),
                   map.get());
  auto odometry = std::make_shared<ConfigFlags>();
  AddConfigOptions(table.Add(*group, "odometry",
                             "The options of vloc odometry (and of the tracking in vloc localize)",
                             [odometry] { return RunOdometryConfig(*odometry); }),
                   odometry.get());
}

}  // namespace vloc::apps
