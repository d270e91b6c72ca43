// libFuzzer target for the prior-map loader: any byte string must give a map or a Status, never
// a crash, a hang or a huge allocation. Built with -DVLOC_BUILD_FUZZERS=ON and clang; run e.g.
//   vloc_map_io_fuzzer -max_total_time=60 -rss_limit_mb=1024 CORPUS_DIR
// (a corpus seeded with SerializeMap(MakeSyntheticMap(...)) output reaches the section parsers).

#include <cstddef>
#include <cstdint>
#include <string>

#include "vloc/map/map_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const vloc::Result<vloc::PriorMap> map = vloc::DeserializeMap(bytes, "fuzz");
  if (map.ok()) (void)map->Validate();
  return 0;
}
