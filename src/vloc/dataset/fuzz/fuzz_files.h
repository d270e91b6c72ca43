#pragma once

// Support for the libFuzzer targets of readers that take a folder (fuzz-only code, built with
// VLOC_BUILD_FUZZERS): one fuzz input holds several files, separated by kFuzzFileSeparator. Part i
// is written as names[i] into a scratch folder, which is emptied before each input; an empty or
// missing part leaves its file absent, so the fuzzer explores missing files as well as bad ones.
// A name ending in '/' is a folder, created when its part is present (whatever its bytes).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vloc::fuzz {

// A line that no reader's file format uses; readable in seeds and reproducers.
inline constexpr const char* kFuzzFileSeparator = "\n--file--\n";

// The parts of `data` between separators (at least one; parts past the last name are ignored by
// WriteFuzzFiles).
std::vector<std::string> SplitFuzzInput(const uint8_t* data, size_t size);

// The inverse, for seed writers: parts joined by the separator.
std::string JoinFuzzInput(const std::vector<std::string>& parts);

// The scratch folder of this process, created on first use under the system's temporary folder
// (named after `name` and the process id) and removed at exit.
const std::string& FuzzScratchDir(const std::string& name);

// Empties FuzzScratchDir(name)/`subfolder`, writes the parts of `data` there as `names` and
// returns that folder's path.
std::string WriteFuzzFiles(const std::string& name, const std::string& subfolder,
                           const std::vector<std::string>& names, const uint8_t* data, size_t size);

// Writes `bytes` to `dir/file` (creating folders); false on failure. For seed writers.
bool WriteSeedFile(const std::string& dir, const std::string& file, const std::string& bytes);

// Writes `inputs` as dir/target/seed_0, seed_1, ... and says so on stdout; false (with a message
// on stderr) when a file cannot be written.
bool WriteSeeds(const std::string& dir, const std::string& target,
                const std::vector<std::string>& inputs);

}  // namespace vloc::fuzz
