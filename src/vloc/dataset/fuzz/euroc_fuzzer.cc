// libFuzzer target for the EuRoC reader (euroc_reader.h): the input is cam0's sensor.yaml and
// data.csv, cam1's (stereo when present), the state ground truth and a groundtruth*.csv beside
// mav0, separated by kFuzzFileSeparator (fuzz_files.h). Seeds: vloc_dataset_fuzz_seed;
// scripts/fuzz.sh builds and runs it.

#include "vloc/dataset/fuzz/sequence_folder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vloc::fuzz::SequenceLayout kLayout{
      "euroc",
      "seq",
      vloc::SequenceFormat::kEuroc,
      {"mav0/cam0/sensor.yaml", "mav0/cam0/data.csv", "mav0/cam1/sensor.yaml", "mav0/cam1/data.csv",
       "mav0/state_groundtruth_estimate0/data.csv", "groundtruth_cam.csv"},
      {}};
  vloc::fuzz::FuzzSequenceFolder(kLayout, data, size);
  return 0;
}
