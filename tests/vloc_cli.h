#pragma once

// Running the built `vloc` binary from a test, as a user runs it: its exit code and what it
// printed. Each test target defines VLOC_BINARY (the binary's path, from CMake).

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "vloc/testing/test_data.h"

namespace vloc::testing {

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream buffer;
  buffer << file.rdbuf();
  return buffer.str();
}

// `vloc ARGS` with stdout and stderr captured in a fresh temporary folder.
inline RunResult RunVloc(const std::string& args) {
  static int counter = 0;
  const std::string dir = MakeTempDir("vloc_cli_run" + std::to_string(counter++));
  const std::string command =
      std::string(VLOC_BINARY) + " " + args + " >" + dir + "/out 2>" + dir + "/err";
  const int status = std::system(command.c_str());
  RunResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = Slurp(dir + "/out");
  result.err = Slurp(dir + "/err");
  return result;
}

// Poses in a TUM file: the lines that are neither empty nor comments.
inline int TumPoses(const std::string& path) {
  std::istringstream text(Slurp(path));
  int poses = 0;
  for (std::string line; std::getline(text, line);) poses += !line.empty() && line[0] != '#';
  return poses;
}

inline int CountLines(const std::string& text) {
  int lines = 0;
  for (const char c : text) lines += c == '\n';
  return lines;
}

}  // namespace vloc::testing
