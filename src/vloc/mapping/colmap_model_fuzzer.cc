// libFuzzer targets for the COLMAP sparse-model readers (colmap_model.h), built twice:
// vloc_colmap_text_fuzzer (cameras.txt, images.txt, points3D.txt) and, with
// VLOC_FUZZ_COLMAP_BINARY, vloc_colmap_binary_fuzzer (the .bin files). The input is the three
// files separated by kFuzzFileSeparator (dataset/fuzz/fuzz_files.h), read with ReadColmapModel
// as `vloc map import-colmap` does. Seeds: vloc_colmap_fuzz_seed; scripts/fuzz.sh runs both.

#include "vloc/dataset/fuzz/fuzz_files.h"
#include "vloc/mapping/colmap_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
#ifdef VLOC_FUZZ_COLMAP_BINARY
  static const std::vector<std::string> kFiles = {"cameras.bin", "images.bin", "points3D.bin"};
  const char* target = "colmap_binary";
#else
  static const std::vector<std::string> kFiles = {"cameras.txt", "images.txt", "points3D.txt"};
  const char* target = "colmap_text";
#endif
  const std::string dir = vloc::fuzz::WriteFuzzFiles(target, "sparse", kFiles, data, size);
  (void)vloc::ReadColmapModel(dir);
  return 0;
}
