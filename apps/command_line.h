#pragma once

// The whole vloc command line: the root's global flags, every command file's commands, and what a
// command line that does not parse means for the user (one line and an exit code).
//
// Exit codes (README, "Commands"): 0 success; 1 usage error (an unknown command, option or
// argument, a required option missing, an option given the wrong number of values); 2 invalid
// value (an option's value of the wrong type or out of its range, or an argument the command
// rejects); 3 bad input data; 4 internal error.

#include <CLI/CLI.hpp>

#include <string>

#include "command_table.h"

namespace vloc::apps {

constexpr int kExitUsage = 1;
constexpr int kExitInvalidValue = 2;
constexpr int kExitInternal = 4;

struct GlobalFlags {
  bool verbose = false;
  bool quiet = false;
};

// Describes `root` and registers every command in it and in `table`; the global flags land in
// `flags`, which must outlive the parse.
void BuildCommandLine(CLI::App& root, CommandTable& table, GlobalFlags& flags);

struct ParseFailure {
  int exit_code = kExitUsage;
  std::string message;  // one line, no newline, naming the command
};

// What `error`, thrown by root.parse(), means. Precondition: it is not a request for help or the
// version (error.get_exit_code() != 0; main hands those to root.exit, which prints them). An
// unknown option is reported as such even when a required option is missing too (CLI11 checks
// the required ones first).
ParseFailure DescribeParseError(const CLI::App& root, const CLI::ParseError& error);

}  // namespace vloc::apps
