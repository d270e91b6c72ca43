#pragma once

// What `vloc odometry` (odometry_command.cc) and `vloc odometry estimate-readout`
// (odometry_readout_command.cc) share.

#include <string>

#include "command_table.h"
#include "vloc/dataset/sequence.h"
#include "vloc/pipeline/odometry_pipeline.h"

namespace vloc::apps {

// A stereo or RGB-D recording and the odometry options for it: the sensor's defaults, then the
// config file (if any), then --features (> 0 replaces the ORB count; < 0 is an error).
struct OdometryInput {
  Sequence sequence;
  pipeline::OdometryOptions options;
};
Result<OdometryInput> OpenOdometryInput(const std::string& sequence_dir, const std::string& format,
                                        const std::string& config_path, int features);

struct RegisteredSubcommand {
  CLI::App* command = nullptr;
  CommandTable::Action action;
};

// Adds the subcommand under `odometry` and returns it with its action, which odometry's action
// must run when the subcommand was parsed (CLI11 runs the parent's callback after the child's).
// While the subcommand is being parsed, the options of `odometry` itself are not required.
RegisteredSubcommand RegisterOdometryReadoutCommand(CLI::App& odometry, CommandTable& table);

}  // namespace vloc::apps
