// libFuzzer target for the TUM RGB-D reader (tum_reader.h): the input is rgb.txt, depth.txt and
// groundtruth.txt separated by kFuzzFileSeparator (fuzz_files.h). The folder is named for fr3,
// whose calibration has no distortion, so that no undistortion map is built per input. Seeds:
// vloc_dataset_fuzz_seed; scripts/fuzz.sh builds and runs it.

#include "vloc/dataset/fuzz/sequence_folder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vloc::fuzz::SequenceLayout kLayout{"tum",
                                                  "rgbd_dataset_freiburg3_fuzz",
                                                  vloc::SequenceFormat::kTum,
                                                  {"rgb.txt", "depth.txt", "groundtruth.txt"},
                                                  {}};
  vloc::fuzz::FuzzSequenceFolder(kLayout, data, size);
  return 0;
}
