// Render speed of the synthetic world: stereo frames (two radiance views + depth + sensor model)
// per second at 640x480 for the day and night sessions. A benchmark, not a test.
//   vloc_synth_benchmark [--benchmark_filter=...]

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>

#include "vloc/synth/session_renderer.h"

namespace vloc::synth {
namespace {

// CPU seconds of the whole process (all of llvmpipe's threads), user + system.
double ProcessCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

void BM_StereoFrame(benchmark::State& state, const char* session, float anisotropy, int msaa) {
  const World world = World::Build({1, 0});
  SessionSpec spec = MakeSessionSpec(session).value();
  spec.world_variant = 0;
  TrajectoryOptions trajectory_options;
  trajectory_options.num_frames = 50;
  const Trajectory trajectory = MakeTrajectory(world.loop(), trajectory_options);
  auto renderer = SessionRenderer::Create(world, spec, DefaultIntrinsics(640, 480), 0.12, 1,
                                          anisotropy, msaa);
  if (!renderer.ok()) {
    state.SkipWithError(renderer.status().ToString().c_str());
    return;
  }
  size_t i = 0;
  StereoFrame frame;
  // Warm-up: the first frames compile llvmpipe's shader variants.
  for (int w = 0; w < 2; ++w) {
    (void)(*renderer)->Render(0.0, trajectory[w].world_from_cam, std::nullopt, std::nullopt, 0.1,
                              true, &frame);
  }
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    const auto& pose = trajectory[i++ % trajectory.size()];
    const Status status = (*renderer)->Render(pose.timestamp_s, pose.world_from_cam, std::nullopt,
                                              std::nullopt, 0.1, true, &frame);
    if (!status.ok()) state.SkipWithError(status.ToString().c_str());
  }
  // The machine is shared: the process CPU time per frame is the load-independent cost (a frame
  // can use both cores, so fps on an idle machine is up to 2 / cpu_s_per_frame).
  state.counters["cpu_ms_per_frame"] =
      1e3 * (ProcessCpuSeconds() - cpu_start) / std::max<double>(1.0, state.iterations());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_StereoFrame, day_trilinear_msaa4, "day", 1.0f, 4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, day_aniso8_msaa4, "day", 8.0f, 4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, day_trilinear_nomsaa, "day", 1.0f, 1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, night_trilinear_msaa4, "night", 1.0f, 4)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace vloc::synth
