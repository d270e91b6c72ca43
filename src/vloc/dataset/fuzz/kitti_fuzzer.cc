// libFuzzer target for the KITTI odometry reader (kitti_reader.h): the input is calib.txt,
// times.txt, poses.txt and a fourth part whose presence makes the sequence stereo (image_1/),
// separated by kFuzzFileSeparator (fuzz_files.h). The reader takes the image size from
// image_0/000000.png, which is a fixed small PNG here (the image reader has its own target).
// Seeds: vloc_dataset_fuzz_seed; scripts/fuzz.sh builds and runs it.

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "vloc/dataset/fuzz/sequence_folder.h"

namespace {

std::string SmallPng() {
  std::vector<unsigned char> bytes;
  cv::imencode(".png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(128)), bytes);
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vloc::fuzz::SequenceLayout kLayout{
      "kitti",
      "00",
      vloc::SequenceFormat::kKitti,
      {"calib.txt", "times.txt", "poses.txt", "image_1/"},
      {{"image_0/000000.png", SmallPng()}}};
  vloc::fuzz::FuzzSequenceFolder(kLayout, data, size);
  return 0;
}
