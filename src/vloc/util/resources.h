#pragma once

// Where vloc finds data that is not part of the repository: the model folder and the data folder.
// Order: an explicit path (a flag), then the environment (VLOC_MODEL_DIR, VLOC_DATA_DIR), then the
// default the build was configured with (../shared/{models,data} beside the source tree when it
// existed at configure time). Empty when none exists.

#include <string>

namespace vloc {

std::string ResolveModelDir(const std::string& explicit_dir = "");
std::string ResolveDataDir(const std::string& explicit_dir = "");

// The defaults the build was configured with (CMake's VLOC_MODEL_DIR / VLOC_DATA_DIR, else
// ../shared/{models,data} beside the source tree if it existed then); empty when none was.
std::string BuiltInModelDir();
std::string BuiltInDataDir();

}  // namespace vloc
