// vloc: long-term visual localization on a CPU. One binary, one subcommand per job.
//
// Exit codes: 0 success; 1 command-line usage error; 2 invalid value of an option or argument;
// 3 bad input data (missing, malformed or corrupt file); 4 internal error (command_line.h);
// 128 + N for a run stopped by signal N (130 Ctrl-C, 143 SIGTERM; stop_signal.h).

#include <glog/logging.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "command_line.h"
#include "command_table.h"
#include "stop_signal.h"

int main(int argc, char** argv) {
#if defined(__GLIBC__)
  // Blocks of 1 MiB and more come from the system and go back to it when freed. glibc's own
  // threshold rises to the largest block freed so far (up to 32 MiB), after which such blocks
  // come from the heap and their pages stay with the process: a localizer's first global
  // localizations (a distance matrix of tens of MiB) then raised its resident memory in steps of
  // about 28 MiB that never came back (a 10,000-frame soak: 231 -> 293 MiB; with this the steps
  // are gone, 224 -> 231 MiB).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
#endif
  CLI::App root;
  vloc::apps::CommandTable table;
  vloc::apps::GlobalFlags flags;
  vloc::apps::BuildCommandLine(root, table, flags);

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      return root.exit(error);  // --help, --help-all, --version
    }
    const vloc::apps::ParseFailure failure = vloc::apps::DescribeParseError(root, error);
    std::fprintf(stderr, "%s\n", failure.message.c_str());
    return failure.exit_code;
  }

  // Ceres logs through glog; vloc reports solver outcomes itself, so only fatal glog messages
  // are shown, on stderr, and glog writes no log files.
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = google::GLOG_FATAL;
  google::InitGoogleLogging(argv[0]);

  auto logger = spdlog::stderr_color_mt("vloc");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_level(flags.verbose ? spdlog::level::debug
                                  : (flags.quiet ? spdlog::level::warn : spdlog::level::info));

  if (!table.has_selection()) {
    std::fprintf(stderr, "%s", root.help().c_str());
    return vloc::apps::kExitUsage;
  }
  try {
    const vloc::Status status = table.RunSelected();
    if (!status.ok()) {
      std::fprintf(stderr, "vloc: error: %s\n", status.ToString().c_str());
      if (status.code() == vloc::StatusCode::kCancelled && vloc::apps::StopExitCode() != 0) {
        return vloc::apps::StopExitCode();
      }
      return vloc::ExitCodeFor(status.code());
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "vloc: internal error: %s\n", error.what());
    return vloc::apps::kExitInternal;
  }
  return 0;
}
