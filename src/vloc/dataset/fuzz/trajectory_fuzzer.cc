// libFuzzer target for the trajectory readers (trajectory_io.h): the input is a trajectory file,
// optionally followed by kFuzzFileSeparator and a KITTI times file (fuzz_files.h). The format is
// detected from the file, as `vloc evaluate` does by default, so TUM, EuRoC and KITTI lines are
// all reached. Seeds: vloc_dataset_fuzz_seed; scripts/fuzz.sh builds and runs it.

#include "vloc/dataset/fuzz/fuzz_files.h"
#include "vloc/dataset/trajectory_io.h"
#include "vloc/util/file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string dir = vloc::fuzz::WriteFuzzFiles("trajectory", "poses",
                                                     {"trajectory.txt", "times.txt"}, data, size);
  const std::string path = vloc::JoinPath(dir, "trajectory.txt");
  const std::string times = vloc::JoinPath(dir, "times.txt");
  (void)vloc::DetectTrajectoryFormat(path);
  (void)vloc::ReadTrajectory(path, vloc::TrajectoryFormat::kAuto,
                             vloc::FileExists(times) ? times : std::string());
  return 0;
}
