// Latency of ORB extraction (vloc's and OpenCV's, 640x480, 1000 features) and of the matchers.
// The ORB input is the first TUM fr1_rpy frame when the shared data folder is present, else a
// synthetic texture of the same size.

#include <benchmark/benchmark.h>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <random>

#include "vloc/features/orb_extractor.h"
#include "vloc/matching/descriptor_matcher.h"
#include "vloc/matching/keypoint_grid.h"
#include "vloc/matching/projection_matcher.h"
#include "vloc/util/resources.h"

namespace vloc {
namespace {

cv::Mat Frame640x480() {
  const std::string data = ResolveDataDir();
  const std::filesystem::path rgb = std::filesystem::path(data) / "tum_rgbd_fr1_rpy" / "rgb";
  std::error_code error;
  if (!data.empty() && std::filesystem::is_directory(rgb, error)) {
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(rgb, error)) {
      files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    if (!files.empty()) {
      cv::Mat image = cv::imread(files.front().string(), cv::IMREAD_GRAYSCALE);
      if (!image.empty()) return image;
    }
  }
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(128));
  cv::RNG rng(1);
  for (int i = 0; i < 2000; ++i) {
    // Last to first, as gcc drew them: the same image from every compiler.
    const int value = rng.uniform(0, 256);
    const int radius = rng.uniform(2, 9);
    const int y = rng.uniform(0, 480);
    const int x = rng.uniform(0, 640);
    cv::circle(image, cv::Point(x, y), radius, cv::Scalar(value), cv::FILLED);
  }
  return image;
}

void BM_VlocOrb(benchmark::State& state) {
  const cv::Mat image = Frame640x480();
  const OrbExtractor extractor = OrbExtractor::Create(OrbExtractorOptions()).value();
  size_t count = 0;
  for (auto _ : state) {
    Result<FeatureSet> features = extractor.Extract(image);
    count = features->size();
    benchmark::DoNotOptimize(features);
  }
  state.counters["keypoints"] = static_cast<double>(count);
}
BENCHMARK(BM_VlocOrb)->Unit(benchmark::kMillisecond);

void BM_OpenCvOrb(benchmark::State& state) {
  const cv::Mat image = Frame640x480();
  cv::Ptr<cv::ORB> orb = cv::ORB::create(1000);
  size_t count = 0;
  for (auto _ : state) {
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    orb->detectAndCompute(image, cv::noArray(), keypoints, descriptors);
    count = keypoints.size();
  }
  state.counters["keypoints"] = static_cast<double>(count);
}
BENCHMARK(BM_OpenCvOrb)->Unit(benchmark::kMillisecond);

cv::Mat RandomDescriptors(int rows, DescriptorType type, uint64_t seed) {
  cv::RNG rng(seed);
  if (type == DescriptorType::kBinary) {
    cv::Mat m(rows, 32, CV_8U);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    return m;
  }
  cv::Mat m(rows, 64, CV_32F);
  rng.fill(m, cv::RNG::NORMAL, 0, 1);
  for (int i = 0; i < rows; ++i) m.row(i) /= cv::norm(m.row(i));
  return m;
}

void BM_MatchBinary(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const cv::Mat a = RandomDescriptors(n, DescriptorType::kBinary, 1);
  const cv::Mat b = RandomDescriptors(n, DescriptorType::kBinary, 2);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        MatchDescriptors(a, b, DescriptorType::kBinary, DescriptorMatchOptions()));
  }
}
BENCHMARK(BM_MatchBinary)->Arg(1000)->Arg(2000)->Unit(benchmark::kMillisecond);

void BM_MatchFloat64(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const cv::Mat a = RandomDescriptors(n, DescriptorType::kFloat, 3);
  const cv::Mat b = RandomDescriptors(n, DescriptorType::kFloat, 4);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        MatchDescriptors(a, b, DescriptorType::kFloat, DescriptorMatchOptions()));
  }
}
BENCHMARK(BM_MatchFloat64)->Arg(1000)->Arg(4096)->Unit(benchmark::kMillisecond);

// 1000 map points projected near 1000 ORB keypoints, radius 15 px.
void BM_ProjectionMatch(benchmark::State& state) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> x(0.0F, 640.0F);
  std::uniform_real_distribution<float> y(0.0F, 480.0F);
  std::uniform_int_distribution<int> octave(0, 7);
  FeatureSet train;
  train.descriptor_type = DescriptorType::kBinary;
  train.descriptors = RandomDescriptors(1000, DescriptorType::kBinary, 6);
  std::vector<ProjectedPoint> predictions;
  for (int i = 0; i < 1000; ++i) {
    Keypoint kp;
    kp.x = x(rng);
    kp.y = y(rng);
    kp.octave = octave(rng);
    train.keypoints.push_back(kp);
    predictions.push_back({kp.x + 3.0F, kp.y - 2.0F, kp.octave});
  }
  const cv::Mat query = train.descriptors.clone();
  for (auto _ : state) {
    const KeypointGrid grid(train.keypoints, 16.0F);
    benchmark::DoNotOptimize(
        MatchByProjection(query, predictions, train, grid, ProjectionMatchOptions()));
  }
}
BENCHMARK(BM_ProjectionMatch)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vloc
