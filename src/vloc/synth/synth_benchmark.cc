// Render speed of the synthetic world at 640x480: stereo frames (two radiance views + sensor
// model, optionally the depth) per second for the day and night sessions, and `vloc synth` end to
// end with PNG writing. A benchmark, not a test.
//   vloc_synth_benchmark [--benchmark_filter=...]

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <filesystem>

#include "vloc/synth/session_renderer.h"
#include "vloc/synth/synth.h"

namespace vloc::synth {
namespace {

// CPU seconds of the whole process (all of llvmpipe's threads), user + system.
double ProcessCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// One frame as `vloc synth` renders it (neighbouring poses given, so night has its motion blur).
void BM_StereoFrame(benchmark::State& state, const char* session, bool with_depth, int msaa) {
  const World world = World::Build({1, 0});
  SessionSpec spec = MakeSessionSpec(session).value();
  spec.world_variant = 0;
  TrajectoryOptions trajectory_options;
  trajectory_options.num_frames = 50;
  const Trajectory trajectory = MakeTrajectory(world.loop(), trajectory_options);
  auto renderer =
      SessionRenderer::Create(world, spec, DefaultIntrinsics(640, 480), 0.12, 1, 1.0f, msaa);
  if (!renderer.ok()) {
    state.SkipWithError(renderer.status().ToString().c_str());
    return;
  }
  StereoFrame frame;
  auto render = [&](size_t i) {
    const size_t n = trajectory.size();
    const auto& pose = trajectory[1 + i % (n - 2)];
    const auto& previous = trajectory[i % (n - 2)];
    const auto& next = trajectory[2 + i % (n - 2)];
    return (*renderer)->Render(pose.timestamp_s, pose.world_from_cam, previous.world_from_cam,
                               next.world_from_cam, 0.1, true, with_depth, &frame);
  };
  // Warm-up: the first frames compile llvmpipe's shader variants.
  for (size_t w = 0; w < 2; ++w) (void)render(w);
  const double cpu_start = ProcessCpuSeconds();
  size_t i = 0;
  for (auto _ : state) {
    const Status status = render(i++);
    if (!status.ok()) state.SkipWithError(status.ToString().c_str());
  }
  // The machine is shared: the process CPU time per frame is the load-independent cost (a frame
  // can use both cores, so fps on an idle machine is up to 2 / cpu_s_per_frame).
  state.counters["cpu_ms_per_frame"] =
      1e3 * (ProcessCpuSeconds() - cpu_start) / std::max<double>(1.0, state.iterations());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
}

// `vloc synth` end to end for one day session of 30 frames: rendering, PNG encoding and writing.
void BM_WriteDataset(benchmark::State& state) {
  SynthOptions options;
  options.num_frames = 30;
  options.sessions = {"day"};
  options.show_progress = false;
  options.out_dir = (std::filesystem::temp_directory_path() / "vloc_synth_benchmark").string();
  SynthStats stats;
  for (auto _ : state) {
    auto result = RenderSynthDataset(options);
    if (!result.ok()) {
      state.SkipWithError(result.status().ToString().c_str());
      return;
    }
    stats = *result;
  }
  std::filesystem::remove_all(options.out_dir);
  state.counters["fps_rendering"] = stats.frames / std::max(stats.render_seconds, 1e-9);
  state.counters["fps_with_writing"] = stats.frames / std::max(stats.total_seconds, 1e-9);
}

BENCHMARK_CAPTURE(BM_StereoFrame, day_stereo_msaa4, "day", false, 4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, day_stereo_depth_msaa4, "day", true, 4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, day_stereo_nomsaa, "day", false, 1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, night_stereo_blur3_msaa4, "night", false, 4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WriteDataset)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace vloc::synth
