// libFuzzer target for the prior-map loader: any byte string must give a map or a Status, never
// a crash, a hang or a huge allocation. scripts/fuzz.sh builds it (clang,
// -DVLOC_BUILD_FUZZERS=ON) and runs it in CI; by hand, e.g.
//   vloc_map_io_fuzzer -max_total_time=60 -rss_limit_mb=1024 CORPUS_DIR
// with a corpus seeded by vloc_map_fuzz_seed (small valid maps, some with the global descriptor
// model section, so that its parser is reached too).

#include <cstddef>
#include <cstdint>
#include <string>

#include "vloc/map/map_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  // Checksums off, so that mutations reach the section parsers (with them on, nearly every
  // mutation stops at a CRC); the checked path is the same code after that gate.
  vloc::MapReadOptions options;
  options.verify_checksums = false;
  const vloc::Result<vloc::PriorMap> map = vloc::DeserializeMap(bytes, "fuzz", options);
  if (map.ok()) (void)map->Validate();
  return 0;
}
