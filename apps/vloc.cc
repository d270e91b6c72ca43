// vloc: long-term visual localization on a CPU. One binary, one subcommand per job.
//
// Exit codes: 0 success; 1 command-line usage error (CLI11); 2 invalid argument or option;
// 3 bad input data (missing, malformed or corrupt file); 4 internal error.

#include <glog/logging.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "command_table.h"

int main(int argc, char** argv) {
  CLI::App root("vloc: long-term visual localization against a prior map, on a CPU.\n"
                "Run 'vloc <command> --help' for the options of each command.",
                "vloc");
  root.require_subcommand(1);
  root.set_version_flag("--version", "vloc 0.1.0");
  bool verbose = false;
  bool quiet = false;
  root.add_flag("-v,--verbose", verbose, "Print debug messages");
  root.add_flag("-q,--quiet", quiet, "Print warnings and errors only");

  vloc::apps::CommandTable table;
  vloc::apps::RegisterDatasetCommands(root, table);
  vloc::apps::RegisterEvalCommands(root, table);
  vloc::apps::RegisterFeaturesCommands(root, table);
  vloc::apps::RegisterSynthCommands(root, table);
  vloc::apps::RegisterOdometryCommands(root, table);
  vloc::apps::RegisterMapCommands(root, table);
  vloc::apps::RegisterLocalizeImageCommand(root, table);
  vloc::apps::RegisterLocalizeCommand(root, table);

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return root.exit(error);
  }

  // Ceres logs through glog; vloc reports solver outcomes itself, so only fatal glog messages
  // are shown, on stderr, and glog writes no log files.
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = google::GLOG_FATAL;
  google::InitGoogleLogging(argv[0]);

  auto logger = spdlog::stderr_color_mt("vloc");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_level(verbose ? spdlog::level::debug
                            : (quiet ? spdlog::level::warn : spdlog::level::info));

  if (!table.has_selection()) {
    std::fprintf(stderr, "%s", root.help().c_str());
    return 1;
  }
  try {
    const vloc::Status status = table.RunSelected();
    if (!status.ok()) {
      std::fprintf(stderr, "vloc: error: %s\n", status.ToString().c_str());
      return vloc::ExitCodeFor(status.code());
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "vloc: internal error: %s\n", error.what());
    return 4;
  }
  return 0;
}
