// libFuzzer target for the checked image reader (image_file.h): the input is the bytes of an
// image file, decoded by DecodeImageBytes (the path of ReadImageFile after reading the file) with
// one of the flags the readers use, chosen by the input size so that the bytes stay the file's.
// Seeds: small PNG (8-bit, colour, 16-bit depth), JPEG, PGM, PPM and BMP files from
// vloc_dataset_fuzz_seed; scripts/fuzz.sh builds and runs it with a small -max_len.

#include <opencv2/imgcodecs.hpp>
#include <string>

#include "vloc/dataset/image_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const int kFlags[] = {cv::IMREAD_UNCHANGED, cv::IMREAD_ANYCOLOR, cv::IMREAD_ANYDEPTH};
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  (void)vloc::DecodeImageBytes(bytes, kFlags[size % 3], "fuzz.png");
  return 0;
}
