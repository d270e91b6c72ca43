// Speed of the post-inference stages of the learned extractor: score-map unfolding, keypoint
// selection and descriptor sampling, on a synthetic 640x480 XFeat-shaped output.

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "vloc/features/descriptor_sampling.h"
#include "vloc/features/keypoint_selection.h"
#include "vloc/features/model_adapter.h"

namespace vloc {
namespace {

constexpr int kRows = 60;
constexpr int kCols = 80;

std::vector<float> RandomValues(size_t n, unsigned seed, float scale) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0F, scale);
  std::vector<float> v(n);
  for (float& x : v) x = normal(rng);
  return v;
}

void BM_UnfoldCellLogits(benchmark::State& state) {
  const std::vector<float> semi = RandomValues(65 * kRows * kCols, 1, 3.0F);
  cv::Mat score;
  cv::Mat work;
  for (auto _ : state) {
    UnfoldCellLogits(semi.data(), kRows, kCols, &score, &work);
    benchmark::DoNotOptimize(score.data);
  }
}
BENCHMARK(BM_UnfoldCellLogits)->Unit(benchmark::kMicrosecond);

void BM_SelectKeypoints(benchmark::State& state) {
  const std::vector<float> semi = RandomValues(65 * kRows * kCols, 2, 3.0F);
  cv::Mat score;
  cv::Mat work;
  UnfoldCellLogits(semi.data(), kRows, kCols, &score, &work);
  KeypointSelector selector;
  KeypointSelectionOptions options;
  options.max_keypoints = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const auto& picked = selector.Select(score, score.size(), cv::Mat(), options);
    benchmark::DoNotOptimize(picked.data());
  }
}
BENCHMARK(BM_SelectKeypoints)->Arg(1000)->Arg(4000)->Unit(benchmark::kMicrosecond);

void BM_SampleDescriptors(benchmark::State& state) {
  DescriptorMap map;
  map.rows = kRows;
  map.cols = kCols;
  map.dim = static_cast<int>(state.range(0));
  map.data = RandomValues(static_cast<size_t>(kRows) * kCols * map.dim, 3, 1.0F);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> ux(0.0F, kCols * 8.0F);
  std::uniform_real_distribution<float> uy(0.0F, kRows * 8.0F);
  std::vector<cv::Point2f> points(1000);
  for (auto& p : points) p = {ux(rng), uy(rng)};
  cv::Mat descriptors;
  for (auto _ : state) {
    SampleDescriptors(map, points, &descriptors);
    benchmark::DoNotOptimize(descriptors.data);
  }
}
BENCHMARK(BM_SampleDescriptors)->Arg(64)->Arg(256)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace vloc
