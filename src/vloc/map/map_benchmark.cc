// Benchmarks of the prior map's file format and queries: loading a 100k-point map (target
// <= 200 ms) and the visibility query the aligner runs per keyframe.

#include <benchmark/benchmark.h>

#include "vloc/map/map_index.h"
#include "vloc/map/map_io.h"
#include "vloc/map/synthetic_map.h"

namespace vloc {
namespace {

SyntheticMapOptions HundredThousandPoints() {
  SyntheticMapOptions options;
  options.num_keyframes = 400;
  options.points_per_keyframe = 250;  // 100k points
  options.keypoints_per_keyframe = 1000;
  options.descriptor_dim = 64;
  options.global_descriptor_dim = 256;
  return options;
}

void BM_DeserializeMap100k(benchmark::State& state) {
  const std::string bytes = SerializeMap(MakeSyntheticMap(HundredThousandPoints()));
  state.counters["file_MB"] = static_cast<double>(bytes.size()) / 1e6;
  for (auto _ : state) {
    auto map = DeserializeMap(bytes);
    benchmark::DoNotOptimize(map);
  }
}
BENCHMARK(BM_DeserializeMap100k)->Unit(benchmark::kMillisecond);

void BM_PointsVisibleFrom(benchmark::State& state) {
  const PriorMap map = MakeSyntheticMap(HundredThousandPoints());
  const MapIndex index(map);
  size_t i = 0;
  for (auto _ : state) {
    const MapKeyframe& keyframe = map.keyframes()[i++ % map.keyframes().size()];
    benchmark::DoNotOptimize(
        index.PointsVisibleFrom(keyframe.cam_from_map, map.metadata().cameras[0]));
  }
}
BENCHMARK(BM_PointsVisibleFrom)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace vloc
