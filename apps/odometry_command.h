#pragma once

// What `vloc odometry` (odometry_command.cc) and `vloc odometry estimate-readout`
// (odometry_readout_command.cc) share.

#include <string>

#include "command_table.h"
#include "vloc/dataset/sequence.h"
#include "vloc/pipeline/odometry_pipeline.h"

namespace vloc::apps {

// The flags that name the recording and its odometry options, which both commands take.
struct OdometryInputFlags {
  std::string sequence_dir;
  std::string config_path;
  std::string format = "auto";
  long long max_frames = -1;  // < 0: all
  int features = 0;           // 0: the sensor's default
};

// Adds --format, --max-frames and --features (each command adds --sequence and --config with
// its own help).
void AddOdometryInputOptions(CLI::App* command, OdometryInputFlags* flags);

// A stereo or RGB-D recording and the odometry options for it: the sensor's defaults, then the
// config file (if any), then --features (> 0 replaces the ORB count; < 0 is an error); `frames`
// is the number to process (the sequence's, at most --max-frames).
struct OdometryInput {
  Sequence sequence;
  pipeline::OdometryOptions options;
  size_t frames = 0;
};
Result<OdometryInput> OpenOdometryInput(const OdometryInputFlags& flags);

struct RegisteredSubcommand {
  CLI::App* command = nullptr;
  CommandTable::Action action;
};

// Adds the subcommand under `odometry` and returns it with its action, which odometry's action
// must run when the subcommand was parsed (CLI11 runs the parent's callback after the child's).
// While the subcommand is being parsed, the options of `odometry` itself are not required.
RegisteredSubcommand RegisterOdometryReadoutCommand(CLI::App& odometry, CommandTable& table);

}  // namespace vloc::apps
