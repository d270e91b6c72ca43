// libFuzzer target for the 4Seasons reader (fourseasons_reader.h): the input is times.txt,
// GNSSPoses.txt, Transformations.txt and the three calibration files, separated by
// kFuzzFileSeparator (fuzz_files.h). Seeds: vloc_dataset_fuzz_seed; scripts/fuzz.sh builds and
// runs it.

#include "vloc/dataset/fuzz/sequence_folder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vloc::fuzz::SequenceLayout kLayout{
      "fourseasons",
      "recording_2020-01-01_00-00-00",
      vloc::SequenceFormat::kFourSeasons,
      {"times.txt", "GNSSPoses.txt", "Transformations.txt", "calibration/undistorted_calib_0.txt",
       "calibration/undistorted_calib_1.txt", "calibration/undistorted_calib_stereo.txt"},
      {}};
  vloc::fuzz::FuzzSequenceFolder(kLayout, data, size);
  return 0;
}
