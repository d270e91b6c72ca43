// Latency and yield of MatchStereo on real rectified pairs: every frame of a stereo sequence
// (default: the shared EuRoC V1_01 excerpt; VLOC_STEREO_BENCH_SEQUENCE names another sequence
// folder, e.g. a test-world session), ORB features as the odometry extracts them (1200, 8 levels,
// 1.2). Reports ms per frame (one MatchStereo call) and, per frame, the matches and where the
// others were lost (StereoMatchStats). The
// features are extracted once, before timing.

#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "vloc/dataset/open_sequence.h"
#include "vloc/features/orb_extractor.h"
#include "vloc/tracking/stereo_matcher.h"
#include "vloc/util/resources.h"

namespace vloc::tracking {
namespace {

struct StereoPair {
  cv::Mat left;
  cv::Mat right;
  FeatureSet left_features;
  FeatureSet right_features;
};

struct StereoBenchData {
  std::vector<StereoPair> pairs;
  double fx = 0.0;
  double baseline_m = 0.0;
  std::string error;
};

std::string BenchSequenceDir() {
  if (const char* dir = std::getenv("VLOC_STEREO_BENCH_SEQUENCE"); dir != nullptr && *dir != 0) {
    return dir;
  }
  const std::string data = ResolveDataDir();
  if (data.empty()) return "";
  return (std::filesystem::path(data) / "euroc_v1_01_micro").string();
}

cv::Mat Gray(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat gray;
  cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

StereoBenchData LoadBenchData() {
  StereoBenchData data;
  const std::string dir = BenchSequenceDir();
  if (dir.empty()) {
    data.error = "no stereo sequence: set VLOC_DATA_DIR or VLOC_STEREO_BENCH_SEQUENCE";
    return data;
  }
  Result<Sequence> sequence = OpenSequence(dir);
  if (!sequence.ok() || sequence->sensor() != SensorType::kStereo) {
    data.error = dir + ": not a readable stereo sequence";
    return data;
  }
  OrbExtractorOptions orb;
  orb.num_features = 1200;
  Result<OrbExtractor> extractor = OrbExtractor::Create(orb);
  if (!extractor.ok()) {
    data.error = extractor.status().ToString();
    return data;
  }
  data.fx = sequence->calibration().camera.fx();
  data.baseline_m = sequence->calibration().baseline_m;
  for (size_t i = 0; i < sequence->size(); ++i) {
    Result<Frame> frame = sequence->LoadFrame(i);
    if (!frame.ok()) continue;
    StereoPair pair;
    pair.left = Gray(frame->left);
    pair.right = Gray(frame->right);
    Result<FeatureSet> left = extractor->Extract(pair.left);
    Result<FeatureSet> right = extractor->Extract(pair.right);
    if (!left.ok() || !right.ok()) continue;
    pair.left_features = std::move(*left);
    pair.right_features = std::move(*right);
    data.pairs.push_back(std::move(pair));
  }
  if (data.pairs.empty()) data.error = dir + ": no frames";
  return data;
}

void BM_MatchStereo(benchmark::State& state) {
  static const StereoBenchData data = LoadBenchData();
  if (!data.error.empty()) {
    state.SkipWithError(data.error.c_str());
    return;
  }
  const StereoMatchOptions options;
  size_t frame = 0;
  double matches = 0.0;
  double calls = 0.0;
  StereoMatchStats lost;
  for (auto _ : state) {
    const StereoPair& pair = data.pairs[frame];
    frame = (frame + 1) % data.pairs.size();
    Result<StereoMatchResult> result =
        MatchStereo(pair.left, pair.right, pair.left_features, pair.right_features, data.fx,
                    data.baseline_m, options);
    if (result.ok()) {
      matches += result->num_matches;
      lost.descriptor_matches += result->stats.descriptor_matches;
      lost.ambiguous += result->stats.ambiguous;
      lost.not_mutual += result->stats.not_mutual;
      lost.refinement_failed += result->stats.refinement_failed;
    }
    calls += 1.0;
    benchmark::DoNotOptimize(result);
  }
  const double per_call = calls > 0.0 ? 1.0 / calls : 0.0;
  state.counters["matches"] = matches * per_call;
  state.counters["descriptor_matches"] = lost.descriptor_matches * per_call;
  state.counters["ambiguous"] = lost.ambiguous * per_call;
  state.counters["not_mutual"] = lost.not_mutual * per_call;
  state.counters["refinement_failed"] = lost.refinement_failed * per_call;
  state.counters["frames"] = static_cast<double>(data.pairs.size());
}
BENCHMARK(BM_MatchStereo)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vloc::tracking
