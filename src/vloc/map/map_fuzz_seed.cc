// vloc_map_fuzz_seed OUT_DIR: writes small valid maps (float16 and float32 descriptors, learned
// and binary features, with and without a VLAD global descriptor model) into OUT_DIR as the seed corpus of vloc_map_io_fuzzer, so that the fuzzer
// starts from files that pass the header and section checks and reaches the section parsers.

#include <cstdio>
#include <fstream>
#include <string>

#include "vloc/map/map_io.h"
#include "vloc/map/synthetic_map.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  int written = 0;
  for (int variant = 0; variant < 6; ++variant) {
    vloc::SyntheticMapOptions options;
    options.num_keyframes = 2 + variant;
    options.points_per_keyframe = 3 + variant;
    options.keypoints_per_keyframe = 8;
    options.descriptor_dim = variant < 2 ? 8 : 16;
    options.global_descriptor_dim = 4;
    // Variants 4 and 5 carry the global descriptor model section (GDSC, format 1.1).
    if (variant >= 4) options.global_descriptor_clusters = 3;
    options.seed = static_cast<unsigned>(variant + 1);
    vloc::MapWriteOptions write;
    write.float16_descriptors = variant % 2 == 0;
    const std::string bytes = vloc::SerializeMap(vloc::MakeSyntheticMap(options), write);
    const std::string path = dir + "/seed_" + std::to_string(variant) + ".vmap";
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) {
      std::fprintf(stderr, "cannot write %s\n", path.c_str());
      return 1;
    }
    ++written;
  }
  std::printf("wrote %d seed maps to %s\n", written, dir.c_str());
  return 0;
}
