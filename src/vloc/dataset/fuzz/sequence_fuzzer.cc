// libFuzzer target for vloc's own sequence folder (vloc_format.h): the input is sequence.yaml,
// frames.txt and groundtruth.txt separated by kFuzzFileSeparator (fuzz_files.h). Seeds:
// vloc_dataset_fuzz_seed; scripts/fuzz.sh builds and runs it.

#include "vloc/dataset/fuzz/sequence_folder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vloc::fuzz::SequenceLayout kLayout{
      "vloc_sequence",
      "seq",
      vloc::SequenceFormat::kVloc,
      {"sequence.yaml", "frames.txt", "groundtruth.txt"},
      {}};
  vloc::fuzz::FuzzSequenceFolder(kLayout, data, size);
  return 0;
}
