// Render speed of the synthetic world at 640x480: stereo frames (both views through the sensor
// model, images in memory, optionally the depth) per second per condition, and `vloc synth` end
// to end with PNG writing (on its own thread beside the rendering) per condition. A benchmark,
// not a test.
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
  SessionSpec spec = MakeSessionSpec(session).value();
  const World world = World::Build({1, spec.world_variant});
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

// `vloc synth` end to end for one session of 40 frames: setup (world, light baking), rendering,
// PNG encoding and writing.
void BM_WriteDataset(benchmark::State& state, const char* session) {
  SynthOptions options;
  options.num_frames = 40;
  options.sessions = {session};
  options.show_progress = false;
  options.out_dir = (std::filesystem::temp_directory_path() / "vloc_synth_benchmark").string();
  SynthStats stats;
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    auto result = RenderSynthDataset(options);
    if (!result.ok()) {
      state.SkipWithError(result.status().ToString().c_str());
      return;
    }
    stats = *result;
  }
  std::filesystem::remove_all(options.out_dir);
  state.counters["cpu_ms_per_frame"] = 1e3 * (ProcessCpuSeconds() - cpu_start) / stats.frames;
  state.counters["fps_rendering"] = stats.frames / std::max(stats.render_seconds, 1e-9);
  state.counters["fps_with_writing"] = stats.frames / std::max(stats.total_seconds, 1e-9);
  // Without the setup (world, textures, light baking), which long sessions amortise.
  state.counters["fps_writing_after_setup"] =
      stats.frames / std::max(stats.total_seconds - stats.setup_seconds, 1e-9);
  state.counters["setup_s"] = stats.setup_seconds;
}

#define VLOC_STEREO(name, session, depth, msaa) \
  BENCHMARK_CAPTURE(BM_StereoFrame, name, session, depth, msaa) \
      ->Unit(benchmark::kMillisecond)->UseRealTime()
VLOC_STEREO(day, "day", false, 1);
VLOC_STEREO(day_msaa2, "day", false, 2);
VLOC_STEREO(day_msaa4, "day", false, 4);
VLOC_STEREO(day_with_depth, "day", true, 1);
VLOC_STEREO(night_blur3, "night", false, 1);
VLOC_STEREO(dusk, "dusk", false, 1);
VLOC_STEREO(season, "season", false, 1);
VLOC_STEREO(fog, "fog", false, 1);
#undef VLOC_STEREO
#define VLOC_WRITE(session) \
  BENCHMARK_CAPTURE(BM_WriteDataset, session, #session) \
      ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1)
VLOC_WRITE(day);
VLOC_WRITE(night);
VLOC_WRITE(dusk);
VLOC_WRITE(fog);
#undef VLOC_WRITE

}  // namespace
}  // namespace vloc::synth
