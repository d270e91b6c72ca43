#pragma once

// Running the `colmap` program as a subprocess (COLMAP 3.8, Debian package `colmap`).

#include <string>
#include <vector>

#include "vloc/util/status.h"

namespace vloc {

// Runs `executable args...` (found on PATH unless it contains a '/'), its stdout and stderr
// appended to log_path, and waits for it. Failure: kNotFound "`executable` not found ..." when
// it cannot be started (naming the command and the Debian package), kInternal "`command` failed
// (exit N, log LOG): last line of the log" when it exits non-zero or is killed, kInternal when the
// log cannot be opened.
Status RunColmapCommand(const std::string& executable, const std::vector<std::string>& args,
                        const std::string& log_path);

}  // namespace vloc
