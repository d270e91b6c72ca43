#include "vloc/synth/synth.h"

#include <opencv2/core.hpp>

#include <condition_variable>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "vloc/camera/camera.h"
#include "vloc/dataset/vloc_format.h"
#include "vloc/synth/random.h"
#include "vloc/synth/session_renderer.h"
#include "vloc/util/file.h"
#include "vloc/util/progress.h"
#include "vloc/util/timer.h"

namespace vloc::synth {
namespace {

cv::Mat ToBgrMat(const RgbImage& image) {
  cv::Mat mat(image.height, image.width, CV_8UC3);
  for (int v = 0; v < image.height; ++v) {
    auto* row = mat.ptr<std::uint8_t>(v);
    for (int u = 0; u < image.width; ++u) {
      const std::uint8_t* p = image.at(u, v);
      row[3 * u] = p[2];
      row[3 * u + 1] = p[1];
      row[3 * u + 2] = p[0];
    }
  }
  return mat;
}

// Writes the frames of one sequence on its own thread (PNG encoding overlaps the rendering of
// the next frames), through a queue of at most `capacity` frames. The first error stops the
// writing and is returned by Push (for later frames) and Finish.
class AsyncSequenceWriter {
 public:
  AsyncSequenceWriter(VlocSequenceWriter* writer, bool rgbd, size_t capacity)
      : writer_(writer), rgbd_(rgbd), capacity_(capacity), thread_([this] { Run(); }) {}
  ~AsyncSequenceWriter() { (void)Finish(); }

  Status Push(size_t index, const StampedPose& pose, StereoFrame frame) {
    std::unique_lock<std::mutex> lock(mutex_);
    space_.wait(lock, [&] { return queue_.size() < capacity_ || !status_.ok(); });
    if (!status_.ok()) return status_;
    queue_.push_back({index, pose, std::move(frame)});
    ready_.notify_one();
    return Status::Ok();
  }

  // Waits for every queued frame, then finishes the sequence (groundtruth.txt, frames.txt, ...).
  Status Finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (done_) return status_;
      done_ = true;
    }
    ready_.notify_one();
    thread_.join();
    std::lock_guard<std::mutex> lock(mutex_);
    if (status_.ok()) status_ = writer_->Finish();
    return status_;
  }

 private:
  struct Item {
    size_t index;
    StampedPose pose;
    StereoFrame frame;
  };

  void Run() {
    for (;;) {
      Item item;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [&] { return !queue_.empty() || done_; });
        if (queue_.empty() || !status_.ok()) return;
        item = std::move(queue_.front());
        queue_.pop_front();
      }
      space_.notify_one();
      Frame frame;
      frame.index = item.index;
      frame.timestamp_s = item.pose.timestamp_s;
      frame.left = ToBgrMat(item.frame.left);
      if (rgbd_) {
        const DepthImage& depth = item.frame.depth;
        frame.depth = cv::Mat(depth.height, depth.width, CV_32FC1,
                              const_cast<float*>(depth.data.data()));
      } else {
        frame.right = ToBgrMat(item.frame.right);
      }
      Status status = writer_->AddFrame(frame);
      if (status.ok()) status = writer_->AddReferencePose(item.pose);
      if (!status.ok()) {
        std::lock_guard<std::mutex> lock(mutex_);
        status_ = status;
        space_.notify_all();
        return;
      }
    }
  }

  VlocSequenceWriter* writer_;
  const bool rgbd_;
  const size_t capacity_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<Item> queue_;
  Status status_ = Status::Ok();
  bool done_ = false;
  std::thread thread_;  // last: starts after the members above exist
};

}  // namespace

std::uint64_t SessionSeed(std::uint64_t seed, const std::string& name) {
  std::uint64_t h = seed;
  for (char c : name) h = Mix64(h ^ static_cast<unsigned char>(c));
  return h;
}

Status SynthOptions::Validate() const {
  if (out_dir.empty()) return InvalidArgument("synth: --out is required");
  if (num_frames < 1) return InvalidArgument("synth: --frames must be >= 1");
  if (width < 32 || height < 32 || width > 4096 || height > 4096) {
    return InvalidArgument("synth: --size must be between 32x32 and 4096x4096");
  }
  if (sessions.empty()) return InvalidArgument("synth: no sessions given");
  for (const std::string& name : sessions) VLOC_RETURN_IF_ERROR(MakeSessionSpec(name).status());
  if (msaa_samples < 1 || msaa_samples > 16) {
    return InvalidArgument("synth: --msaa must be in 1..16");
  }
  if (!(fps > 0) || !(speed_mps > 0) || !(baseline_m > 0)) {
    return InvalidArgument("synth: fps, speed and baseline must be > 0");
  }
  return Status::Ok();
}

Result<SynthOptions> PresetOptions(const std::string& preset) {
  SynthOptions options;
  if (preset == "small") return options;
  if (preset == "small_rgbd") {
    options.rgbd = true;
    return options;
  }
  if (preset == "benchmark") {
    options.num_frames = 1200;
    options.lap_offsets_m = {0.0, 0.5, -0.5, 1.0, -1.0, 0.25};
    options.sessions = {"day", "night", "dusk", "season", "fog", "day_reverse", "night_reverse"};
    return options;
  }
  return InvalidArgument("synth: unknown preset '" + preset +
                         "' (known: small, small_rgbd, benchmark)");
}

Result<SynthStats> RenderSynthDataset(const SynthOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  std::error_code error;
  std::filesystem::create_directories(options.out_dir, error);
  if (error) return InvalidArgument("synth: cannot create " + options.out_dir + ": " + error.message());
  SynthStats stats;
  Stopwatch total;
  const PinholeIntrinsics k = DefaultIntrinsics(options.width, options.height);
  std::unique_ptr<ProgressBar> progress;
  if (options.show_progress) {
    progress = std::make_unique<ProgressBar>(
        "synth", static_cast<long long>(options.num_frames) * options.sessions.size());
  }
  std::map<int, std::unique_ptr<World>> worlds;  // by variant: sessions share their world
  for (const std::string& name : options.sessions) {
    VLOC_ASSIGN_OR_RETURN(const SessionSpec spec, MakeSessionSpec(name));
    Stopwatch setup_clock;
    std::unique_ptr<World>& cached = worlds[spec.world_variant];
    if (!cached) cached = std::make_unique<World>(World::Build({options.seed, spec.world_variant}));
    const World& world = *cached;
    const std::uint64_t session_seed = SessionSeed(options.seed, name);
    VLOC_ASSIGN_OR_RETURN(auto renderer,
                          SessionRenderer::Create(world, spec, k, options.baseline_m, session_seed,
                                                  1.0f, options.msaa_samples));
    stats.setup_seconds += setup_clock.ElapsedMs() / 1000.0;
    TrajectoryOptions trajectory_options;
    trajectory_options.num_frames = options.num_frames;
    trajectory_options.fps = options.fps;
    trajectory_options.speed_mps = options.speed_mps;
    trajectory_options.lap_offsets_m = options.lap_offsets_m;
    for (double& offset : trajectory_options.lap_offsets_m) offset += spec.lateral_offset_m;
    trajectory_options.reversed = spec.reversed;
    trajectory_options.seed = session_seed;
    const Trajectory trajectory = MakeTrajectory(world.loop(), trajectory_options);

    VlocSequenceHeader header;
    header.name = name;
    header.sensor = options.rgbd ? SensorType::kRgbd : SensorType::kStereo;
    header.camera = Camera::Pinhole(k.width, k.height, k.fx, k.fy, k.cx, k.cy);
    if (options.rgbd) {
      header.depth_scale = 1000.0;
    } else {
      header.baseline_m = options.baseline_m;
    }
    VLOC_ASSIGN_OR_RETURN(auto writer,
                          VlocSequenceWriter::Create(JoinPath(options.out_dir, name), header));
    AsyncSequenceWriter async_writer(&writer, options.rgbd, 4);
    for (size_t i = 0; i < trajectory.size(); ++i) {
      Stopwatch render_clock;
      std::optional<Rigid3d> previous, next;
      if (i > 0) previous = trajectory[i - 1].world_from_cam;
      if (i + 1 < trajectory.size()) next = trajectory[i + 1].world_from_cam;
      StereoFrame rendered;
      VLOC_RETURN_IF_ERROR(renderer->Render(trajectory[i].timestamp_s, trajectory[i].world_from_cam,
                                            previous, next, 1.0 / options.fps, !options.rgbd,
                                            options.rgbd, &rendered));
      stats.render_seconds += render_clock.ElapsedMs() / 1000.0;
      VLOC_RETURN_IF_ERROR(async_writer.Push(i, trajectory[i], std::move(rendered)));
      ++stats.frames;
      if (progress) progress->Update(stats.frames);
    }
    VLOC_RETURN_IF_ERROR(async_writer.Finish());
  }
  if (progress) progress->Finish();
  std::ostringstream manifest;
  manifest << "format: vloc-synth\nversion: 1\nseed: " << options.seed << "\nsessions: [";
  for (size_t i = 0; i < options.sessions.size(); ++i) {
    manifest << (i ? ", " : "") << options.sessions[i];
  }
  manifest << "]\n";
  VLOC_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(options.out_dir, "synth.yaml"), manifest.str()));
  stats.total_seconds = total.ElapsedMs() / 1000.0;
  return stats;
}

Result<SynthManifest> ReadSynthManifest(const std::string& dir) {
  const std::string path = JoinPath(dir, "synth.yaml");
  VLOC_ASSIGN_OR_RETURN(const auto lines, ReadTextLines(path));
  SynthManifest manifest;
  bool have_format = false;
  for (const TextLine& line : lines) {
    const size_t colon = line.text.find(':');
    if (colon == std::string::npos) {
      return ParseError(path + ":" + std::to_string(line.number) + ": expected 'key: value'");
    }
    const std::string key = line.text.substr(0, colon);
    const std::string value = line.text.substr(colon + 1);
    if (key == "format") {
      have_format = value.find("vloc-synth") != std::string::npos;
    } else if (key == "seed") {
      long long seed = 0;
      if (!ParseInt64(SplitFields(value, " ")[0], &seed) || seed < 0) {
        return ParseError(path + ":" + std::to_string(line.number) + ": bad seed");
      }
      manifest.seed = static_cast<std::uint64_t>(seed);
    } else if (key == "sessions") {
      manifest.sessions = SplitFields(value, " [],");
    } else if (key != "version") {
      return ParseError(path + ":" + std::to_string(line.number) + ": unknown key '" + key + "'");
    }
  }
  if (!have_format) return ParseError(path + ": not a vloc-synth manifest (format: vloc-synth)");
  return manifest;
}

}  // namespace vloc::synth
